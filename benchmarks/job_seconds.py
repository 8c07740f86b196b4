"""Job-seconds per rule of a Snakemake run, from its log: where a run's time goes.

Usage: .venv/bin/python benchmarks/job_seconds.py WORKDIR [WORKDIR ...]

Reads the newest `.snakemake/log/*.snakemake.log` of each working directory and times
every job from the log line that starts it to the one that says it finished (the log's
clock has 1 s resolution, so a job reads 0 to 1 s long or short; sums over many jobs
average that out). Prints one row per rule and, per run, the wall time, the summed
job-seconds and those spent outside the six heavy rules (`HEAVY_RULES`: the walks, their
features, the fits and the analyses of the models), which is what per-job start-up costs:
interpreter, imports, Snakemake's own bookkeeping;
and the seconds in which the jobs running held fewer threads than the run's cores (its
`threads:`), which is all that a better job order (`priority`) could win back.
Give two working directories (a baseline and a change, run one after the other on the
same machine) to compare them side by side.
"""

from __future__ import annotations

import re
import sys
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd

HEAVY_RULES = {
    "simulate",
    "simulate_held_out",
    "extract_features",
    "extract_held_out_features",
    "fit_cells",
    "analyse_model",
}
STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
START = re.compile(r"^(?:local)?rule (\w+):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
THREADS = re.compile(r"^\s+threads: (\d+)$")
CORES = re.compile(r"^Provided cores: (\d+)")
FINISHED = re.compile(r"^Finished jobid: (\d+) \(Rule: (\w+)\)$")


def job_times(log: Path) -> tuple[pd.DataFrame, float, int]:
    """(one row per job: rule, start and end in seconds from the first stamp, threads; the
    run's wall seconds; its cores) of one Snakemake log."""
    started, rows, stamp, pending_rule, job, first, last, cores = {}, [], None, None, None, None, None, 1
    for line in log.read_text().splitlines():
        if match := STAMP.match(line):
            stamp = datetime.strptime(match.group(1), "%a %b %d %H:%M:%S %Y")
            first, last = first or stamp, stamp
        elif match := CORES.match(line):
            cores = int(match.group(1))
        elif match := START.match(line):
            pending_rule = match.group(1)
        elif (match := JOBID.match(line)) and pending_rule:
            job = match.group(1)
            started[job] = [pending_rule, stamp, 1]
            pending_rule = None
        elif (match := THREADS.match(line)) and job in started:
            started[job][2] = int(match.group(1))
        elif match := FINISHED.match(line):
            rule, begun, threads = started.pop(match.group(1), (match.group(2), stamp, 1))
            rows.append(
                {
                    "rule": rule,
                    "start": (begun - first).total_seconds(),
                    "end": (stamp - first).total_seconds(),
                    "threads": threads,
                }
            )
    jobs = pd.DataFrame(rows, columns=["rule", "start", "end", "threads"])
    jobs["seconds"] = jobs["end"] - jobs["start"]
    return jobs, (last - first).total_seconds() if first else 0.0, cores


def seconds_with_a_free_core(jobs: pd.DataFrame, wall: float, cores: int) -> int:
    """Whole seconds of the run in which its running jobs held fewer threads than `cores`."""
    busy = np.zeros(int(wall))
    for start, end, threads in jobs[["start", "end", "threads"]].itertuples(index=False):
        busy[int(start) : int(end)] += threads
    return int((busy < cores).sum())


def newest_log(workdir: Path) -> Path:
    logs = sorted((workdir / ".snakemake" / "log").glob("*.snakemake.log"))
    if not logs:
        raise SystemExit(f"{workdir}: no .snakemake/log/*.snakemake.log")
    return logs[-1]


def main() -> None:
    runs = [Path(arg) for arg in sys.argv[1:]] or [Path(".")]
    tables, totals = [], []
    for workdir in runs:
        jobs, wall, cores = job_times(newest_log(workdir))
        per_rule = jobs.groupby("rule")["seconds"].agg(["count", "sum"])
        per_rule.columns = [f"{workdir.name} jobs", f"{workdir.name} s"]
        tables.append(per_rule)
        light = jobs[~jobs["rule"].isin(HEAVY_RULES)]
        idle = seconds_with_a_free_core(jobs, wall, cores)
        totals.append((workdir.name, wall, jobs["seconds"].sum(), len(light), light["seconds"].sum(), cores, idle))
    print(pd.concat(tables, axis=1).fillna(0).astype(int).sort_index().to_markdown())
    print()
    for name, wall, total, n_light, light, cores, idle in totals:
        print(
            f"{name}: wall {wall:.0f} s, {total:.0f} job-seconds, {light:.0f} of them in {n_light} jobs "
            f"outside the six heavy rules; {idle} s with fewer than {cores} threads busy"
        )


if __name__ == "__main__":
    main()
