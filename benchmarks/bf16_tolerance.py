"""How far bf16 CNN features land from fp32 ones on a finished run's images: the numbers
behind the README's stated tolerance (*Reproducibility*), which tests/test_workflow.py
asserts on the smoke run.

Usage: .venv/bin/python benchmarks/bf16_tolerance.py WORKDIR [--images evaluation|all]

For each seed and arena of WORKDIR's run that has CNN features: the images' features in
fp32 and in bf16 (both forced on the CPU, bf16 emulated where it is not native; at the
paper's 224 px network input), cells formed on the fp32 formation features as `fit_cells`
forms them, for each k of the run's config, and per model the cosine between each image's
two features (minimum, median), the share of images whose strongest cell is the same, and
how far each of Table 2's means moved (largest absolute change, per metric). `--images
evaluation` (the default, what the test measures) compares the evaluation images alone,
the ones Table 2 and the decoders read; `all` adds the formation images, at five times the
bf16 time. Where bf16 is emulated (no AMX or AVX-512 BF16) it runs at a few images/s.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import yaml

from vpce.analysis.experiments import METRICS, spatial_encoding
from vpce.config import fit_options, stream_name
from vpce.encoding.clusterings import KMEANS
from vpce.encoding.features import make_extractor
from vpce.encoding.place_cells import VisualPlaceCells
from vpce.io import decode_rgb_png, read_metadata
from vpce.seeds import integer_seed

NETWORK_INPUT = 224  # px: the paper's ResNet50 input, at which the tolerance is stated
IMAGES = ("evaluation", "all")


def compare_precisions(branch: Path, config: dict, seed: int, arena: str, images: str = "evaluation") -> pd.DataFrame:
    """One row per k of `config["cells"]["k"]`: the arena branch's images in bf16 against
    fp32 (see the module docstring). Columns: k, images, cosine_min, cosine_median,
    same_strongest_cell (a share), identical_features (images whose two features are equal
    bit for bit: 0 shows bf16 really ran) and table2_<metric> per metric."""
    if images not in IMAGES:
        raise ValueError(f"images must be one of {IMAGES}, not {images!r}")
    observations = pq.read_table(branch / "observations.parquet", columns=["obs_id", "stop", "rgb_png", "split"])
    observations = observations.to_pandas()
    pixels = np.stack([decode_rgb_png(png) for png in observations["rgb_png"]])
    formation = (observations["split"] == "formation").to_numpy()
    evaluation = (observations["split"] == "evaluation").to_numpy()
    compared = evaluation if images == "evaluation" else np.ones(len(observations), dtype=bool)

    backbone = read_metadata(branch / "features/cnn.parquet")["extractor"]["backbone"]  # `auto` resolved

    def features(precision, chosen):
        forced = {"backbone": backbone, "device": "cpu", "precision": precision, "input_size": NETWORK_INPUT}
        settings = {**config["features"]["cnn"], **forced}
        return make_extractor("cnn", settings, threads=config["features"]["threads"]).transform(pixels[chosen])

    reference, bf16 = features("fp32", slice(None)), features("bf16", compared)
    reference_compared = reference[compared]
    cosine = np.sum(reference_compared * bf16, axis=1) / (
        np.linalg.norm(reference_compared, axis=1) * np.linalg.norm(bf16, axis=1)
    )
    identical = int(np.all(reference_compared == bf16, axis=1).sum())
    groups = pq.read_table(branch / "experiments/spatial_groups.parquet").to_pandas()
    obs_ids = observations["obs_id"].to_numpy()
    evaluated = evaluation[compared]  # the compared images that Table 2 reads
    rows = []
    for k in config["cells"]["k"]:
        random_state = integer_seed(seed, KMEANS, stream_name(config, arena), "cnn", str(k))  # as fit_random_state
        cells = VisualPlaceCells(n_cells=k, random_state=random_state, **fit_options(config))
        cells.fit(reference[formation], stop=observations["stop"].to_numpy()[formation])
        fp32_cells, bf16_cells = cells.transform(reference_compared), cells.transform(bf16)
        same = fp32_cells.argmax(axis=1) == bf16_cells.argmax(axis=1)
        tables = [
            spatial_encoding(groups, obs_ids[evaluation], activations[evaluated]).set_index(
                ["grouping", "metric", "pairs"]
            )["mean"]
            for activations in (bf16_cells, fp32_cells)
        ]
        moved = (tables[0] - tables[1]).abs().groupby(level="metric").max()
        row = {"k": k, "images": int(compared.sum()), "cosine_min": cosine.min(), "cosine_median": np.median(cosine)}
        row |= {"same_strongest_cell": same.mean(), "identical_features": identical}
        rows.append(row | {f"table2_{metric}": moved[metric] for metric in METRICS})
    return pd.DataFrame(rows)


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workdir", type=Path)
    parser.add_argument("--images", choices=IMAGES, default="evaluation")
    args = parser.parse_args(argv)
    config = yaml.safe_load((args.workdir / "config.yaml").read_text())
    frames = []
    for seed in config["seeds"]:
        for arena in config["cells"]["arenas"]:
            branch = args.workdir / "results" / f"seed{seed}" / arena
            if "cnn" in config["features"]["methods"] and (branch / "features/cnn.parquet").exists():
                result = compare_precisions(branch, config, seed, arena, args.images)
                frames.append(result.assign(seed=seed, arena=arena))
    if not frames:
        sys.exit(f"{args.workdir}: no CNN features under results/seed*/<arena>/features/cnn.parquet")
    table = pd.concat(frames, ignore_index=True).set_index(["seed", "arena", "k"])
    print(table.to_string(float_format=lambda value: f"{value:.4f}"))


if __name__ == "__main__":
    main(sys.argv[1:])
