"""Throughput of the VPCE feature extractors (a script that prints figures, not a test).

    .venv/bin/python benchmarks/bench_features.py [--threads 2] [--batch 32] [--repeats 3]
        [--resnet] [--input-hw 224] [--no-tune-malloc]

Prints, for EfficientNet-Lite0 at 224x224: (1) images/s of the bare network, in the
extractor's runtime (ONNX Runtime for fp32 on the CPU, torch for bf16), on random, already
normalised tensors and (2) images/s of ``transform()`` on
uint8 images of the same count (so resize + normalise overhead shows), both at fp32 and
bf16 (bf16 only where supported natively), and the ratio (2)/(1). Then the multimodal
extractor's images/s, optionally ResNet50 (random weights) fp32 vs bf16, and the per-image
cosine between bf16 and fp32 EfficientNet-Lite0 features on natural images.
Each figure is the best of ``--repeats`` timed runs after a warm-up.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import cv2
import numpy as np


def _best_rate(fn, n_images: int, repeats: int) -> float:
    fn()  # warm-up
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n_images / best


def _natural_images(size: int) -> tuple[list[str], np.ndarray]:
    import skimage.data as data

    names = [
        "astronaut",
        "chelsea",
        "coffee",
        "rocket",
        "cat",
        "hubble_deep_field",
        "immunohistochemistry",
        "colorwheel",
        "retina",
        "motorcycle_left",
        "skin",
        "camera",
        "brick",
        "grass",
        "gravel",
        "text",
        "moon",
        "page",
        "horse",
    ]
    out, used = [], []
    for name in names:
        fn = getattr(data, name, None)
        if fn is None:
            continue
        try:
            img = fn()
        except Exception:  # noqa: BLE001 - some images need a download
            continue
        if isinstance(img, tuple):
            img = img[0]
        img = np.asarray(img)
        if img.dtype == bool:
            img = img.astype(np.uint8) * 255
        if img.dtype != np.uint8:
            img = cv2.normalize(img.astype(np.float64), None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
        if img.ndim == 2:
            img = np.repeat(img[:, :, None], 3, axis=2)
        img = img[:, :, :3]
        out.append(cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA))
        used.append(name)
    # Crops and flips give more varied inputs from the same few pictures.
    extra = []
    for img in out:
        h, w = img.shape[:2]
        extra.append(cv2.resize(img[: h // 2, : w // 2], (size, size), interpolation=cv2.INTER_AREA))
        extra.append(img[:, ::-1].copy())
    return used, np.stack(out + extra)


def bench_cnn(
    backbone: str,
    weights: str,
    threads: int,
    batch: int,
    repeats: int,
    input_hw: int,
    tune_malloc: bool = True,
):
    import torch

    from vpce.encoding.features.cnn import CNNExtractor, bf16_supported

    rows = []
    rng = np.random.default_rng(0)
    images = rng.integers(0, 256, size=(batch, input_hw, input_hw, 3), dtype=np.uint8)
    precisions = ["fp32"] + (["bf16"] if bf16_supported("cuda" if torch.cuda.is_available() else "cpu") else [])
    for precision in precisions:
        ext = CNNExtractor(
            backbone=backbone,
            weights=weights,
            precision=precision,
            batch_size=batch,
            threads=threads,
            tune_malloc=tune_malloc,
        )
        x = torch.randn(batch, 3, ext.input_size, ext.input_size, device=ext.device)
        x = x.contiguous(memory_format=torch.channels_last)

        fwd = _best_rate(lambda: ext.forward(x), batch, repeats)
        tr = _best_rate(lambda: ext.transform(images), batch, repeats)
        pre = _best_rate(lambda: ext.preprocess(images), batch, repeats)
        rows.append((backbone, precision, fwd, tr, tr / fwd, pre, ext.metadata["device"]))
        print(
            f"  {backbone:<18} {precision:<5} {ext.runtime:<11} forward {fwd:8.1f} img/s   transform {tr:8.1f} img/s   "
            f"ratio {tr / fwd:5.3f}   (preprocess alone {pre:8.0f} img/s = {100 * fwd / pre:4.1f} % of forward time)"
            f"  [{ext.metadata['device']}]",
            flush=True,
        )
    return rows


def cosine_bf16_fp32(threads: int):
    import torch

    from vpce.encoding.features.cnn import CNNExtractor, bf16_supported

    if not bf16_supported("cuda" if torch.cuda.is_available() else "cpu"):
        print("  bf16 not supported natively here: skipped")
        return
    names, images = _natural_images(224)
    f32 = CNNExtractor(backbone="efficientnet_lite0", precision="fp32", threads=threads).transform(images)
    b16 = CNNExtractor(backbone="efficientnet_lite0", precision="bf16", threads=threads).transform(images)
    cos = np.sum(f32 * b16, axis=1) / (np.linalg.norm(f32, axis=1) * np.linalg.norm(b16, axis=1))
    rel = np.linalg.norm(f32 - b16, axis=1) / np.linalg.norm(f32, axis=1)
    print(f"  {len(images)} images (skimage.data {', '.join(names)}; + crops and flips)")
    print(f"  cosine(bf16, fp32): median {np.median(cos):.5f}  min {cos.min():.5f}  max {cos.max():.5f}")
    print(f"  relative L2 error: median {np.median(rel):.4f}  max {rel.max():.4f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--input-hw", type=int, default=224, help="side of the uint8 images given to transform()")
    ap.add_argument("--resnet", action="store_true", help="also ResNet50 (random weights)")
    ap.add_argument(
        "--no-tune-malloc",
        action="store_true",
        help="leave glibc malloc alone (CNNExtractor option tune_malloc=False)",
    )
    args = ap.parse_args(argv)

    import torch

    from vpce.encoding.features import make_extractor
    from vpce.encoding.features.cnn import bf16_supported

    cv2.setNumThreads(args.threads)
    torch.set_num_threads(args.threads)
    print(
        f"python {platform.python_version()}  torch {torch.__version__}  opencv {cv2.__version__}  "
        f"numpy {np.__version__}"
    )
    print(
        f"cpu: {platform.processor() or platform.machine()}  os.cpu_count={os.cpu_count()}  "
        f"torch threads={torch.get_num_threads()}  capability={torch.backends.cpu.get_cpu_capability()}  "
        f"native bf16={bf16_supported('cpu')}  cuda={torch.cuda.is_available()}"
    )
    print(
        f"batch {args.batch}, images {args.input_hw}x{args.input_hw} uint8 -> 224x224, best of {args.repeats}, "
        f"tune_malloc={not args.no_tune_malloc}\n"
    )

    print("EfficientNet-Lite0 (ImageNet weights), images/s:")
    tune = not args.no_tune_malloc
    bench_cnn("efficientnet_lite0", "imagenet", args.threads, args.batch, args.repeats, args.input_hw, tune)
    if args.resnet:
        print("\nResNet50 (random weights), images/s:")
        bench_cnn("resnet50", "random", args.threads, args.batch, args.repeats, args.input_hw, tune)

    print("\nMultimodal (HOG + colour + spatial), images/s:")
    rng = np.random.default_rng(0)
    images = rng.integers(0, 256, size=(4 * args.batch, args.input_hw, args.input_hw, 3), dtype=np.uint8)
    mm = make_extractor("multimodal", {})
    rate = _best_rate(lambda: mm.transform(images), len(images), args.repeats)
    print(f"  multimodal         {rate:8.1f} img/s  ({mm.dim}-d, single thread)")

    print("\nEfficientNet-Lite0 bf16 vs fp32 features:")
    cosine_bf16_fp32(args.threads)
    return 0


if __name__ == "__main__":
    sys.exit(main())
