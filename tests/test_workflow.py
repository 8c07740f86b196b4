"""The DAG end to end on the smoke config: every output, the report, reruns, exports and
deployment."""

from __future__ import annotations

import importlib.util
import math
import re
import subprocess

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from conftest import (
    REPO,
    SNAKEMAKE,
    across_seed_tables,
    copy_of_smoke_run,
    make_workdir,
    rules_run,
    run_snakemake,
    seed_dir,
)
from vpce.io import column_matrix, decode_depth_png, decode_rgb_png, read_metadata, read_vectors

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_a")]


OBSERVATION_COLUMNS = ["obs_id", "stop", "x", "y", "theta", "heading", "split", "rgb_png", "depth_png"]


@pytest.fixture(scope="module")
def smoke_run(smoke_run, tmp_path_factory):
    """This file's own copy of the shared smoke run: its tests run Snakemake in it (dry runs,
    the report, the Slurm plan), which the other workers copy from meanwhile."""
    return copy_of_smoke_run(smoke_run, tmp_path_factory.mktemp("smoke") / "run"), smoke_run[1]


def test_dry_run_of_a_finished_run_has_nothing_to_do(smoke_run):
    workdir, _ = smoke_run
    result = run_snakemake(workdir, "-n")
    assert "Nothing to be done" in result.stdout + result.stderr


def test_observations(smoke_run):
    workdir, config = smoke_run
    for arena in config["arenas"]:
        path = seed_dir(workdir, config) / f"{arena}/observations.parquet"
        frame = pq.read_table(path).to_pandas()
        assert list(frame.columns) == OBSERVATION_COLUMNS
        assert len(frame) > 0 and len(frame) % 8 == 0
        rgb = decode_rgb_png(frame["rgb_png"].iloc[0])
        depth = decode_depth_png(frame["depth_png"].iloc[0])
        assert rgb.shape == (config["camera"]["height"], config["camera"]["width"], 3)
        assert depth.shape == rgb.shape[:2] and 0 < depth.min() and depth.max() <= config["camera"]["far"] + 1e-3
        log = (seed_dir(workdir, config) / f"logs/simulate/{arena}.log").read_text()
        assert "rendered" in log and "img/s" in log
        bench = pd.read_csv(seed_dir(workdir, config) / f"benchmarks/simulate/{arena}.tsv", sep="\t")
        assert "max_rss" in bench.columns


def test_probes_and_arena_figures(smoke_run):
    """Every render a wall experiment reads, and nothing else, with its arena's figure."""
    from vpce.config import probe_renders

    workdir, config = smoke_run
    renders = probe_renders(config)
    assert renders
    for arena, probe_set in renders:
        frame = pq.read_table(workdir / f"results/{arena}/probes/{probe_set}.parquet").to_pandas()
        assert "side" in frame.columns and set(frame["split"]) == {"probe"}
        assert (workdir / f"results/figures/arenas/{arena}.png").stat().st_size > 1000
    rendered = {(path.parent.parent.name, path.stem) for path in (workdir / "results").glob("*/probes/*.parquet")}
    assert {(arena, name) for arena, name in rendered if "." not in name} == set(renders)


def test_features_line_up_with_observations(smoke_run):
    workdir, config = smoke_run
    for arena in config["cells"]["arenas"]:
        observations = pq.read_table(seed_dir(workdir, config) / f"{arena}/observations.parquet", columns=["obs_id"])
        for method, dim in (("multimodal", 7364), ("cnn", 1280)):
            obs_ids, features = read_vectors(
                seed_dir(workdir, config) / f"{arena}/features/{method}.parquet", "feature"
            )
            assert np.array_equal(obs_ids, observations.column("obs_id").to_numpy())
            assert features.shape == (len(obs_ids), dim) and features.dtype == np.float32
            assert (seed_dir(workdir, config) / f"logs/extract_features/{arena}.{method}.log").read_text().count(
                "img/s"
            ) >= 1


def test_tables(smoke_run):
    workdir, config = smoke_run
    quality = pd.read_csv(seed_dir(workdir, config) / "tables/clustering_quality.csv")
    assert len(quality) == len(config["cells"]["arenas"]) * len(config["features"]["methods"]) * len(
        config["cells"]["k"]
    )
    assert list(quality.columns) == [
        "arena",
        "method",
        "k",
        "silhouette",
        "davies_bouldin",
        "calinski_harabasz",
        "n_formation",
    ]
    spatial = pd.read_csv(seed_dir(workdir, config) / "tables/spatial_encoding.csv")
    assert set(spatial["grouping"]) == {"Close-Same", "Close-Different", "Distant-Same", "Distant-Different"}
    assert set(spatial["pairs"]) == {"reference", "within"} and set(spatial["k"]) == set(config["cells"]["k"])
    walls = pd.read_csv(seed_dir(workdir, config) / "tables/wall_tests.csv")
    assert set(walls["experiment"]) == set(config["wall_experiments"])
    assert not walls.duplicated(["experiment", "probe_set", "condition", "metric", "test"]).any()
    paper_tests = {
        "pair_student",
        "pair_welch",
        "paper_design",
        "position_permutation",
        "position_permutation_adjusted",
        "position_model_adjusted",
    }
    for (experiment, role), rows in walls.groupby(["experiment", "probe_role"]):
        expected = {"before", "after", "change"} if "after" in config["wall_experiments"][experiment] else {"before"}
        assert set(rows["condition"]) == expected
        primary = rows[rows["primary"]]
        assert set(primary["condition"]) == {"after" if "after" in expected else "before"}
        assert set(primary["test"]) == (paper_tests if role == "paper" else paper_tests - {"paper_design"})
        assert primary.groupby("test")["metric"].nunique().eq(3).all()  # one primary row per metric and test
        published_metric = primary["metric"].isin(["cosine", "euclidean"])  # the paper tests these two
        assert primary["paper_d"].notna().equals(published_metric & (role == "paper"))
    dense = walls[(walls["probe_role"] == "inference") & walls["test"].str.startswith("position_permutation")]
    assert (dense["n_labelings"] == math.comb(16, 8)).all() and (dense["n_positions"] == 16).all()
    assert np.allclose(dense["p_min"], 2 / math.comb(16, 8)), "the observed split and its mirror tie"
    paper_set = walls[(walls["probe_role"] == "paper") & walls["test"].str.startswith("position_permutation")]
    assert np.allclose(paper_set["p_min"], 2 / math.comb(6, 3)) and (paper_set["p_value"] >= paper_set["p_min"]).all()
    # The paper-design row carries its spread over 1,000 draws; no other test has one.
    drawn = walls["test"] == "paper_design"
    spread = walls.loc[drawn]
    assert (spread["n_draws"] == 1000).all() and spread["draws_share_rejecting"].between(0, 1).all()
    assert (spread["draws_t_low"] <= spread["draws_t_median"]).all()
    assert (spread["draws_t_median"] <= spread["draws_t_high"]).all()
    assert walls.loc[~drawn, ["n_draws", "draws_t_median", "draws_share_rejecting"]].isna().all().all()
    compared = pd.read_csv(seed_dir(workdir, config) / "tables/paper_vs_run_wall_tests.csv")
    assert compared.loc[compared["test"] == "paper_design", "n_draws"].eq(1000).all()
    model = walls[walls["test"] == "position_model_adjusted"]
    assert (model["ci95_low"] <= model["effect"]).all() and (model["effect"] <= model["ci95_high"]).all()
    implied = pd.read_csv(seed_dir(workdir, config) / "tables/paper_df_inference.csv")
    assert implied["paper_implied_df"].between(30, 45).all()
    assert (implied["paper_implied_df_low"] <= implied["paper_implied_df"]).all()
    assert (implied["paper_implied_df"] <= implied["paper_implied_df_high"]).all()
    coverage = pd.read_csv(seed_dir(workdir, config) / "tables/coverage.csv")
    assert sorted(coverage["arena"]) == sorted(config["arenas"]) and (coverage["n_free_components"] == 1).all()
    assert coverage["reached_share"].between(0, 1).all() and (coverage["distinct_pose_share"] == 1).all()
    claims = pd.read_csv(seed_dir(workdir, config) / "tables/claims.csv")
    published = yaml.safe_load(open(workdir / config["report"]["published"]))
    assert set(claims["claim"]) == {c["id"] for c in published["claims"]} | {"cells_are_place_cells"}
    place_cell_claims = claims[claims["claim"] == "cells_are_place_cells"]
    n_models = len(quality)
    assert len(place_cell_claims) == n_models * len(config["analysis"]["sparsity_variants"])
    assert place_cell_claims["scope"].str.match(r"^(open|walls)/(cnn|multimodal)/\d+/[\w.]+$").all()
    info = pd.read_csv(seed_dir(workdir, config) / "tables/run_info.csv")
    assert "seed" in set(info["key"]) and any(info["key"].str.endswith("cnn.parquet.backbone"))
    for arena in config["arenas"]:
        assert {f"arena.{arena}.reached_share", f"arena.{arena}.distinct_pose_share"} <= set(info["key"])


def test_beyond_the_paper_tables(smoke_run):
    workdir, config = smoke_run
    n_models = len(config["cells"]["arenas"]) * len(config["features"]["methods"]) * len(config["cells"]["k"])
    place_fields = pd.read_csv(seed_dir(workdir, config) / "tables/place_fields.csv")
    assert len(place_fields) == n_models
    assert place_fields["fraction_si_significant"].between(0, 1).all()
    assert (place_fields["n_cells"] == place_fields["k"]).all()
    decoding = pd.read_csv(seed_dir(workdir, config) / "tables/decoding.csv")
    assert set(decoding["decoder"]) == {"place_cells", "random_centroids", "shuffled_positions", "raw_features"}
    assert {"median_error_m", "p95_error_m", "heading_accuracy", "recall_at_1_0.3m", "recall_at_1_1.0m"} <= set(
        decoding.columns
    )
    # Every model and the raw features, in every split; the held-out walk's queries are its own images.
    counts = decoding.groupby(["split", "decoder"]).size()
    assert set(counts.index.get_level_values("split")) == {"per_image", "stop_blocks", "held_out_walk"}
    assert (counts.drop("raw_features", level="decoder") == n_models).all()
    assert (counts.xs("raw_features", level="decoder") == n_models // len(config["cells"]["k"])).all()
    held_out = pq.read_table(seed_dir(workdir, config) / "open/held_out/observations.parquet", columns=["split"])
    queries = decoding[(decoding["split"] == "held_out_walk") & (decoding["arena"] == "open")]["n_queries"]
    assert (queries == held_out.num_rows).all() and set(held_out.column("split").to_pylist()) == {"held_out"}
    stop_blocks = decoding[decoding["split"] == "stop_blocks"]
    assert (stop_blocks["n_folds"] == config["analysis"]["stop_blocks"]).all()
    sparsity = pd.read_csv(seed_dir(workdir, config) / "tables/sparsity.csv")
    assert set(sparsity["variant"]) == {v["name"] for v in config["analysis"]["sparsity_variants"]}
    assert len(sparsity) == n_models * len(config["analysis"]["sparsity_variants"])
    for name in config["wall_experiments"]:
        assert sparsity[f"{name}_cosine_t"].notna().sum() == len(config["analysis"]["sparsity_variants"])
        assert sparsity[f"{name}_cosine_p_position"].notna().sum() == len(config["analysis"]["sparsity_variants"])
    remapping = pd.read_csv(seed_dir(workdir, config) / "tables/remapping.csv")
    assert set(remapping["experiment"]) == {n for n, e in config["wall_experiments"].items() if "after" in e}
    assert remapping["pv_correlation_mean"].between(-1, 1).all()
    for _, row in remapping.iterrows():  # each row names the model and probe set it rests on
        experiment = config["wall_experiments"][row["experiment"]]
        named = [row["cells_arena"], row["method"], row["k"], row["probe_set"]]
        assert named == [experiment[key] for key in ("cells_arena", "method", "k", "probe_set")], row
    per_cell = pq.read_table(
        seed_dir(workdir, config) / f"open/analysis/cnn_k{config['cells']['k'][0]}.place_fields.parquet"
    ).to_pandas()
    assert len(per_cell) == config["cells"]["k"][0] and per_cell["si_p_value"].between(0, 1).all()
    place_cells = pd.read_csv(seed_dir(workdir, config) / "tables/place_cells.csv")
    variants = config["analysis"]["sparsity_variants"]
    assert len(place_cells) == n_models * len(variants)
    assert set(place_cells["variant"]) == {v["name"] for v in variants}
    assert place_cells["fraction_place_cells"].between(0, 1).all()
    assert (place_cells["n_place_cells"] <= place_cells["n_cells"]).all()
    dense = place_cells[place_cells["mechanism"] == "none"].merge(place_fields, on=["arena", "method", "k"])
    assert np.allclose(dense["median_spatial_information_x"], dense["median_spatial_information_y"])
    versus = pd.read_csv(seed_dir(workdir, config) / "tables/place_cells_vs_ca1.csv")
    facts = yaml.safe_load(open(workdir / config["report"]["ca1_literature"]))["facts"]
    assert len(versus) == n_models * len(facts) and versus["source"].notna().sum() >= n_models


def test_every_across_seed_table_has_its_seeds_rows_each_once(smoke_run):
    """With one seed, each across-seed table has as many rows as the seed's table, each of
    one seed: its key columns name every row once (keys that did not would average two rows
    of one seed as two seeds, n_seeds 2). This is where the place-field analysis tables'
    keys are checked on the workflow's own tables: the two-seed run of the resume test
    leaves the analysis out."""
    workdir, config = smoke_run
    seed_tables = seed_dir(workdir, config) / "tables"
    checked = across_seed_tables(workdir, seed_tables)
    for name, table in checked.items():
        assert (table["n_seeds"] == 1).all() and len(table) == len(pd.read_csv(seed_tables / f"{name}.csv")), name
    analysis_tables = {"place_fields", "decoding", "sparsity", "place_cells", "remapping"}
    assert analysis_tables | {"clustering_quality", "spatial_encoding", "wall_tests", "claims"} <= set(checked), (
        checked.keys()
    )


def test_every_parquet_file_says_what_it_is(smoke_run):
    """README: every Parquet file carries `vpce` metadata; a per-model one names its model."""
    workdir, config = smoke_run
    files = sorted((workdir / "results").rglob("*.parquet"))
    assert len(files) > 20
    for path in files:
        metadata = read_metadata(path)
        assert metadata["kind"], path
        relative = (
            path.relative_to(seed_dir(workdir, config)).parts if seed_dir(workdir, config) in path.parents else ()
        )
        if len(relative) > 2 and relative[1] in ("cells", "activations", "analysis"):
            method_k = relative[2] if relative[1] == "activations" else path.name.split(".")[0]
            method, k = method_k.rsplit("_k", 1)
            assert metadata["model"] == {
                "arena": relative[0],
                "method": method,
                "k": int(k),
                "seed": config["seeds"][0],
            }, path


def test_every_figure_is_written(smoke_run):
    workdir, config = smoke_run
    figures = sorted((seed_dir(workdir, config) / "figures").rglob("*.png"))
    names = {f.relative_to(seed_dir(workdir, config) / "figures").as_posix() for f in figures}
    for expected in (
        "clustering_quality.png",
        "spatial_grouping.png",
        "activation_example.png",
        "pipeline.png",
        "walls/probe_positions.png",
        "walls/walls_matrices.png",
        "walls/removal_matrices.png",
        "walls/boxplots.png",
        "arena_views/open.png",
        "place_fields/gallery.png",
        "place_fields/ideal_vs_vpce.png",
        "place_fields/statistics.png",
        "decoding.png",
    ):
        assert expected in names
    assert all(f.stat().st_size > 5000 for f in figures)


def test_report_is_built(smoke_run):
    workdir, _ = smoke_run
    result = run_snakemake(workdir, "--report", "results/report.html")
    log = result.stdout + result.stderr
    assert "(ERROR/" not in log, "a caption does not parse as reStructuredText"
    assert "(WARNING/" not in log, "a caption renders to malformed reStructuredText (an empty template value?)"
    html = (workdir / "results/report.html").read_text(errors="replace")
    assert len(html) > 100_000 and "clustering_quality" in html and "coverage" in html


def test_forcerun_reruns_only_what_depends_on_it(smoke_run):
    workdir, _ = smoke_run
    result = run_snakemake(workdir, "-n", "--forcerun", "fit_cells", "--quiet", "rules")
    text = result.stdout + result.stderr
    assert "fit_cells" in text and "spatial_encoding" in text and "clustering_quality" in text
    assert "simulate" not in text and "extract_features" not in text and "draw_groups" not in text


def test_config_change_reruns_what_uses_it(smoke_run):
    workdir, config = smoke_run
    changed = dict(config, spatial_encoding=dict(config["spatial_encoding"], n_references=25))
    (workdir / "changed.yaml").write_text(yaml.safe_dump(changed))
    result = run_snakemake(workdir, "-n", "--configfile", str(workdir / "changed.yaml"), "--quiet", "rules")
    text = result.stdout + result.stderr
    assert "draw_groups" in text and "spatial_encoding" in text
    assert "fit_cells" not in text and "simulate" not in text and "wall_experiment" not in text


def test_vpce_encode_reproduces_the_workflow(smoke_run, tmp_path):
    workdir, config = smoke_run
    model = config["spatial_encoding"]["figure"]
    base = seed_dir(workdir, config) / model["arena"]
    activations = pq.read_table(base / f"activations/cnn_k{model['k']}/evaluation.parquet")
    obs_id = int(activations.column("obs_id")[0].as_py())
    observations = pq.read_table(base / "observations.parquet", columns=["obs_id", "rgb_png"]).to_pandas()
    image = tmp_path / "observation.png"
    image.write_bytes(observations.set_index("obs_id").loc[obs_id, "rgb_png"])
    for method in ("cnn", "multimodal"):
        out = tmp_path / f"{method}.parquet"
        cells = base / f"cells/{method}_k{model['k']}.parquet"
        vpce = SNAKEMAKE.with_name("vpce")
        subprocess.run([str(vpce), "encode", "--cells", str(cells), str(image), "-o", str(out)], check=True)
        expected = pq.read_table(base / f"activations/{method}_k{model['k']}/evaluation.parquet")
        np.testing.assert_allclose(
            column_matrix(pq.read_table(out), "activation")[0], column_matrix(expected, "activation")[0], atol=1e-6
        )


def test_bf16_features_stay_within_the_stated_tolerance_of_the_fp32_reference(smoke_run):
    """`precision: auto` runs bf16 where the device has it natively and fp32 elsewhere, so two
    hosts can give different features. Both precisions forced on the CPU (bf16 emulated
    where not native) at the paper's 224 px network input, on the smoke run's open-arena
    evaluation images (those Table 2 and the decoders read), against the README's
    tolerance: every bf16 feature within cosine 0.98 of fp32 (median 0.995), the same
    strongest cell for at least 95 % of the images and Table 2's cosine and Pearson means
    within 0.06, for each k, with cells formed as `fit_cells` forms them on the fp32
    formation features (`benchmarks/bf16_tolerance.py`, which prints the README's numbers).
    The run's own features (at the smoke config's input size) are the forced run of the
    precision `auto` chose, byte for byte."""
    from vpce.encoding.features import make_extractor
    from vpce.encoding.features.cnn.runtime import resolve_device, resolve_precision

    workdir, config = smoke_run
    seed, arena = config["seeds"][0], config["spatial_encoding"]["figure"]["arena"]
    base = seed_dir(workdir, config) / arena
    features_file = base / "features/cnn.parquet"
    recorded = read_metadata(features_file)["extractor"]
    device = resolve_device("auto")
    assert recorded["precision"] == resolve_precision("auto", device)
    observations = pq.read_table(base / "observations.parquet", columns=["obs_id", "rgb_png", "split"]).to_pandas()
    if device.type == "cpu":
        obs_ids, run_features = read_vectors(features_file, "feature")
        assert np.array_equal(obs_ids, observations["obs_id"].to_numpy())
        pixels = np.stack([decode_rgb_png(png) for png in observations["rgb_png"]])
        settings = {**config["features"]["cnn"], "backbone": recorded["backbone"], "precision": recorded["precision"]}
        extractor = make_extractor("cnn", {**settings, "device": "cpu"}, threads=config["features"]["threads"])
        assert extractor.transform(pixels).tobytes() == run_features.tobytes()

    spec = importlib.util.spec_from_file_location("bf16_tolerance", REPO / "benchmarks/bf16_tolerance.py")
    bf16_tolerance = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bf16_tolerance)
    measured = bf16_tolerance.compare_precisions(base, config, seed, arena).set_index("k")
    assert list(measured.index) == config["cells"]["k"]
    assert (measured["images"] == (observations["split"] == "evaluation").sum()).all()
    assert (measured["identical_features"] == 0).all()  # bf16 really ran
    assert (measured["cosine_min"] >= 0.98).all() and (measured["cosine_median"] >= 0.995).all(), measured
    assert (measured["same_strongest_cell"] >= 0.95).all(), measured
    assert (measured[["table2_cosine", "table2_pearson"]] <= 0.06).all(axis=None), measured


def test_nwb_export_runs_only_its_own_jobs_and_its_files_pass_the_inspector(smoke_run, tmp_path):
    """`export: {nwb: true}` on a finished run adds one NWB file per model and reruns
    nothing else; each file names its model and holds every observation of its arena."""
    from nwbinspector import Importance, inspect_nwbfile
    from pynwb import NWBHDF5IO

    workdir, config = smoke_run
    copy = copy_of_smoke_run(smoke_run, tmp_path / "exported")
    ran = rules_run(run_snakemake(copy, "--config", "export={nwb: true}"))
    assert ran == {"export_nwb", "all"}, ran
    files = sorted((seed_dir(copy, config)).glob("*/nwb/*.nwb"))
    assert len(files) == len(config["cells"]["arenas"]) * len(config["features"]["methods"]) * len(config["cells"]["k"])
    path = seed_dir(copy, config) / "open/nwb/cnn_k3.nwb"
    serious_levels = (Importance.CRITICAL, Importance.BEST_PRACTICE_VIOLATION)
    serious = [m for m in inspect_nwbfile(nwbfile_path=str(path)) if m.importance in serious_levels]
    assert not serious, [(m.check_function_name, m.message) for m in serious]
    observations = pq.read_table(seed_dir(workdir, config) / "open/observations.parquet", columns=["obs_id"])
    with NWBHDF5IO(str(path), "r") as io:
        nwb = io.read()
        assert nwb.processing["place_cells"]["activations"].data.shape == (observations.num_rows, 3)
        provenance = yaml.safe_load(nwb.notes)
        assert provenance["model"] == {"arena": "open", "method": "cnn", "k": 3, "seed": config["seeds"][0]}
        assert len(provenance["model_config_sha256"]) == 64
    # pynapple on the workflow's own file: its maps and information are the project's, on
    # the config's grid unsmoothed (tests/test_nwb.py says why the tolerances are these).
    import pynapple as nap

    from vpce.analysis.place_fields import RateMapSpec, rate_maps, spatial_information
    from vpce.steps.files import load_model

    run = seed_dir(workdir, config) / "open"
    model = load_model(run / "observations.parquet", run / "features/cnn.parquet", run / "cells/cnn_k3.parquet")
    spec = RateMapSpec(**{**config["analysis"]["rate_maps"], "smoothing_sigma_bins": 0.0})
    maps, occupancy = rate_maps(model.poses["x"], model.poses["y"], model.activations, spec)
    data = nap.load_file(str(path))
    tuning = nap.compute_tuning_curves(data["activations"], data["position"], bins=[spec.edges, spec.edges])
    np.testing.assert_allclose(np.asarray(tuning).transpose(0, 2, 1), maps, rtol=0, atol=1e-6)
    rates = np.asarray(data["activations"], dtype=np.float64).mean(axis=0)
    information = nap.compute_mutual_information(tuning, rates=rates)["bits/spike"].to_numpy()
    np.testing.assert_allclose(information, spatial_information(maps, occupancy, "skaggs"), rtol=1e-6)


def test_vpce_export_nwb_writes_a_model_and_refuses_files_that_do_not_belong_together(smoke_run, tmp_path):
    workdir, config = smoke_run
    run = seed_dir(workdir, config)
    vpce = SNAKEMAKE.with_name("vpce")
    files = {
        "--cells": run / "open/cells/cnn_k3.parquet",
        "--observations": run / "open/observations.parquet",
        "--features": run / "open/features/cnn.parquet",
    }

    def export(output, changed=None):
        arguments = [str(vpce), "export-nwb"]
        for option, path in {**files, **(changed or {})}.items():
            arguments += [option, str(path)]
        return subprocess.run([*arguments, "-o", str(output)], capture_output=True, text=True)

    written = export(tmp_path / "model.nwb")
    assert written.returncode == 0, written.stderr
    assert (tmp_path / "model.nwb").is_file()
    refusals = {
        "the walled arena's walk": (
            {"--observations": run / "walls/observations.parquet"},
            "the fitted walk of arena 'walls'",
        ),
        "the held-out walk": ({"--observations": run / "open/held_out/observations.parquet"}, "the held_out walk"),
        "the other method's features": (
            {"--features": run / "open/features/multimodal.parquet"},
            "not the features of the pipeline",
        ),
        "a features file as cells": ({"--cells": files["--features"]}, "a cells file of the workflow"),
    }
    for name, (changed, message) in refusals.items():
        refused = export(tmp_path / f"{name}.nwb", changed)
        assert refused.returncode != 0 and message in refused.stderr, (name, refused.stderr[-500:])
        assert not (tmp_path / f"{name}.nwb").exists(), name
    for output, message in ((files["--cells"], "is an input"), (tmp_path / "model.h5", "ends in .nwb")):
        refused = export(output)
        assert refused.returncode != 0 and message in refused.stderr, refused.stderr[-500:]


def test_claims_without_the_analysis_have_no_place_cell_rows(smoke_run, tmp_path):
    """analysis.enabled: false gives paper_comparison an empty `place_cells` input."""
    from vpce.steps.report import paper_comparison

    workdir, config = smoke_run
    tables = seed_dir(workdir, config) / "tables"
    inputs = {
        "quality": tables / "clustering_quality.csv",
        "spatial": tables / "spatial_encoding.csv",
        "wall_tests": tables / "wall_tests.csv",
        "place_cells": [],
    }
    names = ("table1", "table2", "wall_tests", "paper_df", "claims")
    outputs = {name: tmp_path / f"{name}.csv" for name in names}
    paper_comparison(
        workdir / config["report"]["published"], inputs, outputs, config["analysis"]["place_cell_criteria"]
    )
    claims = pd.read_csv(outputs["claims"])
    assert len(claims) and "cells_are_place_cells" not in set(claims["claim"])


def test_clean_checkout_dry_run_lists_every_job(tmp_path, smoke_config):
    workdir = make_workdir(tmp_path / "fresh", smoke_config)
    result = run_snakemake(workdir, "-n", "--quiet", "rules")
    text = result.stdout + result.stderr
    for rule in (
        "simulate",
        "simulate_held_out",
        "extract_held_out_features",
        "render_probes",
        "draw_arena",
        "extract_features",
        "extract_probe_features",
        "fit_cells",
        "encode_probes",
        "clustering_quality",
        "draw_groups",
        "spatial_encoding",
        "spatial_encoding_table",
        "grouping_figure",
        "wall_experiment",
        "wall_tests_table",
        "wall_figures",
        "arena_views",
        "model_figures",
        "paper_comparison",
        "run_info",
        "analyse_model",
        "decode_raw_features",
        "remapping",
        "analysis_tables",
        "place_field_gallery",
        "summarise_replicates",
        "summarise_claims",
        "all",
    ):
        assert rule in text, rule
    assert "export_nwb" not in text  # export.nwb is off by default: it schedules nothing
    jobs = dict(line.split() for line in text.splitlines() if re.fullmatch(r"\w+\s+\d+", line.strip()))
    assert jobs["summarise_replicates"] == "1"  # every across-seed table in one job
    # The probes' renders, features and (per seed) activations and wall experiments in one
    # job each, the arena drawings in one, Table 2 in one per arena: each file takes about
    # a job's start-up (README, logs and benchmarks).
    assert jobs["render_probes"] == jobs["extract_probe_features"] == jobs["encode_probes"] == "1"
    assert jobs["draw_arena"] == jobs["wall_experiment"] == "1"  # every drawing; every wall experiment
    assert jobs["spatial_encoding"] == str(len(smoke_config["cells"]["arenas"]))


def test_vpce_encode_refuses_bad_images_by_name(smoke_run, tmp_path):
    import cv2

    workdir, config = smoke_run
    cells = seed_dir(workdir, config) / f"open/cells/multimodal_k{config['cells']['k'][0]}.parquet"
    size = (config["camera"]["width"], config["camera"]["height"])
    vpce = str(SNAKEMAKE.with_name("vpce"))
    not_image = tmp_path / "notes.png"
    not_image.write_text("not an image")
    alpha = tmp_path / "alpha.png"
    cv2.imwrite(str(alpha), np.zeros((size[1], size[0], 4), dtype=np.uint8))
    large = tmp_path / "large.png"
    cv2.imwrite(str(large), np.full((size[1] * 2, size[0] * 2, 3), 90, dtype=np.uint8))
    for path, message in (
        (not_image, "not an image"),
        (alpha, "alpha channel"),
        (large, "--resize of vpce encode"),
        (tmp_path / "missing.png", "no such file"),
    ):
        result = subprocess.run(
            [vpce, "encode", "--cells", str(cells), str(path), "-o", str(tmp_path / "o.parquet")],
            capture_output=True,
            text=True,
        )
        assert result.returncode == 2 and str(path) in result.stderr and message in result.stderr, result.stderr
        assert not (tmp_path / "o.parquet").exists()
    ok = subprocess.run(
        [
            vpce,
            "encode",
            "--cells",
            str(cells),
            str(large),
            str(alpha),
            "--resize",
            "--drop-alpha",
            "-o",
            str(tmp_path / "o.parquet"),
        ],
        capture_output=True,
        text=True,
    )
    assert ok.returncode == 0, ok.stderr
    table = pq.read_table(tmp_path / "o.parquet")
    assert table.column("image").to_pylist() == [str(large), str(alpha)]
    assert np.isfinite(column_matrix(table, "activation")).all()


def test_slurm_profile_plans_every_job(smoke_run):
    workdir, _ = smoke_run
    result = run_snakemake(workdir, "-n", "--forceall", "--profile", str(REPO / "profiles/slurm"), "--quiet", "rules")
    text = result.stdout + result.stderr
    for rule in ("simulate", "extract_features", "fit_cells", "wall_experiment", "paper_comparison"):
        assert rule in text
