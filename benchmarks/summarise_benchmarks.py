"""Summarise a run's per-job Snakemake `benchmark:` files into a per-rule table.

Usage: .venv/bin/python benchmarks/summarise_benchmarks.py [results]

Reads every `benchmarks/<rule>/<job>.tsv` below the folder (the shared ones and each
seed's), and `benchmarks/<rule>.tsv` of the rules that run one job for all their files.

Prints one row per rule: jobs, total wall seconds, the largest max RSS of its jobs (MB)
and its share of the summed job time (jobs run two at a time under --cores 2, so the
sum exceeds the wall time of the run).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd


def summarise(folder: Path) -> pd.DataFrame:
    rows = []
    per_job = [(path, path.parent.name) for path in folder.rglob("benchmarks/*/*.tsv")]
    one_job = [(path, path.stem) for path in folder.rglob("benchmarks/*.tsv")]
    for path, rule in sorted(per_job + one_job):
        bench = pd.read_csv(path, sep="\t")
        rows.append({"rule": rule, "job": str(path), "s": bench["s"].iloc[-1], "max_rss": bench["max_rss"].iloc[-1]})
    jobs = pd.DataFrame(rows)
    table = jobs.groupby("rule").agg(jobs=("job", "count"), wall_s=("s", "sum"), max_rss_mb=("max_rss", "max"))
    table["share"] = table["wall_s"] / table["wall_s"].sum()
    return table.sort_values("wall_s", ascending=False)


def main() -> None:
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else "results")
    table = summarise(folder)
    print(table.to_markdown(floatfmt=(".0f", ".0f", ".1f", ".0f", ".1%")))
    print(
        f"\nsum of job wall times: {table['wall_s'].sum():.0f} s; "
        f"largest job peak RSS: {table['max_rss_mb'].max():.0f} MB"
    )


if __name__ == "__main__":
    main()
