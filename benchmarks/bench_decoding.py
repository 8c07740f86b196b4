"""Benchmark: the `decode_raw_features` step (kNN decoding of raw features, every split) on a
finished run's files, for this checkout and a baseline checkout, one after the other.

Usage: .venv/bin/python benchmarks/bench_decoding.py RUN_DIR ARENA METHOD --baseline CHECKOUT [--rounds 2]

RUN_DIR is a seed's results folder (`results/seed1`) holding the arena's two walks and
their features. Each round runs the step once per checkout, alternately, in a fresh
one-thread process (as the rule runs, `threads: 1`) with that checkout's `src` first on
the path, and prints the wall times and whether the two checkouts' CSV files are
byte-identical.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
STEP = """
import sys
from vpce.steps.analysis import decode_raw_features
from vpce.validation import load_yaml
run, arena, method, config, output = sys.argv[1:6]
walk = f"{run}/{arena}"
files = {
    "observations": f"{walk}/observations.parquet",
    "features": f"{walk}/features/{method}.parquet",
    "held_out_observations": f"{walk}/held_out/observations.parquet",
    "held_out_features": f"{walk}/held_out/features/{method}.parquet",
}
settings = load_yaml(open(config).read())["analysis"]
decode_raw_features(files, settings, {"arena": arena, "method": method}, output)
"""


def run_step(checkout: Path, args, output: Path) -> float:
    env = os.environ | {"PYTHONPATH": str(checkout / "src")}
    env |= {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    command = [sys.executable, "-c", STEP, args.run_dir, args.arena, args.method, args.config, str(output)]
    started = time.perf_counter()
    subprocess.run(command, env=env, check=True)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("run_dir")
    parser.add_argument("arena")
    parser.add_argument("method")
    parser.add_argument("--baseline", required=True, type=Path, help="another checkout (a git worktree)")
    parser.add_argument("--config", default=str(HERE / "config/config.yaml"), help="its `analysis` section")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    checkouts = {"baseline": args.baseline.resolve(), "this": HERE}
    with tempfile.TemporaryDirectory() as tmp:
        times = {name: [] for name in checkouts}
        for _ in range(args.rounds):
            for name, checkout in checkouts.items():
                times[name].append(run_step(checkout, args, Path(tmp) / f"{name}.csv"))
        identical = filecmp.cmp(Path(tmp) / "baseline.csv", Path(tmp) / "this.csv", shallow=False)
    print(f"decode_raw_features, {args.run_dir} {args.arena} {args.method}, one thread:")
    for name, seconds in times.items():
        print(f"  {name:8s} ({checkouts[name]}): " + ", ".join(f"{s:.1f} s" for s in seconds))
    print(f"  decoding CSVs byte-identical: {identical}")


if __name__ == "__main__":
    main()
