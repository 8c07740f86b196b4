"""The opt-in studies added to a finished run: robustness, arena scale (other clusterings and
the sensitivity study: `test_workflow_sensitivity.py`)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from conftest import (
    REPO,
    jobs_run,
    newest_log,
    rerun_with,
    seed_dir,
)
from vpce.io import read_metadata

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_a")]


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
