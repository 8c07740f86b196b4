"""Benchmark the feature rule on real arena images (issue: features per method).

Usage:
    .venv/bin/python benchmarks/bench_feature_rule.py results/open/observations.parquet [--threads 2]

Prints, in one run:
1. images/s of the CNN rule's code path (Parquet read, PNG decode, resize/normalise,
   forward pass, Parquet write; the one-off model construction is printed apart) against
   the bare network (`CNNExtractor.forward`, in the extractor's runtime) on random tensors
   at the same batch, precision and threads (target ratio >= 0.9);
2. images/s of the multimodal rule's code path;
3. peak RSS of the CNN rule on all images and on a quarter of them (each in its own
   process), to show that memory does not grow with the number of images;
4. bf16 against fp32 CNN features: median and minimum per-image cosine, and the Table 1
   clustering metrics at each k for both precisions.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from vpce.io import read_vectors

CHILD = """
import json, resource, sys, time
from vpce.io import write_parquet_batches
from vpce.steps.features import feature_batches
source, method, options, threads, batch, target = sys.argv[1:]
started = time.perf_counter()
schema, batches = feature_batches(source, method, json.loads(options), int(threads), int(batch))
loop = time.perf_counter()
write_parquet_batches(target, schema, batches)
done = time.perf_counter()
print(json.dumps({"seconds": done - loop, "setup_seconds": loop - started,
                  "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def run_rule(source: Path, method: str, options: dict, threads: int, batch: int, target: Path) -> dict:
    """The rule's code path in a fresh process, so its peak RSS is its own."""
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(source), method, json.dumps(options), str(threads), str(batch), str(target)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def bare_forward_rate(options: dict, threads: int, n_batches: int = 8) -> tuple[float, dict]:
    import torch

    from vpce.encoding.features import make_extractor

    extractor = make_extractor("cnn", options, threads=threads)
    batch = options.get("batch_size", 32)
    size = extractor.metadata["input_size"]
    x = torch.randn(batch, 3, size, size).contiguous(memory_format=torch.channels_last)
    extractor.forward(x)  # warm-up
    started = time.perf_counter()
    for _ in range(n_batches):
        extractor.forward(x)
    return n_batches * batch / (time.perf_counter() - started), extractor.metadata


def subset(source: Path, fraction: float, target: Path) -> int:
    table = pq.read_table(source)
    rows = int(len(table) * fraction)
    pq.write_table(table.slice(0, rows), target)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("observations", type=Path)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--read-batch", type=int, default=64)
    parser.add_argument("--ks", type=int, nargs="+", default=[10, 20, 100, 500])
    args = parser.parse_args()
    n_images = pq.read_metadata(args.observations).num_rows
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cnn = {"backbone": "auto", "precision": "bf16", "batch_size": 32}
        bare, metadata = bare_forward_rate(cnn, args.threads)
        rule = run_rule(args.observations, "cnn", cnn, args.threads, args.read_batch, tmp / "bf16.parquet")
        rate = n_images / rule["seconds"]
        print(
            f"{n_images} images of {args.observations}; backbone {metadata['backbone']}, "
            f"{args.threads} threads, batch 32"
        )
        print(f"CNN bf16 bare forward (random tensors) : {bare:7.1f} img/s")
        print(
            f"CNN bf16 rule code path               : {rate:7.1f} img/s  ratio {rate / bare:.2f} (target >= 0.9);"
            f" plus {rule['setup_seconds']:.1f} s once to build the model"
        )
        mm = run_rule(args.observations, "multimodal", {}, 1, args.read_batch, tmp / "mm.parquet")
        print(f"multimodal rule code path             : {n_images / mm['seconds']:7.1f} img/s (1 thread)")

        quarter_rows = subset(args.observations, 0.25, tmp / "quarter.parquet")
        quarter = run_rule(tmp / "quarter.parquet", "cnn", cnn, args.threads, args.read_batch, tmp / "q.parquet")
        print(
            f"CNN rule peak RSS: {rule['max_rss_mb']:.0f} MB for {n_images} images, "
            f"{quarter['max_rss_mb']:.0f} MB for {quarter_rows} images"
        )

        fp32 = dict(cnn, precision="fp32")
        fp32_run = run_rule(args.observations, "cnn", fp32, args.threads, args.read_batch, tmp / "fp32.parquet")
        print(f"CNN fp32 rule code path               : {n_images / fp32_run['seconds']:7.1f} img/s")
        _, a = read_vectors(tmp / "bf16.parquet", "feature")
        _, b = read_vectors(tmp / "fp32.parquet", "feature")
        a64, b64 = a.astype(np.float64), b.astype(np.float64)
        cosine = (a64 * b64).sum(1) / (np.linalg.norm(a64, axis=1) * np.linalg.norm(b64, axis=1))
        print(f"bf16 vs fp32 per-image cosine: median {np.median(cosine):.5f}, min {cosine.min():.5f}")
        compare_clustering(a, b, args.ks)


def compare_clustering(bf16: np.ndarray, fp32: np.ndarray, ks) -> None:
    from vpce.encoding.place_cells import VisualPlaceCells, clustering_quality

    print("k    precision  silhouette  davies_bouldin  calinski_harabasz")
    for k in ks:
        for name, X in (("bf16", bf16), ("fp32", fp32)):
            model = VisualPlaceCells(n_cells=k, random_state=0).fit(X)
            q = clustering_quality(X, model.labels_)
            print(
                f"{k:<4} {name:<10} {q['silhouette']:10.4f}  {q['davies_bouldin']:14.4f}  "
                f"{q['calinski_harabasz']:17.2f}"
            )


if __name__ == "__main__":
    main()
