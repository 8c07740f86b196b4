"""The DAG end to end on the smoke config: every output, the report, reruns and deployment."""

from __future__ import annotations

import math
import re
import subprocess

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from conftest import REPO, SNAKEMAKE, load_smoke_config, make_workdir, run_snakemake
from vpce.config import GROUPING_RULES
from vpce.io import column_matrix, decode_depth_png, decode_rgb_png, read_metadata, read_vectors

pytestmark = pytest.mark.workflow


def seed_dir(workdir, config):
    """The branch of the smoke run's (only) seed."""
    return workdir / "results" / f"seed{config['seeds'][0]}"


def rules_run(result) -> set[str]:
    """The rules of the jobs a Snakemake run finished, read from its log."""
    log = result.stdout + result.stderr
    return {line.split("(Rule: ")[1].rstrip(")") for line in log.splitlines() if "(Rule: " in line}


def copy_of_smoke_run(smoke_run, path, config=None):
    """A copy of the shared smoke run (copy2 keeps mtimes: nothing reruns unless the config
    changes), with `config` as its config.yaml when given; the shared run stays as it was."""
    import shutil

    shutil.copytree(smoke_run[0], path, symlinks=True)
    if config is not None:
        (path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def rerun_with(smoke_run, path, **sections):
    """A copy of the shared smoke run with `sections` added to its config, run again:
    (the copy, its config, the rules whose jobs ran)."""
    config = dict(smoke_run[1], **sections)
    copy = copy_of_smoke_run(smoke_run, path, config)
    return copy, config, rules_run(run_snakemake(copy))


OBSERVATION_COLUMNS = ["obs_id", "stop", "x", "y", "theta", "heading", "split", "rgb_png", "depth_png"]


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    config = load_smoke_config()
    workdir = make_workdir(tmp_path_factory.mktemp("smoke"), config)
    run_snakemake(workdir)
    return workdir, load_smoke_config()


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
    model = walls[walls["test"] == "position_model_adjusted"]
    assert (model["ci95_low"] <= model["effect"]).all() and (model["effect"] <= model["ci95_high"]).all()
    implied = pd.read_csv(seed_dir(workdir, config) / "tables/paper_df_inference.csv")
    assert implied["paper_implied_df"].between(30, 45).all()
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
    assert "(ERROR/" not in result.stdout + result.stderr, "a caption does not parse as reStructuredText"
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
    images, against the README's tolerance: every bf16 feature within cosine 0.98 of fp32
    (median 0.995), the same strongest cell for at least 95 % of the images and Table 2's
    cosine and Pearson means within 0.06 (measured: up to 0.051 over the four smoke CNN
    models), with cells formed here as `fit_cells` forms them, on the fp32 features. The
    run's own features (at the smoke config's input size) are the forced run of the
    precision `auto` chose, byte for byte."""
    from vpce.analysis.experiments import spatial_encoding
    from vpce.encoding.features import make_extractor
    from vpce.encoding.features.cnn.runtime import resolve_device, resolve_precision
    from vpce.encoding.place_cells import VisualPlaceCells
    from vpce.seeds import integer_seed

    workdir, config = smoke_run
    model = config["spatial_encoding"]["figure"]
    base = seed_dir(workdir, config) / model["arena"]
    features_file = base / "features/cnn.parquet"
    recorded = read_metadata(features_file)["extractor"]
    columns = ["obs_id", "stop", "rgb_png", "split"]
    observations = pq.read_table(base / "observations.parquet", columns=columns).to_pandas()
    obs_ids, run_features = read_vectors(features_file, "feature")
    assert np.array_equal(obs_ids, observations["obs_id"].to_numpy())
    pixels = np.stack([decode_rgb_png(png) for png in observations["rgb_png"]])

    def forced(precision, **options):
        settings = {**config["features"]["cnn"], "backbone": recorded["backbone"], "device": "cpu", **options}
        extractor = make_extractor("cnn", {**settings, "precision": precision}, threads=config["features"]["threads"])
        return extractor.transform(pixels)

    device = resolve_device("auto")
    assert recorded["precision"] == resolve_precision("auto", device)
    if device.type == "cpu":
        assert forced(recorded["precision"]).tobytes() == run_features.tobytes()
    reference, bf16 = forced("fp32", input_size=224), forced("bf16", input_size=224)
    assert not np.array_equal(reference, bf16)  # bf16 really ran
    cosine = np.sum(reference * bf16, axis=1) / (np.linalg.norm(reference, axis=1) * np.linalg.norm(bf16, axis=1))
    assert cosine.min() >= 0.98 and np.median(cosine) >= 0.995, (cosine.min(), np.median(cosine))
    formation = (observations["split"] == "formation").to_numpy()
    options = {key: config["cells"][key] for key in ("alpha", "normalize", "n_init", "max_iter", "tol")}
    random_state = integer_seed(config["seeds"][0], "kmeans", model["arena"], "cnn", str(model["k"]))
    cells = VisualPlaceCells(n_cells=model["k"], random_state=random_state, **options)
    cells.fit(reference[formation], stop=observations["stop"].to_numpy()[formation])
    same_cell = cells.transform(reference).argmax(axis=1) == cells.transform(bf16).argmax(axis=1)
    assert same_cell.mean() >= 0.95, same_cell.mean()
    groups = pq.read_table(base / "experiments/spatial_groups.parquet").to_pandas()
    evaluation = (observations["split"] == "evaluation").to_numpy()
    tables = [
        spatial_encoding(groups, obs_ids[evaluation], cells.transform(features[evaluation])).set_index(
            ["grouping", "metric", "pairs"]
        )["mean"]
        for features in (bf16, reference)
    ]
    difference = (tables[0] - tables[1]).abs().drop("euclidean", level="metric")
    assert difference.max() <= 0.06, difference.sort_values().tail()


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


def start_killed_run(workdir, wait_for):
    """Start Snakemake in `workdir`, SIGKILL its process group a second after a file matching
    `wait_for` (a glob under workdir) appears, i.e. inside that job; return the file."""
    import os
    import signal
    import time

    command = [
        str(SNAKEMAKE),
        "--snakefile",
        str(REPO / "Snakefile"),
        "--directory",
        str(workdir),
        "--configfile",
        str(workdir / "config.yaml"),
        "--cores",
        "2",
    ]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True, env=env
    )
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and not (found := list(workdir.glob(wait_for))):
        time.sleep(0.2)
    assert found, f"{wait_for} never appeared"
    time.sleep(1.0)  # inside the job
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    return found[0]


def test_a_second_seed_killed_in_a_heavy_rule_resumes_and_joins_the_across_seed_tables(smoke_run, tmp_path):
    """A second seed added to a copy of the smoke run (the shared run stays as it was) and
    SIGKILLed inside its first CNN job, then started again: the run finishes, leaves no
    temporary file, and every across-seed table holds both seeds. The killed arena's branch
    of that seed (its walk, both feature files, every model's cells, activations and Table 2
    rows, its groups and its arena view) is byte-identical to an uninterrupted run of the
    same files from an empty results/: the proof that a resumed run and a fresh one with
    the same config and seed give the same Parquet, CSV and PNG bytes. (The old separate
    kill-and-resume run of the whole DAG cost one more smoke DAG.)"""
    workdir = copy_of_smoke_run(smoke_run, tmp_path / "two_seeds")
    config = smoke_run[1]
    single = pd.read_csv(workdir / "results/tables/clustering_quality.csv")
    assert (single["n_seeds"] == 1).all() and single["silhouette_ci95_low"].isna().all()
    per_seed = pd.read_csv(seed_dir(workdir, config) / "tables/clustering_quality.csv")
    assert np.allclose(single["silhouette"], per_seed["silhouette"])
    seeds = [config["seeds"][0], config["seeds"][0] + 1]
    two_seeds = dict(config, seeds=seeds)
    (workdir / "config.yaml").write_text(yaml.safe_dump(two_seeds, sort_keys=False))
    second = workdir / f"results/seed{seeds[1]}"

    killed_log = start_killed_run(workdir, f"results/seed{seeds[1]}/logs/extract_features/*.cnn.log")
    assert not (second / "tables/claims.csv").exists(), "the run finished before it could be killed"
    run_snakemake(workdir, "--unlock")
    run_snakemake(workdir, "--rerun-incomplete")
    assert not list((workdir / "results").rglob(".*.tmp-*"))
    finished = run_snakemake(workdir, "-n")
    assert "Nothing to be done" in finished.stdout + finished.stderr

    arena = killed_log.name.split(".")[0]
    branch = f"results/seed{seeds[1]}/{arena}"
    files = [f"{branch}/observations.parquet", f"{branch}/experiments/spatial_groups.parquet"]
    files.append(f"results/seed{seeds[1]}/figures/arena_views/{arena}.png")
    for method in config["features"]["methods"]:
        files.append(f"{branch}/features/{method}.parquet")
        for k in config["cells"]["k"]:
            files += [
                f"{branch}/cells/{method}_k{k}.parquet",
                f"{branch}/activations/{method}_k{k}/evaluation.parquet",
                f"{branch}/experiments/spatial_encoding/{method}_k{k}.csv",
            ]
    uninterrupted = make_workdir(tmp_path / "uninterrupted", two_seeds)
    run_snakemake(uninterrupted, *files)
    different = [name for name in files if (workdir / name).read_bytes() != (uninterrupted / name).read_bytes()]
    assert not different, different

    summary = pd.read_csv(workdir / "results/tables/clustering_quality.csv")
    assert (summary["n_seeds"] == 2).all()
    other = pd.read_csv(second / "tables/clustering_quality.csv")
    both = np.vstack([per_seed["silhouette"], other["silhouette"]])
    np.testing.assert_allclose(summary["silhouette"], both.mean(axis=0), rtol=1e-5)
    assert (summary["silhouette_ci95_low"] <= summary["silhouette"]).all()
    assert (summary["silhouette"] <= summary["silhouette_ci95_high"]).all()
    claims = pd.read_csv(workdir / "results/tables/claims.csv")
    assert (claims["n_seeds"] == 2).all() and (claims["n_reproduced"] <= claims["n_testable"]).all()
    assert not np.array_equal(per_seed["silhouette"], other["silhouette"]), "seeds must be independent replicates"


# Per-seed tables of the models, compared row for row between a simulated arena and its
# recording (tables/coverage.csv differs in what only a simulation knows: refused moves).
ROUND_TRIP_TABLES = ["clustering_quality", "spatial_encoding", "place_fields", "decoding", "sparsity", "place_cells"]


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
    assert not {rule for rule in ran if rule.endswith("held_out") or rule.endswith("held_out_features")}, ran
    assert not ran & {"simulate", "extract_features"}, "the default run's walks are left as they were"
    seed = config["seeds"][0]
    default_run = seed_dir(workdir, config)

    def setting_run(name):
        return copy / f"results/sensitivity/{name}/results/seed{seed}"

    assert not (setting_run("fov_closer") / "open/held_out").exists()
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
