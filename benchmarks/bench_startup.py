"""Benchmark: what a small job and a Snakemake start cost before they compute anything.

Usage: .venv/bin/python benchmarks/bench_startup.py [--repeats 5] SOURCE [SOURCE ...]

Each SOURCE is a checkout of this project (give an old one and the new one to compare them
in one run, e.g. a `git worktree` of the old commit). For each, in fresh processes run
alternately, so that a change in the machine's speed falls on all of them alike:
- `import vpce.steps.<module>` for every step module (what a job of that module's rules
  imports before its own work), with that checkout's `src` first on the path;
- `snakemake -n` on the smoke config with nothing to plan but a fresh working directory's
  DAG: the Snakefile's parse, the config check and the DAG, which every `snakemake`
  command pays once.
Prints the median seconds of each, per checkout.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

STEP_MODULES = [
    "analysis",
    "cells",
    "datasets",
    "experiments",
    "export",
    "features",
    "files",
    "report",
    "robustness",
    "scale",
    "sensitivity",
    "simulation",
]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def seconds(command: list[str], source: Path, cwd: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(source / "src"), "PYTHONHASHSEED": "0"}
    started = time.perf_counter()
    subprocess.run(command, cwd=cwd, env=env, check=True, capture_output=True)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("sources", nargs="+", type=Path)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    sources = [source.resolve() for source in args.sources]
    timings: dict[tuple[str, str], list[float]] = {}
    with tempfile.TemporaryDirectory() as scratch:
        workdirs = {}
        for index, source in enumerate(sources):
            workdir = Path(scratch) / str(index)
            workdir.mkdir()
            (workdir / "resources").symlink_to(source / "resources")
            (workdir / "config.yaml").write_text((source / "tests/smoke/config.yaml").read_text())
            workdirs[source] = workdir
        for _ in range(args.repeats):
            for source in sources:
                for module in STEP_MODULES:
                    command = [sys.executable, "-c", f"import vpce.steps.{module}"]
                    timings.setdefault((f"import vpce.steps.{module}", str(source)), []).append(
                        seconds(command, source, workdirs[source])
                    )
                plan = [str(SNAKEMAKE), "--snakefile", str(source / "Snakefile"), "-n", "-q", "--cores", "2"]
                plan += ["--configfile", "config.yaml"]
                timings.setdefault(("snakemake -n (smoke config)", str(source)), []).append(
                    seconds(plan, source, workdirs[source])
                )
    table = pd.Series({key: statistics.median(values) for key, values in timings.items()}).unstack()
    table = table[[str(source) for source in sources]]
    print(f"median seconds of {args.repeats} fresh processes each, run alternately")
    print(table.round(2).to_markdown())


if __name__ == "__main__":
    main()
