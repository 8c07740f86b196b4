"""The Snakemake jobs a test run ran: per run and per rule, each log counted once.

Usage: .venv/bin/python benchmarks/suite_jobs.py BASETEMP

BASETEMP is the run's pytest base directory (`/tmp/pytest-of-$USER/pytest-current` after
the run). Reads every `.snakemake/log/*.snakemake.log` below it. A DAG test that copies the
shared smoke run copies its log too (and a copy of a copy its logs again), so a log is
counted once by its content, at its shallowest path (the shared run's own); the others are
counted as copies. Prints one row per log (its working directory, jobs finished, job-seconds from
`job_seconds.job_times`) and one per rule (module rules keep their `sensitivity_<setting>_`
names), and the totals.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

import pandas as pd

SPEC = importlib.util.spec_from_file_location("job_seconds", Path(__file__).with_name("job_seconds.py"))
job_seconds = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(job_seconds)


def unique_logs(base: Path) -> tuple[list[Path], int]:
    """(the Snakemake logs under `base`, each content once, at its shallowest path (the
    shared run's own, not a copy's); how many were copies)."""
    seen, unique, copies = set(), [], 0
    for log in sorted(base.rglob(".snakemake/log/*.snakemake.log"), key=lambda path: (len(path.parts), path)):
        digest = hashlib.sha256(log.read_bytes()).hexdigest()
        if digest in seen:
            copies += 1
            continue
        seen.add(digest)
        unique.append(log)
    return unique, copies


def suite_jobs(base: Path) -> tuple[pd.DataFrame, pd.DataFrame, int]:
    """(one row per unique log: its working directory relative to `base`, jobs, job-seconds;
    one row per rule: jobs, job-seconds; the number of copies left out)."""
    logs, copies = unique_logs(base)
    runs, jobs = [], []
    for log in logs:
        times, _, _ = job_seconds.job_times(log)
        workdir = log.parents[2].relative_to(base)
        runs.append({"run": f"{workdir} ({log.name[:17]})", "jobs": len(times), "job_seconds": times["seconds"].sum()})
        jobs.append(times)
    per_rule = pd.concat(jobs) if jobs else pd.DataFrame(columns=["rule", "seconds"])
    rules = (
        per_rule.groupby("rule")["seconds"]
        .agg(jobs="size", job_seconds="sum")
        .reset_index()
        .sort_values(["jobs", "rule"], ascending=[False, True])
    )
    return pd.DataFrame(runs, columns=["run", "jobs", "job_seconds"]), rules, copies


def main(argv: list[str]) -> int:
    if len(argv) != 1 or not Path(argv[0]).is_dir():
        print(__doc__, file=sys.stderr)
        return 2
    runs, rules, copies = suite_jobs(Path(argv[0]))
    print(runs.to_markdown(index=False, floatfmt=".0f"))
    print()
    print(rules.to_markdown(index=False, floatfmt=".0f"))
    print()
    print(
        f"{runs['jobs'].sum()} jobs, {runs['job_seconds'].sum():.0f} job-seconds in {len(runs)} Snakemake runs"
        f" ({copies} copied logs left out)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
