"""The opt-in studies added to a finished run: other clusterings, robustness, arena scale."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from conftest import (
    REPO,
    ROUND_TRIP_TABLES,
    copy_of_smoke_run,
    jobs_run,
    newest_log,
    rerun_with,
    rules_run,
    run_snakemake,
    seed_dir,
)
from vpce.io import read_metadata

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_a")]


def test_other_clusterings_join_the_tables_and_leave_the_k_means_results_as_they_were(smoke_run, tmp_path):
    """`cells.clusterings` added to a copy of the smoke run: only the new models' jobs and the
    tables run; every per-model table gains the clustering column, and its k-means rows equal
    the run without it; the paper's comparisons and claims stay byte-identical; the
    comparison table and figure hold every model at the compared k."""
    from vpce.steps.files import kmeans_rows

    workdir, config = smoke_run
    k = config["cells"]["k"][-1]
    others = ["agglomerative", "gmm", "motion"]
    config = dict(config, cells=dict(config["cells"], clusterings={name: [k] for name in others}))
    copy = copy_of_smoke_run(smoke_run, tmp_path / "clusterings", config)
    result = run_snakemake(copy)
    log = result.stdout + result.stderr
    fitted = re.findall(
        r"cells/\w+_k([\w-]+)\.parquet", "\n".join(line for line in log.splitlines() if "output:" in line)
    )
    assert fitted and all("-" in label for label in fitted), fitted  # no k-means fit reran
    assert not rules_run(result) & {"simulate", "extract_features", "render_probes"}

    before, after = seed_dir(workdir, config) / "tables", seed_dir(copy, config) / "tables"
    n_models = len(config["cells"]["arenas"]) * len(config["features"]["methods"])
    for name in ROUND_TRIP_TABLES:
        table = pd.read_csv(after / f"{name}.csv")
        assert table.columns[table.columns.get_loc("k") + 1] == "clustering", name
        assert set(table["clustering"].dropna()) == {"kmeans", *others}, name
        pd.testing.assert_frame_equal(
            kmeans_rows(table), pd.read_csv(before / f"{name}.csv"), check_dtype=False, obj=name
        )
    for name in ("paper_vs_run_table1", "paper_vs_run_table2", "paper_vs_run_wall_tests", "claims"):
        assert (after / f"{name}.csv").read_bytes() == (before / f"{name}.csv").read_bytes(), name

    comparison = pd.read_csv(after / "clusterings.csv")
    assert len(comparison) == n_models * (1 + len(others)) and set(comparison["k"]) == {k}
    assert (
        comparison.groupby(["arena", "method"])["clustering"]
        .apply(list)
        .map(lambda names: names == ["kmeans", *others])
        .all()
    )
    quality = pd.read_csv(after / "clustering_quality.csv")
    assert np.allclose(
        comparison["silhouette"],
        comparison.merge(quality, on=["arena", "method", "k", "clustering"])["silhouette_y"],
    )
    controls = comparison.groupby(["arena", "method"])["random_centroids_median_error_m_per_image"].nunique()
    assert (controls == 1).all(), "the random-centroid control of a k does not depend on the clustering"
    assert (seed_dir(copy, config) / "figures/clusterings.png").stat().st_size > 0
    across = pd.read_csv(copy / "results/tables/clusterings.csv")
    assert (across["n_seeds"] == 1).all() and len(across) == len(comparison)

    # The claims decode the same queries as analyse_model: their medians are the table's.
    claims = pd.read_csv(after / "clustering_claims.csv")
    assert len(claims) == n_models * (len(others) + 1 + len(others))
    assert (
        set(claims["verdict"]) <= {"better", "worse", "no difference"} and (claims["p_holm"] >= claims["p_value"]).all()
    )
    split = claims["split"].iloc[0]
    merged = claims.merge(comparison, on=["arena", "method", "k", "clustering"])
    np.testing.assert_allclose(merged["median_error_m"], merged[f"median_error_m_{split}"], rtol=1e-6)
    control = merged[merged["baseline"] == "random_centroids"]
    np.testing.assert_allclose(
        control["baseline_median_error_m"], control[f"random_centroids_median_error_m_{split}"], rtol=1e-6
    )
    assert (claims.groupby(["arena", "method"])["n_stops"].nunique() == 1).all()
    counted = pd.read_csv(copy / "results/tables/clustering_claims.csv")
    assert len(counted) == len(claims) and (counted["n_seeds"] == 1).all()
    for verdict in ("better", "worse", "no difference"):
        np.testing.assert_array_equal(counted[f"n_{verdict.replace(' ', '_')}"], claims["verdict"].eq(verdict))

    arena, method = config["cells"]["arenas"][0], config["features"]["methods"][0]
    gmm = pq.read_table(seed_dir(copy, config) / f"{arena}/cells/{method}_k{k}-gmm.parquet")
    assert "variance" in gmm.column_names
    assert read_metadata(seed_dir(copy, config) / f"{arena}/cells/{method}_k{k}-motion.parquet")["model"] == {
        "arena": arena,
        "method": method,
        "k": k,
        "clustering": "motion",
        "seed": config["seeds"][0],
    }


def test_robustness_measures_every_model_under_each_perturbation(smoke_run, tmp_path):
    """`robustness` added to a copy of the smoke run: an image perturbation and three that
    render again (the world, the light, the pose). Only the new jobs run; every model has a
    strength-0 row that is its unperturbed self (PV correlation 1, every best cell kept) and a
    row per strength; each model and perturbation has its sentence; no other table changes."""
    workdir, config = smoke_run
    # brightness 0.001 (a quarter of a grey level) rounds back to the same pixels: its row
    # must equal the unperturbed one, through perturb, extraction and alignment.
    perturbations = {
        "brightness": [0.001],
        "blur": [3.0],
        "landmark_removed": [4],
        "light_direction": [180],
        "position_jitter": [0.3],
    }
    k = config["cells"]["k"][-1]
    robustness = {"n_poses": 12, "n_shuffles": 19, "figure_k": k, "perturbations": perturbations}
    copy, config, ran = rerun_with(smoke_run, tmp_path / "robustness", robustness=robustness)
    assert ran == {
        "perturb",
        "extract_perturbed_features",
        "model_robustness",
        "robustness_tables",
        "summarise_replicates",
        "summarise_study_claims",
        "all",
    }, ran
    # An arena's perturbed sets are made, and their features extracted, in one job each.
    jobs = jobs_run(newest_log(copy))
    n_arenas = len(config["cells"]["arenas"])
    assert jobs["perturb"] == jobs["extract_perturbed_features"] == n_arenas, jobs

    tables = seed_dir(copy, config) / "tables"
    table = pd.read_csv(tables / "robustness.csv")
    config_model_columns = ["arena", "method", "k"]
    n_models = len(config["cells"]["arenas"]) * len(config["features"]["methods"]) * len(config["cells"]["k"])
    assert len(table) == n_models * sum(1 + len(s) for s in perturbations.values())
    unperturbed = table[table["strength"] == 0]
    assert np.allclose(unperturbed["pv_correlation"], 1.0) and (unperturbed["same_best_cell"] == 1).all()
    assert (table["n_poses"] == 12).all() and table["chance_p"].between(1 / 20, 1).all()
    measures = ["pv_correlation", "same_best_cell", "median_error_m", "heading_accuracy", "chance_p"]
    no_op = table[table["perturbation"] == "brightness"].set_index([*config_model_columns, "strength"])
    pd.testing.assert_frame_equal(
        no_op.xs(0.001, level="strength")[measures], no_op.xs(0.0, level="strength")[measures], obj="no-op"
    )
    perturbed = table[(table["strength"] > 0) & (table["perturbation"] != "brightness")]
    assert (perturbed["pv_correlation"] < 1).all(), "every perturbation changes some pattern"
    claims = pd.read_csv(tables / "robustness_claims.csv")
    assert len(claims) == n_models * len(perturbations) and claims["claim"].str.len().gt(0).all()
    assert (seed_dir(copy, config) / "figures/robustness.png").stat().st_size > 0
    rendered = pq.read_table(seed_dir(copy, config) / "open/robustness/position_jitter.parquet").to_pandas()
    source = (
        pq.read_table(seed_dir(copy, config) / "open/held_out/observations.parquet").to_pandas().set_index("obs_id")
    )
    moved = np.hypot(
        rendered["x"] - source.loc[rendered["source_obs_id"], "x"].to_numpy(),
        rendered["y"] - source.loc[rendered["source_obs_id"], "y"].to_numpy(),
    )
    assert set(rendered["split"]) == {"perturbed"} and (moved > 0).any()
    for name in ("clustering_quality", "decoding", "claims", "paper_vs_run_table2"):
        assert (tables / f"{name}.csv").read_bytes() == (seed_dir(workdir, config) / f"tables/{name}.csv").read_bytes()
    across = pd.read_csv(copy / "results/tables/robustness.csv")
    assert len(across) == len(table) and (across["n_seeds"] == 1).all()
    breaking = pd.read_csv(copy / "results/tables/robustness_claims.csv")
    assert len(breaking) == len(claims) and (breaking["n_seeds"] == 1).all()
    np.testing.assert_array_equal(breaking["n_breaking"], claims["breaks_at"].notna().astype(int))


def test_the_scale_study_explores_each_size_and_fits_how_many_cells_it_needs(smoke_run, tmp_path):
    """`scale` added to a copy of the smoke run: each size is a generated arena file, explored
    with iterations in proportion to its free area, its cells fitted and decoded on its
    held-out walk with a rate-map extent scaled with its plan (the walks rendered by 2 worker
    processes, `render.threads`); the tables hold every size, k and fraction, and nothing the
    paper's tables read changes."""
    from vpce.analysis.scale import CENSORING, k_needed
    from vpce.world.arena import load_arena
    from vpce.world.free_space import free_space
    from vpce.world.scaling import scaled_arena

    workdir, config = smoke_run
    radii, ks, fractions = [2.61, 3.2], [3, 5], [0.3, 0.4]
    scale = {"template": "open", "circumradii": radii, "methods": ["multimodal"], "k": ks, "error_fractions": fractions}
    render = dict(config["render"], threads=2)  # the new walks rendered by 2 worker processes
    copy, config, ran = rerun_with(smoke_run, tmp_path / "scale", scale=scale, render=render)
    assert ran == {
        "scale_arena",
        "draw_arena",
        "simulate",
        "simulate_held_out",
        "extract_features",
        "extract_held_out_features",
        "fit_cells",
        "draw_groups",
        "analyse_model",
        "scale_study",
        "scale_relation",
        "summarise_replicates",
        "all",
    }, ran

    template = yaml.safe_load((REPO / "resources/arenas/open.yaml").read_text())
    radius = config["robot"]["collision_radius"]
    run = seed_dir(copy, config)
    table = pd.read_csv(run / "tables/scale.csv")
    assert len(table) == len(radii) * len(ks) and set(table["split"]) == {"held_out_walk"}
    for circumradius in radii:
        name = f"open_r{round(circumradius * 100)}"
        arena = load_arena(copy / f"results/arenas/{name}.yaml")
        assert arena.landmarks == scaled_arena(template, circumradius, name, 2 * radius).landmarks
        area_ratio = (
            free_space(arena, radius).area_m2
            / free_space(load_arena(REPO / "resources/arenas/open.yaml"), radius).area_m2
        )
        iterations = round(config["exploration"]["iterations"] * area_ratio)
        assert "in 2 worker processes" in (run / f"logs/simulate/{name}.log").read_text()
        observed = read_metadata(run / f"{name}/observations.parquet")
        assert observed["exploration"]["iterations"] == iterations
        assert (table.loc[table["arena"] == name, "iterations"] == iterations).all()
        fields = read_metadata(run / f"{name}/analysis/multimodal_k{ks[0]}.place_fields.parquet")
        assert fields["rate_maps"]["extent_m"] == pytest.approx(
            config["analysis"]["rate_maps"]["extent_m"] * circumradius / 2.61
        )
    needed = pd.read_csv(run / "tables/scale_k_needed.csv")
    assert len(needed) == len(radii) * 2 * len(fractions) and set(needed["censoring"]) <= set(CENSORING)
    for row in needed.itertuples():
        rows = table[table["arena"] == row.arena].sort_values("k")
        value, censoring = k_needed(rows["k"], rows[f"{row.decoder}_error_share"], row.error_fraction)
        assert censoring == row.censoring
        assert value == pytest.approx(row.k_needed) if censoring != "above_grid" else np.isnan(row.k_needed)
    relation = pd.read_csv(copy / "results/tables/scale_relation.csv")
    assert len(relation) == 2 * len(fractions) and relation["statement"].str.len().gt(0).all()
    assert (copy / "results/figures/scale_relation.png").stat().st_size > 0 and (run / "figures/scale.png").exists()
    for name in ("clustering_quality", "decoding", "claims", "paper_vs_run_table2", "coverage"):
        assert (run / f"tables/{name}.csv").read_bytes() == (
            seed_dir(workdir, config) / f"tables/{name}.csv"
        ).read_bytes()
