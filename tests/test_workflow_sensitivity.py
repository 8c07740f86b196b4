"""The sensitivity study added to a finished run: module settings and threshold settings."""

from __future__ import annotations

import pandas as pd
import pytest

from conftest import rerun_with, seed_dir
from vpce.config import GROUPING_RULES

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_b")]


def test_a_sensitivity_setting_is_the_workflow_again_and_a_threshold_setting_reuses_the_default_run(
    smoke_run, tmp_path
):
    """`sensitivity` with three settings, on a default run with another clustering (whose
    tables then carry a `clustering` column). `fov_closer` sets the field of view to its
    default and lowers the Close threshold: a module, the pipeline again under
    results/sensitivity/<setting>/, without the held-out walk (no claim reads it) and the
    other clustering. `closer` lowers the threshold alone, so it reuses the default run's
    files up to the groups, and its Table 2 and paper comparison equal the module's byte for
    byte. `same_close` sets the threshold to its default and gives the shared smoke run's
    claims back."""
    workdir, config = smoke_run
    default_close = config["spatial_encoding"]["close_max_m"]
    closer = round(default_close * 0.75, 3)
    settings = {
        "fov_closer": {"camera.hfov_deg": config["camera"]["hfov_deg"], "spatial_encoding.close_max_m": closer},
        "closer": {"spatial_encoding.close_max_m": closer},
        "same_close": {"spatial_encoding.close_max_m": default_close},
    }
    cells = dict(config["cells"], clusterings={"agglomerative": [config["cells"]["k"][-1]]})
    copy, config, ran = rerun_with(smoke_run, tmp_path / "sensitivity", sensitivity={"settings": settings}, cells=cells)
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
