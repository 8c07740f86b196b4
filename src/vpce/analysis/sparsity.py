"""Sparsity mechanisms (paper Future Work) applied to the same fitted cells, compared on
sparseness, decoding, Table 2 and the wall tests."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd

from vpce.analysis.decoding import DecoderSpec, evaluate_decoder
from vpce.analysis.experiments import GROUPINGS, same_vs_opposite_tests, side_pairs, side_similarity, spatial_encoding
from vpce.analysis.model import ModelData
from vpce.analysis.wall_statistics import dyads, position_permutation, position_sides
from vpce.encoding.place_cells import active_fraction, population_sparsity


def variant_cells(cells, variant: dict):
    """A copy of the fitted cells with one variant's sparsity options; `cells` is untouched."""
    options = {key: value for key, value in variant.items() if key != "name"}
    if options.get("sparsity") == "kwta":
        options["sparsity_k"] = min(options.get("sparsity_k", cells.get_params()["sparsity_k"]), cells.n_cells)
    return copy.copy(cells).set_params(**{**cells.get_params(), **options})


def sparsity_rows(
    data: ModelData, variants: list[dict], groups: pd.DataFrame, spec: DecoderSpec, wall_probes: dict, permutation_rng
) -> list[dict]:
    """Each sparsity mechanism on the same cells: sparseness, decoding, Table 2 and wall tests.

    `wall_probes` maps an experiment name to (probe poses, probe features) of its primary
    condition (its inference probe set), for the experiments that use this model: the
    paper's pair-level t-test and, beside it, the position-level separation-adjusted
    permutation test (`vpce.analysis.wall_statistics`).
    """
    train, test, xy, heading = data.train_test()
    evaluation_ids = data.poses.loc[test, "obs_id"].to_numpy()
    dense_wall_probes = {
        name: (probes, data.cells.transform(features)) for name, (probes, features) in wall_probes.items()
    }
    rows = []
    for variant in variants:
        cells = variant_cells(data.cells, variant)
        activations = cells.apply_sparsity(data.activations)
        row = {
            "variant": variant["name"],
            "population_sparsity": float(np.nanmean(population_sparsity(activations))),
            "active_fraction": float(active_fraction(activations).mean()),
        }
        decoded = evaluate_decoder(
            activations[train], xy[train], heading[train], activations[test], xy[test], heading[test], spec
        )
        row["median_error_m"] = decoded["median_error_m"]
        row["heading_accuracy"] = decoded["heading_accuracy"]
        table = spatial_encoding(groups, evaluation_ids, activations[test]) if len(groups) else pd.DataFrame()
        for grouping in GROUPINGS:
            value = np.nan
            if len(table):
                match = table[
                    (table["grouping"] == grouping) & (table["metric"] == "cosine") & (table["pairs"] == "reference")
                ]
                value = float(match["mean"].iloc[0]) if len(match) else np.nan
            row[f"cosine_{grouping}"] = value
        for name, (probes, dense_probes) in dense_wall_probes.items():
            probe_activations = cells.apply_sparsity(dense_probes)
            values = side_similarity(side_pairs(probes), probes["obs_id"].to_numpy(), probe_activations)
            tests = same_vs_opposite_tests(values).set_index("metric")
            row[f"{name}_cosine_t"] = float(tests.loc["cosine", "t_student"])
            row[f"{name}_cosine_p"] = float(tests.loc["cosine", "p_student"])
            cosine = dyads(values[values["metric"] == "cosine"], probes)
            position = position_permutation(cosine, position_sides(probes), adjust_separation=True, rng=permutation_rng)
            row[f"{name}_cosine_effect_position"] = position["effect"]
            row[f"{name}_cosine_p_position"] = position["p_value"]
        rows.append(row)
    return rows
