"""Recorded datasets through the DAG: a simulated walk exported and imported back, and a
config of a recording alone."""

from __future__ import annotations

import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from conftest import ROUND_TRIP_TABLES, copy_of_smoke_run, make_workdir, rules_run, run_snakemake, seed_dir
from vpce.io import read_metadata

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_a")]


def recorded_copy(smoke_run, tmp_path, name="open_recorded"):
    """A copy of the smoke run with the open arena's two walks exported by `vpce
    export-dataset` and added back as the dataset `name` (seeded streams keyed as open's)."""
    from vpce.cli import main

    workdir, config = smoke_run
    copy = copy_of_smoke_run(smoke_run, tmp_path / "recorded")
    run = seed_dir(copy, config) / "open"
    for walk, observations in (
        ("fitted", run / "observations.parquet"),
        ("held_out", run / "held_out/observations.parquet"),
    ):
        assert (
            main(
                [
                    "export-dataset",
                    "--observations",
                    str(observations),
                    "--images",
                    str(copy / f"recording/{walk}"),
                    "--poses",
                    str(copy / f"recording/{walk}.csv"),
                ]
            )
            == 0
        )
    entry = {
        "images": "recording/fitted",
        "poses": "recording/fitted.csv",
        "arena": "resources/arenas/open.yaml",
        "stream_name": "open",
        "held_out": {"images": "recording/held_out", "poses": "recording/held_out.csv"},
    }
    recorded = dict(
        config,
        arenas=[*config["arenas"], name],
        cells=dict(config["cells"], arenas=[*config["cells"]["arenas"], name]),
        datasets={name: entry},
    )
    (copy / "config.yaml").write_text(yaml.safe_dump(recorded, sort_keys=False))
    return copy, recorded


def test_a_recording_of_a_simulated_walk_reproduces_its_tables(smoke_run, tmp_path):
    """The round trip of the dataset recipe: the open arena's walks exported as PNG files and
    poses CSVs, imported as a dataset. Only the new source's jobs run (the simulated ones are
    done), and every model table's rows of the recording equal the simulated arena's, byte
    for byte as CSV text, once the source-name column is dropped. Sparsity's wall-experiment
    columns are left out: a wall experiment forms its cells in the simulated arena, and
    reads no dataset."""
    copy, config = recorded_copy(smoke_run, tmp_path)
    ran = rules_run(run_snakemake(copy))
    assert {"import_dataset", "import_held_out_dataset"} <= ran
    assert not ran & {"simulate", "simulate_held_out", "render_probes"}, ran
    tables = seed_dir(copy, config) / "tables"
    for name in ROUND_TRIP_TABLES:
        table = pd.read_csv(tables / f"{name}.csv", dtype=str, keep_default_na=False)
        walls = [c for c in table.columns if any(c.startswith(f"{e}_") for e in config["wall_experiments"])]
        assert name == "sparsity" or not walls
        table = table.drop(columns=walls)
        simulated = table[table["arena"] == "open"].drop(columns="arena").reset_index(drop=True)
        recorded = table[table["arena"] == "open_recorded"].drop(columns="arena").reset_index(drop=True)
        assert len(recorded) and len(recorded) == len(simulated), name
        pd.testing.assert_frame_equal(recorded, simulated, check_exact=True, obj=name)
    coverage = pd.read_csv(tables / "coverage.csv").set_index("arena")
    from vpce.steps.simulation import COVERAGE_COLUMNS

    shared = [c for c in COVERAGE_COLUMNS if c not in ("arena", "feasible_iterations", "infeasible_iterations")]
    pd.testing.assert_series_equal(
        coverage.loc["open_recorded", shared], coverage.loc["open", shared], check_names=False
    )
    info = pd.read_csv(tables / "run_info.csv").set_index("key")["value"]
    assert info["arena.open_recorded.source"] == "recording"
    assert info["arena.open.source"] == "simulated"
    assert info["arena.open_recorded.defined.stops"] == "stop" and info["arena.open_recorded.defined.split"] == "split"
    assert (seed_dir(copy, config) / "figures/arena_views/open_recorded.png").stat().st_size > 0
    assert (copy / "results/figures/arenas/open_recorded.png").stat().st_size > 0


def test_a_dataset_only_config_runs_the_dag_without_a_simulator(smoke_run, tmp_path):
    """A recording alone: no simulated arena, no probes, no wall experiments, no arena file,
    no held-out walk, and a poses table with only image, x, y and theta, so that the stops,
    headings and split are the import's own definitions."""
    from vpce.cli import main

    workdir, smoke = smoke_run
    run = seed_dir(workdir, smoke) / "open"
    data = make_workdir(tmp_path / "only", {})
    assert (
        main(
            [
                "export-dataset",
                "--observations",
                str(run / "observations.parquet"),
                "--images",
                str(data / "rec/images"),
                "--poses",
                str(data / "rec/full.csv"),
            ]
        )
        == 0
    )
    poses = pd.read_csv(data / "rec/full.csv")
    poses[["image", "x", "y", "theta"]].to_csv(data / "rec/poses.csv", index=False)
    config = dict(
        smoke,
        arenas=["rec"],
        cells=dict(smoke["cells"], arenas=["rec"], k=[3]),
        features=dict(smoke["features"], methods=["multimodal"]),
        datasets={"rec": {"images": "rec/images", "poses": "rec/poses.csv"}},
        source_settings={"rec": {"rate_map_extent_m": 3.0, "close_max_m": 0.7}},
        probes={name: None for name in smoke["probes"]},
        wall_experiments={name: None for name in smoke["wall_experiments"]},
        spatial_encoding=dict(smoke["spatial_encoding"], figure={"arena": "rec", "method": "multimodal", "k": 3}),
    )
    make_workdir(data, config)
    ran = rules_run(run_snakemake(data))
    assert "import_dataset" in ran and not ran & {"simulate", "simulate_held_out", "render_probes", "wall_experiment"}
    tables = seed_dir(data, config) / "tables"
    observations = pq.read_table(seed_dir(data, config) / "rec/observations.parquet").to_pandas()
    simulated = pq.read_table(run / "observations.parquet").to_pandas()
    # Images of one stop share a position and moves are 0.3 m: the distance rule finds the
    # walk's stops; theta binned to the nearest heading gives its headings back.
    assert observations["stop"].tolist() == simulated["stop"].tolist()
    assert observations["heading"].tolist() == simulated["heading"].tolist()
    assert (observations["split"] == "formation").sum() == round(0.8 * len(observations))
    info = pd.read_csv(tables / "run_info.csv").set_index("key")["value"]
    assert info["arena.rec.defined.stops"] == "distance" and info["arena.rec.defined.split"] == "seeded"
    assert info["arena.rec.defined.headings"] == "nearest of 8"
    quality = pd.read_csv(tables / "clustering_quality.csv")
    assert quality[["arena", "method", "k"]].values.tolist() == [["rec", "multimodal", 3]]
    decoding = pd.read_csv(tables / "decoding.csv")
    assert set(decoding["split"]) == {"per_image", "stop_blocks"}  # no held-out recording
    for name in ("wall_tests", "remapping"):
        assert pd.read_csv(tables / f"{name}.csv").empty, name
    paper_walls = pd.read_csv(tables / "paper_vs_run_wall_tests.csv")  # the paper's tests, none of this run's
    assert len(paper_walls) and paper_walls["paper_t"].notna().all() and paper_walls["statistic"].isna().all()
    claims = pd.read_csv(tables / "claims.csv")
    walls = claims[claims["claim"].isin(["walls_separate", "wall_addition_separates", "wall_removal_reduces"])]
    assert len(walls) == 3 and walls["reproduced"].isna().all()
    assert (claims.loc[claims["claim"] == "mm_silhouette_above_cnn", "scope"] == "rec").all()
    coverage = pd.read_csv(tables / "coverage.csv")
    assert coverage["n_stops"].tolist() == [simulated["stop"].nunique()] and coverage["free_area_m2"].isna().all()
    figures = seed_dir(data, config) / "figures"
    for figure in ("arena_views/rec.png", "coverage.png", "spatial_grouping.png", "place_fields/ideal_vs_vpce.png"):
        assert (figures / figure).stat().st_size > 0, figure
    assert not (figures / "walls").exists()
    assert (data / "results/tables/claims.csv").is_file()
    # The source's own settings reach the jobs that use them (recorded in their files).
    model = seed_dir(data, config) / "rec/analysis/multimodal_k3.place_fields.parquet"
    assert read_metadata(model)["rate_maps"]["extent_m"] == 3.0
    groups = read_metadata(seed_dir(data, config) / "rec/experiments/spatial_groups.parquet")
    assert (
        groups["spec"]["close_max_m"] == 0.7
        and groups["spec"]["distant_min_m"] == smoke["spatial_encoding"]["distant_min_m"]
    )
