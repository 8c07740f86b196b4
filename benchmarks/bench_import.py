"""Benchmark: the import of a recorded dataset streams, so its memory does not grow with it.

Usage: .venv/bin/python benchmarks/bench_import.py [--sizes 1000 8000] [--side 224]

For each size, writes a recording of that many random-noise PNG images (side x side, RGB:
incompressible, so each costs its full size) and a poses CSV, then imports it in a fresh
process (the import step, as `import_dataset` runs it) and prints images/s, the
recording's size on disk and the process's peak RSS. The smallest size is the baseline:
flat memory means the peak RSS of the largest is within a few MB of it, while the
recording is several times larger.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

IMPORT = """
import json, resource, sys, time
from vpce.steps.datasets import import_dataset
entry, output = json.loads(sys.argv[1]), sys.argv[2]
params = {"seed": 1, "robot": {"collision_radius": 0.25},
          "exploration": {"formation_fraction": 0.8, "step": 0.3}, "batch_size": 256}
started = time.perf_counter()
import_dataset("bench", entry, None, params, output, "fitted")
elapsed = time.perf_counter() - started
print(json.dumps({"seconds": elapsed, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def write_recording(folder: Path, n: int, side: int) -> dict:
    images = folder / "images"
    images.mkdir(parents=True)
    rng = np.random.default_rng(0)
    for i in range(n):
        cv2.imwrite(str(images / f"{i:06d}.png"), rng.integers(0, 256, (side, side, 3), dtype=np.uint8))
    angle = np.linspace(0, 20 * np.pi, n)
    pd.DataFrame(
        {
            "image": [f"{i:06d}.png" for i in range(n)],
            "x": 2 * np.cos(angle / 10),
            "y": 2 * np.sin(angle / 10),
            "theta": np.mod(angle, 2 * np.pi),
        }
    ).to_csv(folder / "poses.csv", index=False)
    return {"images": str(images), "poses": str(folder / "poses.csv")}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 8000])
    parser.add_argument("--side", type=int, default=224)
    args = parser.parse_args()
    print(f"{'images':>8} {'on disk (MB)':>13} {'images/s':>9} {'peak RSS (MB)':>14}")
    for n in sorted(args.sizes):
        with tempfile.TemporaryDirectory() as scratch:
            entry = write_recording(Path(scratch) / "rec", n, args.side)
            size_mb = sum(p.stat().st_size for p in Path(entry["images"]).iterdir()) / 1e6
            output = str(Path(scratch) / "observations.parquet")
            run = subprocess.run(
                [sys.executable, "-c", IMPORT, json.dumps(entry), output], capture_output=True, text=True, check=True
            )
            result = json.loads(run.stdout.strip().splitlines()[-1])
            print(f"{n:>8} {size_mb:>13.0f} {n / result['seconds']:>9.0f} {result['peak_rss_mb']:>14.0f}")


if __name__ == "__main__":
    main()
