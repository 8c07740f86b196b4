"""Clusterings beyond k-means in the tables (issue 15, part 2): model labels, the
clustering column that appears only with them, the k-means rows the paper's comparisons
keep, the comparison table, and the config keys."""

from __future__ import annotations

import copy
import re
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake.utils import validate
from snakemake_interface_common.exceptions import WorkflowError

from conftest import REPO
from vpce.analysis.clusterings import (
    CLAIM_COLUMNS,
    clustering_claims,
    clustering_comparison,
    compared_ks,
    hodges_lehmann,
    paired_decoding_test,
)
from vpce.config import MODEL_LABEL_PATTERN, compared_model_labels, model_label, model_labels, parse_model_label
from vpce.config_checks import ConfigError, check_config
from vpce.encoding.clusterings import CLUSTERINGS, KMEANS
from vpce.encoding.place_cells import VisualPlaceCells
from vpce.steps.cells import quality_table
from vpce.steps.files import kmeans_rows, model_columns, model_key_columns, model_of, with_clustering_column

SCHEMA = REPO / "workflow/schemas/config.schema.yaml"


@pytest.fixture
def config(monkeypatch):
    monkeypatch.chdir(REPO)
    return copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))


def test_a_model_label_names_k_and_clustering_and_k_means_keeps_its_old_name():
    assert model_label(100) == "100"
    assert model_label(100, "gmm") == "100-gmm"
    for k, clustering in [(3, KMEANS), (100, "agglomerative"), (500, "gmm"), (20, "motion")]:
        label = model_label(k, clustering)
        assert parse_model_label(label) == (k, clustering)
        assert re.fullmatch(MODEL_LABEL_PATTERN, label)
    assert not re.fullmatch(MODEL_LABEL_PATTERN, "100-spectral")
    assert not re.fullmatch(MODEL_LABEL_PATTERN, "100-kmeans")  # k-means has one name only


def test_model_labels_list_k_means_first_then_each_clustering(config):
    assert model_labels(config) == [str(k) for k in config["cells"]["k"]]
    config["cells"]["clusterings"] = {"gmm": [100], "motion": [20, 100]}
    assert model_labels(config) == [*map(str, config["cells"]["k"]), "100-gmm", "20-motion", "100-motion"]


def test_a_jobs_model_has_a_clustering_only_when_it_is_not_k_means():
    wildcards = SimpleNamespace(arena="open", method="cnn", k="5", seed="7")
    assert model_of(wildcards) == {"arena": "open", "method": "cnn", "k": 5, "seed": 7}
    assert list(model_columns(model_of(wildcards))) == ["arena", "method", "k"]
    wildcards.k = "5-gmm"
    model = model_of(wildcards)
    assert model == {"arena": "open", "method": "cnn", "k": 5, "clustering": "gmm", "seed": 7}
    assert model_columns(model) == {"arena": "open", "method": "cnn", "k": 5, "clustering": "gmm"}


def test_the_config_schema_and_the_estimator_know_the_same_clusterings():
    schema = yaml.safe_load(SCHEMA.read_text())
    named = schema["properties"]["cells"]["properties"]["clusterings"]["properties"]
    assert (KMEANS, *named) == CLUSTERINGS
    for clustering in CLUSTERINGS:
        VisualPlaceCells(n_cells=2, clustering=clustering)._check_options()


def test_an_unknown_clustering_or_a_bad_k_is_refused_by_the_schema(config):
    config["cells"]["clusterings"] = {"spectral": [100]}
    with pytest.raises(WorkflowError, match="spectral"):
        validate(config, str(SCHEMA))
    config["cells"]["clusterings"] = {"gmm": [1]}
    with pytest.raises(WorkflowError, match="minimum"):
        validate(config, str(SCHEMA))


def test_a_clusterings_k_must_be_a_k_means_k_the_data_can_give(config):
    config["cells"]["clusterings"] = {"gmm": [100, 50]}
    validate(config, str(SCHEMA))
    with pytest.raises(ConfigError, match=r"^cells.clusterings.gmm: k = \[50\] not in cells.k \[10, 20, 100, 500\]"):
        check_config(config)
    config["cells"]["k"] = [100, 50000]
    config["cells"]["clusterings"] = {"gmm": [100, 50000]}
    with pytest.raises(ConfigError, match=r"^cells.k: \[50000\] exceed the formation observations"):
        check_config(config)


def per_model_rows():
    """Two models of k = 5 (k-means, gmm), one of k = 3, and a raw-feature row (no k)."""
    return pd.DataFrame(
        {
            "arena": ["open"] * 4,
            "method": ["cnn"] * 4,
            "k": [5, 5, 3, np.nan],
            "clustering": [np.nan, "gmm", np.nan, np.nan],
            "value": [1.0, 2.0, 3.0, 4.0],
        }
    )


def test_the_clustering_column_names_k_means_rows_and_leaves_rows_of_no_model_empty():
    table = with_clustering_column(per_model_rows()[["arena", "method", "k", "value", "clustering"]])
    assert list(table.columns) == ["arena", "method", "k", "clustering", "value"]
    assert table["clustering"].tolist()[:3] == ["kmeans", "gmm", "kmeans"]
    assert pd.isna(table["clustering"].iloc[3])
    assert model_key_columns(table) == ["arena", "method", "k", "clustering"]


def test_a_table_of_k_means_models_only_is_left_as_it_is():
    table = per_model_rows().drop(columns="clustering")
    assert with_clustering_column(table) is table
    assert kmeans_rows(table) is table
    assert model_key_columns(table) == ["arena", "method", "k"]


def test_the_k_means_rows_keep_raw_feature_rows_and_drop_the_column():
    rows = kmeans_rows(with_clustering_column(per_model_rows()))
    assert "clustering" not in rows.columns
    assert rows["value"].tolist() == [1.0, 3.0, 4.0]


def test_table_1_gains_the_clustering_column_only_with_another_clustering():
    metrics = {"silhouette": 0.1, "davies_bouldin": 2.0, "calinski_harabasz": 30.0, "n_formation": 40}
    kmeans_only = quality_table([{"arena": "open", "method": "cnn", "k": k, "seed": 7, **metrics} for k in (5, 3)])
    assert list(kmeans_only.columns[:3]) == ["arena", "method", "k"] and "clustering" not in kmeans_only
    assert kmeans_only["k"].tolist() == [3, 5]
    mixed = quality_table(
        [
            {"arena": "open", "method": "cnn", "k": 5, "clustering": "gmm", "seed": 7, **metrics},
            {"arena": "open", "method": "cnn", "k": 5, "seed": 7, **metrics},
        ]
    )
    assert list(mixed.columns[:4]) == ["arena", "method", "k", "clustering"]
    assert mixed["clustering"].tolist() == ["gmm", "kmeans"]


def comparison_inputs():
    key = {"arena": "open", "method": "cnn"}
    quality = pd.DataFrame(
        [
            {**key, "k": 3, "clustering": "kmeans", "silhouette": 0.3, "davies_bouldin": 1.0, "calinski_harabasz": 9.0},
            {**key, "k": 5, "clustering": "kmeans", "silhouette": 0.5, "davies_bouldin": 1.5, "calinski_harabasz": 8.0},
            {**key, "k": 5, "clustering": "gmm", "silhouette": 0.2, "davies_bouldin": 2.5, "calinski_harabasz": 7.0},
        ]
    )
    # Only cosine, reference-to-member rows are compared: the others hold -1 to show it.
    spatial = pd.DataFrame(
        [
            {
                **key,
                "k": k,
                "clustering": clustering,
                "grouping": grouping,
                "metric": metric,
                "pairs": pairs,
                "mean": value if (metric, pairs) == ("cosine", "reference") else -1.0,
            }
            for k, clustering, base in [(3, "kmeans", 0.0), (5, "kmeans", 0.1), (5, "gmm", 0.2)]
            for grouping, value in [("Close-Same", 0.9 - base), ("Distant-Different", 0.4 + base)]
            for metric in ("cosine", "pearson")
            for pairs in ("reference", "within")
        ]
    )
    decoding = pd.DataFrame(
        [
            {
                **key,
                "k": 5,
                "clustering": "kmeans",
                "split": "per_image",
                "decoder": "place_cells",
                "median_error_m": 0.4,
            },
            {**key, "k": 5, "clustering": "gmm", "split": "per_image", "decoder": "place_cells", "median_error_m": 0.6},
            {
                **key,
                "k": 5,
                "clustering": "kmeans",
                "split": "per_image",
                "decoder": "random_centroids",
                "median_error_m": 0.7,
            },
            {
                **key,
                "k": 5,
                "clustering": "gmm",
                "split": "per_image",
                "decoder": "random_centroids",
                "median_error_m": 0.7,
            },
            {
                **key,
                "k": np.nan,
                "clustering": np.nan,
                "split": "per_image",
                "decoder": "raw_features",
                "median_error_m": 0.3,
            },
        ]
    )
    return quality, spatial, decoding


def test_the_comparison_has_a_row_per_model_at_each_compared_k_with_its_own_numbers():
    quality, spatial, decoding = comparison_inputs()
    assert compared_ks(quality) == [5]
    table = clustering_comparison(quality, spatial, decoding=decoding)
    assert table[["k", "clustering"]].values.tolist() == [[5, "kmeans"], [5, "gmm"]]
    assert table["silhouette"].tolist() == [0.5, 0.2]
    np.testing.assert_allclose(table["cosine_Close-Same"], [0.8, 0.7])
    np.testing.assert_allclose(table["close_same_minus_distant_different"], [0.8 - 0.5, 0.7 - 0.6])
    assert table["median_error_m_per_image"].tolist() == [0.4, 0.6]
    assert table["random_centroids_median_error_m_per_image"].tolist() == [0.7, 0.7]
    assert "median_spatial_information" not in table.columns and "fraction_place_cells" not in table.columns


def test_a_comparison_without_another_clustering_is_refused():
    quality, spatial, _ = comparison_inputs()
    with pytest.raises(ValueError, match="no clustering other than k-means"):
        clustering_comparison(quality[quality["clustering"] == "kmeans"], spatial)
    with pytest.raises(ValueError, match="no clustering other than k-means"):
        clustering_comparison(quality.drop(columns="clustering"), spatial)


def test_compared_models_are_the_k_means_cells_of_each_compared_k_and_the_clusterings(config):
    config["cells"]["clusterings"] = {"gmm": [100, 20], "motion": [100]}
    assert compared_model_labels(config) == ["20", "100", "100-gmm", "20-gmm", "100-motion"]
    config["cells"]["clusterings"] = {}
    assert compared_model_labels(config) == []


def test_a_code_better_at_every_stop_is_better_and_the_unit_is_the_stop():
    rng = np.random.default_rng(0)
    stops = np.repeat(np.arange(30), 8)
    baseline = rng.uniform(0.5, 1.5, size=len(stops))
    better = paired_decoding_test(baseline - 0.2, baseline, stops)
    assert (better["n_queries"], better["n_stops"], better["n_differing_stops"]) == (240, 30, 30)
    assert better["hodges_lehmann_m"] == pytest.approx(-0.2) and better["signed_rank_sum"] == -465  # -(1 + ... + 30)
    assert better["p_value"] < 1e-6  # 30 stops all one way: Wilcoxon's exact p is 2 / 2**30
    same = paired_decoding_test(baseline, baseline, stops)
    assert same["p_value"] == 1.0 and same["signed_rank_sum"] == 0 and same["n_differing_stops"] == 0
    # Per-image noise that cancels within each stop is no evidence: the stop is the unit.
    cancelling = baseline + np.tile([0.3, -0.3], 120)
    assert paired_decoding_test(cancelling, baseline, stops)["p_value"] == 1.0
    with pytest.raises(ValueError, match="same queries"):
        paired_decoding_test(baseline[:-1], baseline, stops)


def claims_of(errors, baseline, stops):
    """The claims table of one paired test."""
    test = paired_decoding_test(errors, baseline, stops)
    row = {"arena": "open", "method": "cnn", "k": 100, "clustering": "gmm", "baseline": "kmeans", "split": "s"}
    return clustering_claims(pd.DataFrame([row | test])).iloc[0]


def test_the_direction_is_the_tests_not_the_median_stops():
    """The verdict's direction is the signed-rank sum's: a code better wherever it differs
    is better though most stops do not differ (median difference 0), and a code with many
    small gains and fewer large losses is worse (median difference below 0)."""
    stops = np.arange(20)
    baseline = np.full(20, 1.0)
    mostly_equal = baseline.copy()
    mostly_equal[:9] -= np.linspace(0.05, 0.15, 9)
    row = claims_of(mostly_equal, baseline, stops)
    assert (row["verdict"], row["n_differing_stops"]) == ("better", 9) and row["p_holm"] < 0.05
    assert "the 9 of 20 stops that differ" in row["claim"]
    stops = np.arange(50)
    baseline = np.full(50, 1.0)
    mixed = baseline + np.r_[-np.linspace(0.0005, 0.001, 26), np.linspace(0.9, 1.1, 24)]
    assert np.median(mixed - baseline) < 0
    row = claims_of(mixed, baseline, stops)
    assert row["verdict"] == "worse" and row["signed_rank_sum"] > 0


def test_five_stops_cannot_reach_significance():
    row = claims_of(np.zeros(5), np.ones(5), np.arange(5))
    assert row["p_value"] == pytest.approx(0.0625) and row["verdict"] == "no difference"
    assert "not distinguishably from the k-means cells" in row["claim"]


def test_claims_are_holm_adjusted():
    def row(clustering, signed_rank_sum, p):
        return {
            "arena": "open",
            "method": "cnn",
            "k": 100,
            "clustering": clustering,
            "baseline": "kmeans",
            "split": "held_out_walk",
            "n_queries": 80,
            "n_stops": 10,
            "n_differing_stops": 10,
            "median_error_m": 0.5,
            "baseline_median_error_m": 0.5,
            "hodges_lehmann_m": 0.0,
            "signed_rank_sum": signed_rank_sum,
            "p_value": p,
        }

    claims = clustering_claims(
        pd.DataFrame([row("gmm", 40, 0.001), row("motion", -30, 0.01), row("agglomerative", -20, 0.04)])
    )
    assert claims["p_holm"].tolist() == pytest.approx([0.003, 0.02, 0.04])
    assert claims["verdict"].tolist() == ["worse", "better", "better"]
    assert claims["claim"][1].startswith("this seed's motion cells (open, cnn, k = 100) decode the held_out_walk")
    two = clustering_claims(pd.DataFrame([row("gmm", 40, 0.03), row("motion", -30, 0.04)]))
    assert two["verdict"].tolist() == ["no difference", "no difference"]
    assert clustering_claims(pd.DataFrame()).columns.tolist() == CLAIM_COLUMNS


def test_the_claims_step_without_a_held_out_walk_decodes_the_per_image_split_as_analyse_model_does(tmp_path):
    """No held-out walk: the claims decode the evaluation images against the formation
    images, the queries, decoder and random-centroid control of `decoding_with_baselines`,
    so the claims' medians are the decoding table's."""
    from vpce.analysis.decoding import decoding_with_baselines, per_image_split
    from vpce.analysis.model import ModelData
    from vpce.encoding.place_cells import cells_to_table
    from vpce.io import frame_table, vector_table, write_table
    from vpce.steps.analysis import clustering_claims as claims_step
    from vpce.steps.analysis import decoder_spec, model_rng
    from vpce.steps.files import read_cells

    rng = np.random.default_rng(3)
    stops = np.repeat(np.arange(24), 8)
    xy = np.repeat(rng.uniform(-2, 2, size=(24, 2)), 8, axis=0)
    heading = np.tile(np.arange(8), 24)
    poses = pd.DataFrame(
        {
            "obs_id": np.arange(len(stops)),
            "stop": stops,
            "x": xy[:, 0],
            "y": xy[:, 1],
            "heading": heading,
            "split": np.where(heading < 6, "formation", "evaluation"),
        }
    )
    centres = rng.uniform(-2, 2, size=(12, 2))
    features = np.exp(-((xy[:, None] - centres[None]) ** 2).sum(axis=2)) + rng.normal(0, 0.05, (len(stops), 12))
    features = features.astype(np.float32)
    write_table(tmp_path / "observations.parquet", frame_table(poses, {"kind": "observations"}))
    write_table(tmp_path / "features.parquet", vector_table(poses["obs_id"], "feature", features, {"kind": "features"}))
    formation = poses["split"].eq("formation").to_numpy()
    files = {"open.cnn.observations": str(tmp_path / "observations.parquet")}
    files["open.cnn.features"] = str(tmp_path / "features.parquet")
    fitted = {}
    for label, clustering in (("6", "kmeans"), ("6-agglomerative", "agglomerative")):
        fitted[label] = VisualPlaceCells(n_cells=6, clustering=clustering, random_state=0).fit(features[formation])
        write_table(tmp_path / f"{label}.parquet", cells_to_table(fitted[label], {"kind": "cells"}))
        files[f"open.cnn.{label}"] = str(tmp_path / f"{label}.parquet")
    settings = {"n_neighbors": 3, "metric": "euclidean", "recall_radii_m": [0.5], "weights": "uniform"}
    claims_step(files, ["6", "6-agglomerative"], 1, {"open": settings}, {"open": "open"}, tmp_path / "claims.csv")
    claims = pd.read_csv(tmp_path / "claims.csv")
    assert claims[["clustering", "baseline"]].values.tolist() == [
        ["kmeans", "random_centroids"],
        ["agglomerative", "kmeans"],
        ["agglomerative", "random_centroids"],
    ]
    assert (
        (claims["split"] == "per_image").all() and (claims["n_queries"] == 48).all() and (claims["n_stops"] == 24).all()
    )
    for label, clustering in (("6", "kmeans"), ("6-agglomerative", "agglomerative")):
        data = ModelData(poses=poses, features=features, cells=read_cells(files[f"open.cnn.{label}"]))
        model = {"seed": 1, "method": "cnn", "k": 6}
        split = per_image_split(poses["split"])
        chance = {split.name: model_rng(model, f"decoding_chance:{split.name}", "open")}
        rows = decoding_with_baselines(
            data, [split], decoder_spec(settings), model_rng(model, "decoding", "open"), chance
        )
        medians = {row["decoder"]: row["median_error_m"] for row in rows}
        mine = claims[claims["clustering"] == clustering]  # CSV numbers have 6 significant digits
        assert mine["median_error_m"].tolist() == pytest.approx([medians["place_cells"]] * len(mine), rel=5e-6)
        control = mine[mine["baseline"] == "random_centroids"]["baseline_median_error_m"]
        assert control.tolist() == pytest.approx([medians["random_centroids"]], rel=5e-6)


@pytest.mark.parametrize("n", [1, 2, 7, 300, 301])
def test_hodges_lehmann_is_the_median_of_every_walsh_average_in_bounded_memory(n):
    rng = np.random.default_rng(n)
    for differences in (
        rng.normal(size=n),
        np.round(rng.normal(size=n), 1),  # ties
        np.where(rng.random(n) < 0.6, 0.0, rng.standard_t(1, size=n)),  # mostly zero, heavy tails
        np.full(n, -0.25),
        np.repeat([1.0, np.nextafter(1.0, 2.0)], (n + 1) // 2)[:n],  # values a float apart
    ):
        walsh = (differences[:, None] + differences[None, :])[np.triu_indices(n)] / 2
        expected = float(np.median(walsh))
        assert hodges_lehmann(differences) == expected
        # Memory for 50 averages: from n = 300 on, binned passes before the median's range fits.
        assert hodges_lehmann(differences, max_averages=50) == expected
