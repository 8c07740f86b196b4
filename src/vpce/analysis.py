"""Beyond the paper, per model (arena, method, k): place-field statistics, decoding against
baselines, sparsity mechanisms, and remapping across wall changes.

These compose the pure modules (`place_fields`, `decoding`, `place_cells`, `experiments`)
over one model's files; the rule scripts call them and write the tables.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from vpce.decoding import DecoderSpec, evaluate_decoder, random_centroid_cells, shuffled_positions
from vpce.experiments import GROUPINGS, same_vs_opposite_tests, side_pairs, side_similarity, similarity, spatial_encoding
from vpce.io import read_aligned_vectors
from vpce.place_cells import active_fraction, cells_from_table, population_sparsity
from vpce.place_fields import RateMapSpec, cell_statistics
from vpce.seeds import stream
from vpce.wall_statistics import dyads, position_permutation, position_sides


@dataclass
class ModelData:
    """One model's observations: poses and splits, features, and its place cells."""

    poses: pd.DataFrame  # obs_id, x, y, theta, heading, split (all observations, obs_id order)
    features: np.ndarray  # aligned with poses
    cells: object  # fitted VisualPlaceCells

    def split(self, name: str) -> np.ndarray:
        return (self.poses["split"] == name).to_numpy()

    @cached_property
    def activations(self) -> np.ndarray:
        """The cells' (dense) activations of every observation, computed once."""
        return self.cells.transform(self.features)


def load_model(observations_file: str, features_file: str, cells_file: str) -> ModelData:
    poses = pq.read_table(observations_file, columns=["obs_id", "x", "y", "theta", "heading", "split"]).to_pandas()
    features = read_aligned_vectors(features_file, "feature", poses, observations_file)
    return ModelData(poses=poses, features=features, cells=cells_from_table(pq.read_table(cells_file)))


def place_field_table(data: ModelData, spec: RateMapSpec, n_shuffles: int, shuffle_mode: str,
                      threshold_fraction: float, min_bins: int, rng) -> pd.DataFrame:
    """Per-cell rate-map statistics over every observation of the arena (both splits)."""
    activations = data.activations
    poses = data.poses
    return cell_statistics(
        poses["x"].to_numpy(), poses["y"].to_numpy(), poses["heading"].to_numpy(), poses["obs_id"].to_numpy(),
        activations, spec, n_shuffles=n_shuffles, rng=rng, threshold_fraction=threshold_fraction,
        min_bins=min_bins, shuffle_mode=shuffle_mode,
    )


def place_field_summary(cells: pd.DataFrame) -> dict:
    """The ensemble in a few numbers (medians over cells; fractions of cells)."""
    return {
        "n_cells": len(cells),
        "fraction_si_significant": float(cells["si_significant"].mean()),
        "median_spatial_information": float(cells["spatial_information"].median()),
        "median_sparsity": float(cells["sparsity"].median()),
        "median_selectivity": float(cells["selectivity"].median()),
        "median_coherence": float(cells["coherence"].median()),
        "mean_n_fields": float(cells["n_fields"].mean()),
        "fraction_multi_field": float((cells["n_fields"] > 1).mean()),
        "median_field_area_m2": float(cells["total_field_area_m2"].median()),
        "median_heading_selectivity": float(cells["heading_selectivity"].median()),
    }


def _train_test(data: ModelData):
    train, test = data.split("formation"), data.split("evaluation")
    xy = data.poses[["x", "y"]].to_numpy()
    heading = data.poses["heading"].to_numpy()
    return train, test, xy, heading


def decoding_rows(data: ModelData, spec: DecoderSpec, rng) -> list[dict]:
    """Pose decoding from activations, with the random-centroid and shuffled-position baselines."""
    train, test, xy, heading = _train_test(data)
    activations = data.activations
    rows = [{"decoder": "place_cells", **evaluate_decoder(activations[train], xy[train], heading[train],
                                                          activations[test], xy[test], heading[test], spec)}]
    options = {key: value for key, value in data.cells.get_params().items() if key in ("alpha", "normalize")}
    random_cells = random_centroid_cells(data.features[train], data.cells.n_cells, rng, **options)
    random_activations = random_cells.transform(data.features)
    rows.append({"decoder": "random_centroids", **evaluate_decoder(
        random_activations[train], xy[train], heading[train], random_activations[test], xy[test], heading[test], spec)})
    shuffled_xy, shuffled_heading = shuffled_positions(xy[train], heading[train], rng)
    rows.append({"decoder": "shuffled_positions", **evaluate_decoder(
        activations[train], shuffled_xy, shuffled_heading, activations[test], xy[test], heading[test], spec)})
    return rows


def raw_feature_decoding(observations_file: str, features_file: str, spec: DecoderSpec) -> dict:
    """The decoder on the raw features: what the place-cell code keeps or loses."""
    poses = pq.read_table(observations_file, columns=["obs_id", "x", "y", "heading", "split"]).to_pandas()
    features = read_aligned_vectors(features_file, "feature", poses, observations_file)
    train = (poses["split"] == "formation").to_numpy()
    xy, heading = poses[["x", "y"]].to_numpy(), poses["heading"].to_numpy()
    return {"decoder": "raw_features", **evaluate_decoder(
        features[train], xy[train], heading[train], features[~train], xy[~train], heading[~train], spec)}


def sparsity_rows(data: ModelData, variants: list[dict], groups: pd.DataFrame, spec: DecoderSpec,
                  wall_probes: dict, permutation_rng) -> list[dict]:
    """Each sparsity mechanism on the same cells: sparseness, decoding, Table 2 and wall tests.

    `wall_probes` maps an experiment name to (probe poses, probe features) of its primary
    condition (its inference probe set), for the experiments that use this model: the
    paper's pair-level t-test and, beside it, the position-level separation-adjusted
    permutation test (`vpce.wall_statistics`).
    """
    train, test, xy, heading = _train_test(data)
    evaluation_ids = data.poses.loc[test, "obs_id"].to_numpy()
    base = data.cells.get_params()
    dense_wall_probes = {name: (probes, data.cells.transform(features)) for name, (probes, features) in wall_probes.items()}
    rows = []
    for variant in variants:
        options = {key: value for key, value in variant.items() if key != "name"}
        if options.get("sparsity") == "kwta":
            options["sparsity_k"] = min(options.get("sparsity_k", base["sparsity_k"]), data.cells.n_cells)
        cells = data.cells.set_params(**{**base, **options})
        activations = cells.apply_sparsity(data.activations)
        row = {
            "variant": variant["name"],
            "population_sparsity": float(np.nanmean(population_sparsity(activations))),
            "active_fraction": float(active_fraction(activations).mean()),
        }
        decoded = evaluate_decoder(activations[train], xy[train], heading[train], activations[test], xy[test],
                                   heading[test], spec)
        row["median_error_m"] = decoded["median_error_m"]
        row["heading_accuracy"] = decoded["heading_accuracy"]
        table = spatial_encoding(groups, evaluation_ids, activations[test]) if len(groups) else pd.DataFrame()
        for grouping in GROUPINGS:
            value = np.nan
            if len(table):
                match = table[(table["grouping"] == grouping) & (table["metric"] == "cosine") & (table["pairs"] == "reference")]
                value = float(match["mean"].iloc[0]) if len(match) else np.nan
            row[f"cosine_{grouping}"] = value
        for name, (probes, dense_probes) in dense_wall_probes.items():
            probe_activations = cells.apply_sparsity(dense_probes)
            values = side_similarity(side_pairs(probes), probes["obs_id"].to_numpy(), probe_activations)
            tests = same_vs_opposite_tests(values).set_index("metric")
            row[f"{name}_cosine_t"] = float(tests.loc["cosine", "t_student"])
            row[f"{name}_cosine_p"] = float(tests.loc["cosine", "p_student"])
            cosine = dyads(values[values["metric"] == "cosine"], probes)
            position = position_permutation(cosine, position_sides(probes), adjust_separation=True,
                                            rng=permutation_rng)
            row[f"{name}_cosine_effect_position"] = position["effect"]
            row[f"{name}_cosine_p_position"] = position["p_value"]
        rows.append(row)
    data.cells.set_params(**base)
    return rows


def remapping(before_probes: pd.DataFrame, before: np.ndarray, after_probes: pd.DataFrame,
              after: np.ndarray) -> pd.DataFrame:
    """Population-vector correlation per probe pose, and per-cell rate remapping, before vs after.

    The same poses are rendered before and after; the PV correlation is the Pearson
    correlation of one pose's two activation patterns. Rate remapping of a cell is
    |mean_after - mean_before| / (mean_after + mean_before) over the poses of a side (0: no
    change, 1: silent in one condition).
    """
    keys = ["stop", "heading"]
    if not before_probes[keys + ["side"]].reset_index(drop=True).equals(after_probes[keys + ["side"]].reset_index(drop=True)):
        raise ValueError("before and after probes are not the same poses in the same order")
    pv = np.diag(similarity(before, after)["pearson"])
    rows = []
    for side in ["all", *dict.fromkeys(before_probes["side"])]:
        mask = np.ones(len(pv), bool) if side == "all" else (before_probes["side"] == side).to_numpy()
        mean_before, mean_after = before[mask].mean(axis=0), after[mask].mean(axis=0)
        total = mean_before + mean_after
        rate = np.abs(mean_after - mean_before)[total > 0] / total[total > 0]
        values = pv[mask][np.isfinite(pv[mask])]
        rows.append({
            "side": side,
            "pv_correlation_mean": float(values.mean()) if len(values) else np.nan,
            "pv_correlation_sd": float(values.std(ddof=1)) if len(values) > 1 else np.nan,
            "n_poses": int(len(values)),
            "rate_remapping_mean": float(rate.mean()) if len(rate) else np.nan,
            "rate_remapping_median": float(np.median(rate)) if len(rate) else np.nan,
            "n_cells": int(len(rate)),
        })
    return pd.DataFrame(rows)


def model_rng(seed: int, purpose: str, arena: str, method: str, k: int):
    return stream(seed, purpose, arena, method, str(k))
