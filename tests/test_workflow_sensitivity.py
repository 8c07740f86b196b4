"""Other clusterings and the sensitivity study, added to a finished run in one Snakemake run
that both tests read (each study alone is a partial DAG on a copy of the shared smoke run;
together they share the copy, the Snakemake start and the DAG)."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from conftest import ROUND_TRIP_TABLES, copy_of_smoke_run, jobs_run, run_snakemake, seed_dir
from vpce.config import GROUPING_RULES
from vpce.io import read_metadata

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_b")]

OTHER_CLUSTERINGS = ["agglomerative", "gmm", "motion"]


def sensitivity_settings(config: dict) -> dict:
    """Three settings: `fov_closer` sets the field of view to its default and lowers the
    Close threshold (a module: the pipeline again), `closer` lowers the threshold alone (a
    threshold setting on the default run's files), `same_close` sets it to its default."""
    default_close = config["spatial_encoding"]["close_max_m"]
    closer = round(default_close * 0.75, 3)
    return {
        "fov_closer": {"camera.hfov_deg": config["camera"]["hfov_deg"], "spatial_encoding.close_max_m": closer},
        "closer": {"spatial_encoding.close_max_m": closer},
        "same_close": {"spatial_encoding.close_max_m": default_close},
    }


@pytest.fixture(scope="module")
def studied_run(smoke_run, tmp_path_factory):
    """(copy, its config, the Snakemake run's log) of a copy of the shared smoke run with
    `cells.clusterings` (the three other clusterings at the largest k) and `sensitivity`
    added, run once."""
    config = smoke_run[1]
    k = config["cells"]["k"][-1]
    cells = dict(config["cells"], clusterings={name: [k] for name in OTHER_CLUSTERINGS})
    config = dict(config, cells=cells, sensitivity={"settings": sensitivity_settings(config)})
    copy = copy_of_smoke_run(smoke_run, tmp_path_factory.mktemp("studied") / "run", config)
    result = run_snakemake(copy)
    return copy, config, result.stdout + result.stderr


def test_other_clusterings_join_the_tables_and_leave_the_k_means_results_as_they_were(smoke_run, studied_run):
    """`cells.clusterings` added to a copy of the smoke run: only the new models' jobs, the
    tables and the sensitivity study's run; every per-model table gains the clustering
    column, and its k-means rows equal the run without it; the paper's comparisons and
    claims stay byte-identical; the comparison table and figure hold every model at the
    compared k."""
    from vpce.steps.files import kmeans_rows

    workdir = smoke_run[0]
    copy, config, log = studied_run
    k, others = config["cells"]["k"][-1], OTHER_CLUSTERINGS
    outputs = [line for line in log.splitlines() if "output:" in line and "results/sensitivity/" not in line]
    fitted = re.findall(r"cells/\w+_k([\w-]+)\.parquet", "\n".join(outputs))
    assert fitted and all("-" in label for label in fitted), fitted  # no k-means fit of the run reran
    assert not set(jobs_run(log)) & {"simulate", "extract_features", "render_probes"}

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


def test_a_sensitivity_setting_is_the_workflow_again_and_a_threshold_setting_reuses_the_default_run(
    smoke_run, studied_run
):
    """`sensitivity` with three settings (`sensitivity_settings`), on a default run with
    other clusterings (whose tables then carry a `clustering` column). `fov_closer` is a
    module, the pipeline again under results/sensitivity/<setting>/, without the held-out
    walk (no claim reads it) and the other clusterings. `closer` reuses the default run's
    files up to the groups, and its Table 2 and paper comparison equal the module's byte for
    byte. `same_close` gives the shared smoke run's claims back."""
    workdir = smoke_run[0]
    copy, config, log = studied_run
    ran = set(jobs_run(log))
    closer = config["sensitivity"]["settings"]["closer"]["spatial_encoding.close_max_m"]
    assert {"sensitivity_tables", "all", "sensitivity_fov_closer_paper_comparison"} <= ran, ran
    grouping_rules = {f"sensitivity_{GROUPING_RULES}_{rule}" for rule in ("draw_groups", "paper_comparison")}
    assert grouping_rules <= ran, ran
    assert not {rule for rule in ran if rule.startswith(("sensitivity_closer_", "sensitivity_same_close_"))}, ran
    left_out = ("held_out", "held_out_features", "decode_raw_features", "remapping")  # no claim reads them
    assert not {rule for rule in ran if rule.startswith("sensitivity_") and rule.endswith(left_out)}, ran
    assert not ran & {"simulate", "extract_features"}, "the default run's walks are left as they were"
    seed = config["seeds"][0]
    default_run = seed_dir(workdir, config)

    def setting_run(name):
        return copy / f"results/sensitivity/{name}/results/seed{seed}"

    assert not (setting_run("fov_closer") / "open/held_out").exists()
    module_decoding = pd.read_csv(setting_run("fov_closer") / "tables/decoding.csv")
    assert len(module_decoding) and "raw_features" not in set(module_decoding["decoder"])
    assert pd.read_csv(setting_run("fov_closer") / "tables/remapping.csv").empty
    assert not (setting_run("closer") / "open/observations.parquet").exists(), "the default run's walk is reused"
    comparison = ("paper_vs_run_table1", "paper_vs_run_table2", "paper_vs_run_wall_tests", "paper_df_inference")
    for table in ("spatial_encoding", "claims", *comparison):
        module_bytes = (setting_run("fov_closer") / f"tables/{table}.csv").read_bytes()
        assert (setting_run("closer") / f"tables/{table}.csv").read_bytes() == module_bytes, table
    for table in ("spatial_encoding", "claims", *comparison):
        default_bytes = (default_run / f"tables/{table}.csv").read_bytes()
        assert (setting_run("same_close") / f"tables/{table}.csv").read_bytes() == default_bytes, table
    assert "clustering" in pd.read_csv(seed_dir(copy, config) / "tables/spatial_encoding.csv").columns
    assert (setting_run("closer") / "tables/spatial_encoding.csv").read_bytes() != (
        default_run / "tables/spatial_encoding.csv"
    ).read_bytes(), "the lower threshold changes the Close groups"
    verdicts = pd.read_csv(copy / "results/tables/sensitivity.csv")
    by_setting = verdicts.pivot_table(index=["claim", "scope"], columns="setting", values="verdict", aggfunc="first")
    assert (by_setting["default"] == by_setting["same_close"]).all()
    assert (by_setting["closer"] == by_setting["fov_closer"]).all()
    assert set(verdicts.loc[verdicts["setting"] == "closer", "changes"]) == {f"spatial_encoding.close_max_m={closer}"}
    summary = pd.read_csv(copy / "results/tables/sensitivity_claims.csv").set_index(["claim", "scope"])
    n_holds = (by_setting.drop(columns="default") == "holds").sum(axis=1)
    assert (summary["n_holds"] == n_holds.reindex(summary.index)).all()
    assert (copy / "results/figures/sensitivity.png").stat().st_size > 0
