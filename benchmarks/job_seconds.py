"""Job-seconds per rule of a Snakemake run, from its log: where a run's time goes.

Usage: .venv/bin/python benchmarks/job_seconds.py WORKDIR [WORKDIR ...]

Reads the newest `.snakemake/log/*.snakemake.log` of each working directory and times
every job from the log line that starts it to the one that says it finished (the log's
clock has 1 s resolution, so a job reads 0 to 1 s long or short; sums over many jobs
average that out). Prints one row per rule and, per run, the wall time, the summed
job-seconds and those spent outside the six heavy rules (the ones with a `benchmark:`),
which is what per-job start-up costs: interpreter, imports, Snakemake's own bookkeeping.
Give two working directories (a baseline and a change, run one after the other on the
same machine) to compare them side by side.
"""

from __future__ import annotations

import re
import sys
from datetime import datetime
from pathlib import Path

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
FINISHED = re.compile(r"^Finished jobid: (\d+) \(Rule: (\w+)\)$")


def job_times(log: Path) -> tuple[pd.DataFrame, float]:
    """(one row per job: rule, seconds; the run's wall seconds) of one Snakemake log."""
    started, rows, stamp, pending_rule, first, last = {}, [], None, None, None, None
    for line in log.read_text().splitlines():
        if match := STAMP.match(line):
            stamp = datetime.strptime(match.group(1), "%a %b %d %H:%M:%S %Y")
            first, last = first or stamp, stamp
        elif match := START.match(line):
            pending_rule = match.group(1)
        elif (match := JOBID.match(line)) and pending_rule:
            started[match.group(1)] = (pending_rule, stamp)
            pending_rule = None
        elif match := FINISHED.match(line):
            rule, begun = started.pop(match.group(1), (match.group(2), stamp))
            rows.append({"rule": rule, "seconds": (stamp - begun).total_seconds()})
    return pd.DataFrame(rows, columns=["rule", "seconds"]), (last - first).total_seconds() if first else 0.0


def newest_log(workdir: Path) -> Path:
    logs = sorted((workdir / ".snakemake" / "log").glob("*.snakemake.log"))
    if not logs:
        raise SystemExit(f"{workdir}: no .snakemake/log/*.snakemake.log")
    return logs[-1]


def main() -> None:
    runs = [Path(arg) for arg in sys.argv[1:]] or [Path(".")]
    tables, totals = [], []
    for workdir in runs:
        jobs, wall = job_times(newest_log(workdir))
        per_rule = jobs.groupby("rule")["seconds"].agg(["count", "sum"])
        per_rule.columns = [f"{workdir.name} jobs", f"{workdir.name} s"]
        tables.append(per_rule)
        light = jobs[~jobs["rule"].isin(HEAVY_RULES)]
        totals.append((workdir.name, wall, jobs["seconds"].sum(), len(light), light["seconds"].sum()))
    print(pd.concat(tables, axis=1).fillna(0).astype(int).sort_index().to_markdown())
    print()
    for name, wall, total, n_light, light in totals:
        print(
            f"{name}: wall {wall:.0f} s, {total:.0f} job-seconds, {light:.0f} of them in {n_light} jobs "
            "outside the six heavy rules"
        )


if __name__ == "__main__":
    main()
