"""Throughput of the CNN features in torch (eager) and in ONNX Runtime, in one run, rounds
alternating, and how far apart the two runtimes' features are.

Usage:
    .venv/bin/python benchmarks/bench_cnn_runtime.py [--images results/seed1/open/observations.parquet]
        [--n 512] [--input-size 224] [--threads 2] [--batch 32] [--rounds 3]

With an observations file it encodes that walk's first `--n` camera images (as
`extract_features` reads them), else `--n` seeded random images of the input size. Prints,
each round, the images/s of `CNNExtractor.transform` (resize, normalise, network) for
`runtime="torch"` and `runtime="onnxruntime"`, both fp32 on the CPU; then the largest
absolute difference and the smallest cosine between their features, and whether ONNX
Runtime gave the same bytes in every round and with one thread.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vpce.encoding.features.cnn import CNNExtractor


def images_of(path, n, size, seed):
    if path is None:
        return np.random.default_rng(seed).integers(0, 256, size=(n, size, size, 3), dtype=np.uint8)
    from vpce.io import iter_rgb_batches

    chunks, total = [], 0
    for _, images in iter_rgb_batches(path, 64):
        chunks.append(images)
        total += len(images)
        if total >= n:
            break
    return np.concatenate(chunks)[:n]


def extractor(runtime, args, threads):
    return CNNExtractor(
        threads=threads,
        backbone="efficientnet_lite0",
        input_size=args.input_size,
        batch_size=args.batch,
        precision="fp32",
        device="cpu",
        runtime=runtime,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images")
    parser.add_argument("--n", type=int, default=512)
    parser.add_argument("--input-size", type=int, default=224)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    images = images_of(args.images, args.n, args.input_size, args.seed)
    size = f"input {args.input_size} px"
    print(f"{len(images)} images {images.shape[1:]}, {size}, {args.threads} threads, batch {args.batch}")
    extractors = {runtime: extractor(runtime, args, args.threads) for runtime in ("torch", "onnxruntime")}
    features = {runtime: [] for runtime in extractors}
    for round_ in range(1, args.rounds + 1):
        rates = []
        for runtime, model in extractors.items():
            started = time.perf_counter()
            features[runtime].append(model.transform(images))
            rates.append(f"{runtime} {len(images) / (time.perf_counter() - started):.1f}")
        print(f"round {round_}: images/s " + ", ".join(rates))
    torch_features, ort_features = features["torch"][0], features["onnxruntime"][0]
    cosine = np.sum(torch_features * ort_features, axis=1) / (
        np.linalg.norm(torch_features, axis=1) * np.linalg.norm(ort_features, axis=1)
    )
    print(
        f"onnxruntime - torch: largest |difference| {np.abs(ort_features - torch_features).max():.3g} "
        f"(largest |feature| {np.abs(torch_features).max():.3g}), smallest cosine {cosine.min():.9f}"
    )
    one_thread = extractor("onnxruntime", args, 1).transform(images)
    same = all(np.array_equal(ort_features, other) for other in features["onnxruntime"][1:])
    print(f"onnxruntime: the same bytes every round {same}, with 1 thread {np.array_equal(ort_features, one_thread)}")


if __name__ == "__main__":
    main()
