"""Config validation: schema errors and semantic errors name the key before any job runs."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from snakemake.utils import validate
from snakemake_interface_common.exceptions import WorkflowError

from conftest import REPO, SNAKEMAKE, run_snakemake
from vpce.config_checks import ConfigError, check_config


@pytest.fixture
def config(monkeypatch):
    monkeypatch.chdir(REPO)
    return copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))


def _schema_error(config) -> str:
    with pytest.raises(WorkflowError) as info:
        validate(config, str(REPO / "workflow/schemas/config.schema.yaml"))
    return str(info.value)


def test_shipped_configs_are_valid(config, smoke_config):
    for document in (config, smoke_config):
        validate(document, str(REPO / "workflow/schemas/config.schema.yaml"))
        check_config(document)


def test_negative_count_names_the_key(config):
    config["exploration"]["iterations"] = -5
    message = _schema_error(config)
    assert "iterations" in message and "-5" in message


def test_unknown_key_is_rejected(config):
    config["camera"]["fov"] = 60
    assert "fov" in _schema_error(config)


def test_fraction_out_of_range(config):
    config["exploration"]["formation_fraction"] = 1.0
    assert "formation_fraction" in _schema_error(config)


def test_missing_arena_file_names_the_key(config):
    config["arenas"] = config["arenas"] + ["atlantis"]
    with pytest.raises(
        ConfigError, match=r"arenas: arena 'atlantis': file resources/arenas/atlantis.yaml does not exist"
    ):
        check_config(config)


def test_missing_probe_file(config):
    config["probes"] = {"nowhere": ["open"]}
    with pytest.raises(ConfigError, match="probes.nowhere"):
        check_config(config)


def test_probe_inside_obstacle(config, tmp_path):
    probe = yaml.safe_load((REPO / "resources/probes/wall1.yaml").read_text())
    probe["name"] = "bad"
    probe["sides"]["north"][0] = [0.0, -1.34]  # inside wall1 (thickness 0.05)
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(probe))
    config["probe_dir"] = str(tmp_path)
    config["probes"] = {"bad": ["open", "walls"]}
    with pytest.raises(ConfigError, match=r"probes.bad: .*inside an obstacle .* arena 'walls'"):
        check_config(config)


@pytest.mark.parametrize("render_in", [["walls"], ["open_wall_added"]])
def test_a_probe_5_cm_from_the_wall_is_refused_in_every_arena_that_has_the_wall(config, tmp_path, render_in):
    """5 cm from wall1's face (0.075 m from its centre line): closer than the collision radius."""
    probe = yaml.safe_load((REPO / "resources/probes/wall1.yaml").read_text())
    probe["name"] = "close"
    probe["sides"]["north"][0] = [0.0, -1.35 + 0.025 + 0.05]
    (tmp_path / "close.yaml").write_text(yaml.safe_dump(probe))
    config["probe_dir"] = str(tmp_path)
    config["probes"] = {"close": render_in}
    config["wall_experiments"] = {}
    with pytest.raises(ConfigError, match=rf"probes.close: .*arena '{render_in[0]}'"):
        check_config(config)


def test_impossible_ranges(config):
    bad = copy.deepcopy(config)
    bad["camera"]["near"] = 20.0
    with pytest.raises(ConfigError, match="camera.near"):
        check_config(bad)
    config["lidar"]["min_range"] = 13.0
    with pytest.raises(ConfigError, match="lidar.min_range"):
        check_config(config)


def test_bad_config_stops_snakemake_before_any_job(workdir_factory, smoke_config):
    smoke_config["exploration"]["iterations"] = -1
    workdir = workdir_factory(smoke_config)
    result = run_snakemake(workdir, check=False)
    assert result.returncode != 0
    assert "iterations" in result.stdout + result.stderr
    assert not (workdir / "results").exists()


def test_experiment_must_use_a_fitted_model(config):
    config["wall_experiments"]["walls"]["k"] = 7
    with pytest.raises(ConfigError, match=r"wall_experiments.walls: k = 7 is not in cells.k"):
        check_config(config)


def test_experiment_probes_must_be_rendered(config):
    config["probes"]["wall1"] = ["walls", "open"]
    with pytest.raises(ConfigError, match=r"wall_experiments.wall_addition.after: .*open_wall_added"):
        check_config(config)


def test_each_probe_render_a_wall_experiment_reads_is_encoded_once_by_its_cells(smoke_config):
    """Two experiments that share cells and a render (walls, wall_removal) encode it once;
    the features are those of the renders' methods, in `probe_renders` order."""
    from vpce.config import probe_encodings, probe_features, probe_renders

    expected = set()
    for experiment in smoke_config["wall_experiments"].values():
        for arena in {experiment["before"], experiment.get("after", experiment["before"])}:
            for key in ("probe_set", "inference_probe_set"):
                model = (experiment["cells_arena"], experiment["method"], experiment["k"])
                expected.add((*model, arena, experiment[key]))
    encodings = probe_encodings(smoke_config)
    assert len(encodings) == len(set(encodings)) and set(encodings) == expected
    assert len(encodings) < 2 * 2 * len(smoke_config["wall_experiments"])  # shared ones once
    renders = probe_renders(smoke_config)
    assert [render for render in dict.fromkeys(e[3:] for e in encodings)] == renders
    assert probe_features(smoke_config) == [(*render, "multimodal") for render in renders]
    smoke_config["wall_experiments"]["walls"]["method"] = "cnn"
    assert (("walls", "wall1", "cnn") in probe_features(smoke_config)) and len(probe_features(smoke_config)) == 10


def test_k_larger_than_the_data_is_caught_before_running(config):
    config["exploration"]["iterations"] = 10
    with pytest.raises(ConfigError, match=r"cells.k: \[100, 500\] exceed"):
        check_config(config)


def test_replicates_config_is_valid_on_top_of_the_default(config):
    replicates = yaml.safe_load((REPO / "config/replicates.yaml").read_text())
    merged = {**config, **replicates}
    validate(merged, str(REPO / "workflow/schemas/config.schema.yaml"))
    check_config(merged)
    assert len(merged["seeds"]) == 5


def test_future_config_is_valid_on_top_of_the_default(config):
    """Snakemake merges a --configfile key by key (`update_config`), as the README says."""
    from snakemake.utils import update_config

    future = yaml.safe_load((REPO / "config/future.yaml").read_text())
    update_config(config, future)
    validate(config, str(REPO / "workflow/schemas/config.schema.yaml"))
    check_config(config)
    assert config["cells"]["k"] == [10, 20, 100, 500] and set(config["cells"]["clusterings"]) == {
        "agglomerative",
        "gmm",
        "motion",
    }
    assert all(len(strengths) >= 3 for strengths in config["robustness"]["perturbations"].values())


@pytest.mark.parametrize(
    "section, key, value, named",
    [
        ("camera", "far", float("inf"), "camera.far"),
        ("exploration", "step", float("nan"), "exploration.step"),
        ("lidar", "max_range", float("-inf"), "lidar.max_range"),
    ],
)
def test_non_finite_numbers_are_refused_by_key(config, section, key, value, named):
    """YAML's .inf and .nan pass the schema's `number`; they must not reach a job."""
    validate(config, str(REPO / "workflow/schemas/config.schema.yaml"))
    config[section][key] = value
    with pytest.raises(ConfigError, match=rf"^{named}: .* is not a finite number"):
        check_config(config)


def test_a_non_finite_number_in_a_list_is_named_with_its_index(config):
    config["exploration"]["bias_weights"][2] = float("nan")
    with pytest.raises(ConfigError, match=r"exploration.bias_weights\[2\]"):
        check_config(config)


def readme_commands() -> list[list[str]]:
    """The snakemake command lines of the README's "usual Snakemake commands" block."""
    import shlex

    readme = (REPO / "README.md").read_text()
    block = readme.split("Once installed, the usual Snakemake commands")[1].split("```bash\n", 1)[1].split("```")[0]
    return [
        shlex.split(line.split("#")[0])[1:] for line in block.splitlines() if line.startswith(".venv/bin/snakemake")
    ]


@pytest.fixture
def repository_like(tmp_path, smoke_config):
    """A directory laid out like the repository, with the smoke config as the default
    (config/config.yaml), so that `--configfile my.yaml` merges over it as over the
    default; returns a dry-run planner: arguments -> (completed process, job counts)."""
    import os
    import subprocess

    (tmp_path / "config").mkdir()
    (tmp_path / "config/config.yaml").write_text(yaml.safe_dump(dict(smoke_config, seeds=[1])))
    (tmp_path / "resources").symlink_to(REPO / "resources")

    def plan(*arguments: str) -> subprocess.CompletedProcess:
        command = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "-n", *arguments]
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        return subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, env=env)

    plan.directory = tmp_path
    return plan


def test_the_readmes_snakemake_commands_plan_on_the_smoke_config(repository_like):
    """Each command of the README as a dry run on the smoke config."""
    commands = readme_commands()
    assert len(commands) >= 5
    (repository_like.directory / "my.yaml").write_text(yaml.safe_dump({"cells": {"k": [5]}}))
    for arguments in commands:
        result = repository_like("--quiet", "rules", *arguments)
        assert result.returncode == 0, (arguments, result.stderr[-2000:])


def readme_one_arena_config() -> dict:
    """The one-arena config the README shows under Configuration."""
    readme = (REPO / "README.md").read_text()
    block = readme.split("A one-arena study on top of the default")[1].split("```yaml\n", 1)[1].split("```")[0]
    return yaml.safe_load(block)


ONE_ARENA = readme_one_arena_config()


def test_a_default_entry_is_dropped_by_null_and_its_renders_with_it(repository_like):
    """The README's one-arena config: without the nulls the default's `walls` experiment
    fails naming a key the user never wrote; with them nothing of the walls arena is planned."""
    (repository_like.directory / "one.yaml").write_text(yaml.safe_dump(ONE_ARENA))
    merged_only = dict(ONE_ARENA, wall_experiments={})
    (repository_like.directory / "merged.yaml").write_text(yaml.safe_dump(merged_only))
    refused = repository_like("--configfile", "merged.yaml")
    assert refused.returncode != 0
    message = refused.stdout + refused.stderr
    import re

    assert re.search(
        r"wall_experiments.(wall\w+): arena 'walls' is not in cells.arenas .* "
        r"\(or drop the entry: `wall_experiments: \{\1: null\}` in your config file\)",
        message,
    ), message[-2000:]

    planned = repository_like("--configfile", "one.yaml")
    assert planned.returncode == 0, planned.stderr[-2000:]
    assert "results/seed1/open/observations.parquet" in planned.stdout
    assert "results/open_wall_added/probes/wall1.parquet" in planned.stdout
    for unwanted in ("results/seed1/walls/", "results/walls/", "results/walls_wall1_removed/"):
        assert unwanted not in planned.stdout


def test_a_complete_config_replaces_the_default(repository_like, smoke_config):
    """`--replace-workflow-config`: the user's file is the whole config, nothing merges in."""
    complete = copy.deepcopy(smoke_config)
    complete.update(seeds=[2], arenas=["open"])
    complete["cells"]["arenas"] = ["open"]
    complete["wall_experiments"] = {"wall_addition": smoke_config["wall_experiments"]["wall_addition"]}
    complete["wall_figures"] = ONE_ARENA["wall_figures"]
    complete["probes"] = {name: ["open", "open_wall_added"] for name in smoke_config["probes"]}
    (repository_like.directory / "complete.yaml").write_text(yaml.safe_dump(complete))
    planned = repository_like("--configfile", "complete.yaml", "--replace-workflow-config")
    assert planned.returncode == 0, planned.stderr[-2000:]
    assert "results/seed2/open/observations.parquet" in planned.stdout
    assert "results/seed1/" not in planned.stdout and "results/seed2/walls/" not in planned.stdout


def test_a_lidar_above_the_walls_is_refused_naming_the_obstacle(config):
    """Mounted at 0.6 m it scans over the 0.5 m walls: the robot left the arena, exit 0."""
    config["lidar"]["mount_height"] = 0.6
    with pytest.raises(ConfigError, match=r"lidar.mount_height \(0.6 m\) must be below the lowest obstacle of arena"):
        check_config(config)


def test_a_lidar_blind_near_the_robot_is_refused(config):
    """min_range 0.6: obstacles closer than that are invisible and the robot drove into them."""
    config["lidar"]["min_range"] = 0.6
    with pytest.raises(ConfigError, match=r"lidar.min_range \(0.6\) must be below robot.collision_radius"):
        check_config(config)


@pytest.mark.parametrize("section, key, value", [("camera", "hfov_deg", 1e-6), ("camera", "hfov_deg", 179.0)])
def test_a_camera_the_renderer_cannot_draw_is_refused(config, section, key, value):
    config[section][key] = value
    assert key in _schema_error(config)


def test_render_threads_default_to_one_and_none_is_refused(config):
    from snakemake.utils import validate

    config["render"].pop("threads", None)
    validate(config, str(REPO / "workflow/schemas/config.schema.yaml"))
    assert config["render"]["threads"] == 1
    config["render"]["threads"] = 0
    assert "threads" in _schema_error(config) and "minimum" in _schema_error(config)


@pytest.mark.parametrize("setting, key", [({"precision": "bf16"}, "precision"), ({"device": "cuda"}, "device")])
def test_onnx_runtime_where_it_cannot_run_is_refused_by_the_schema_as_by_the_options(config, setting, key):
    from vpce.encoding.features.cnn.options import CNNOptions

    config["features"]["cnn"] |= {"runtime": "onnxruntime", **setting}
    assert key in _schema_error(config)
    with pytest.raises(ValueError, match="option 'runtime' is 'onnxruntime'"):
        CNNOptions(**config["features"]["cnn"])
    config["features"]["cnn"]["runtime"] = "torch"
    validate(config, str(REPO / "workflow/schemas/config.schema.yaml"))
    CNNOptions(**config["features"]["cnn"])


def test_one_place_cell_is_refused_by_the_schema(config):
    config["cells"]["k"] = [1]
    assert "cells" in _schema_error(config) and "minimum" in _schema_error(config)


def test_a_robot_too_large_for_an_arena_is_refused_naming_the_arena(config):
    """collision_radius 3: once "no start position", naming no arena."""
    config["robot"]["collision_radius"] = 3.0
    with pytest.raises(
        ConfigError, match=r"^arenas: arena 'open': .*open.yaml: no free space for a robot of collision radius 3.0 m"
    ):
        check_config(config)


def test_a_walk_too_short_for_table2_groups_is_refused_before_any_job(config):
    """20 moves give at most 20 stops, so on average 20 x 0.2 = 4 evaluation images a
    heading: no reference can be expected to have 5 same-heading members. Three headings
    count as "same" at same_max_deg 45, and then it can."""
    config["exploration"]["iterations"] = 20
    config["cells"]["k"] = [10, 20, 100]
    config["spatial_encoding"]["figure"]["k"] = 10
    for experiment in config["wall_experiments"].values():
        experiment["k"] = 10
    with pytest.raises(
        ConfigError,
        match=r"^spatial_encoding.group_size: 5 Close-Same members .* 1 heading\(s\); .* gives at most 4.0 .* 'open'",
    ):
        check_config(config)
    config["spatial_encoding"]["group_size"] = 3
    check_config(config)
    config["spatial_encoding"].update(group_size=5, same_max_deg=45.0)
    check_config(config)


def test_distant_groups_farther_than_the_arena_is_wide_are_refused(config):
    config["spatial_encoding"]["distant_min_m"] = 6.0
    with pytest.raises(ConfigError, match=r"spatial_encoding.distant_min_m: 6.0 m .* arena 'open' .* \(4.\d\d m\)"):
        check_config(config)


def test_command_line_strings_become_what_the_schema_wants():
    """Snakemake 9 hands `--config seeds=[3] export={nwb: true}` over as text inside lists
    and mappings; the schema's types turn them back, and leave real strings alone."""
    from vpce.config import typed_command_line_values

    schema = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
    given = {
        "seeds": ["3", "4"],
        "export": {"nwb": "true"},
        "cells": {"k": ["10", "20"], "tol": "1e-4", "alpha": "max"},
        "analysis": {"held_out_walk": "False", "conventions": "bnt"},
        "arenas": ["open"],
        "camera": {"hfov_deg": "wide"},
    }
    typed_command_line_values(given, schema)
    assert given["seeds"] == [3, 4] and given["export"] == {"nwb": True}
    assert given["cells"] == {"k": [10, 20], "tol": 1e-4, "alpha": "max"}
    assert given["analysis"] == {"held_out_walk": False, "conventions": "bnt"}
    assert given["arenas"] == ["open"] and given["camera"] == {"hfov_deg": "wide"}  # the schema names it
    odd = {"seeds": ["--3", "1.5"], "features": {"cnn": {"weights_path": "null"}}}
    typed_command_line_values(odd, schema)
    assert odd == {"seeds": ["--3", "1.5"], "features": {"cnn": {"weights_path": None}}}


def test_null_drops_named_entries_from_a_file_or_the_command_line(config):
    from vpce.config import drop_null_entries

    config["probes"]["wall1_dense"] = None
    config["wall_experiments"]["walls"] = "null"  # --config 'wall_experiments={walls: null}'
    config["features"]["cnn"]["weights_path"] = None  # not a named-entry section: kept
    drop_null_entries(config)
    assert "wall1_dense" not in config["probes"] and "wall1" in config["probes"]
    assert set(config["wall_experiments"]) == {"wall_addition", "wall_removal"}
    assert config["features"]["cnn"]["weights_path"] is None


@pytest.mark.parametrize(
    "variants, message",
    [
        ([{"name": "a", "sparsity": "none"}, {"name": "a", "sparsity": "kwta", "sparsity_k": 2}], r"\['a'\] are used"),
        ([{"name": "dense", "sparsity": "kwta", "sparsity_k": 2}], "'dense' names the dense cells"),
    ],
)
def test_sparsity_variant_names_label_rows_once(config, variants, message):
    config["analysis"]["sparsity_variants"] = variants
    with pytest.raises(ConfigError, match=rf"^analysis.sparsity_variants: .*{message}"):
        check_config(config)


# ----------------------------------------------------------------------------- datasets


@pytest.fixture
def recorded(config, tmp_path):
    """The default config with a small recording `rec` added as a source and a fitted one."""
    from test_recordings import make_recording

    entry = make_recording(tmp_path / "rec", n=400, size=(32, 24), columns={"stop": np.arange(400) // 8})
    config["datasets"] = {"rec": entry}
    config["source_settings"] = {"rec": {"same_max_deg": 22.5}}  # recorded headings are continuous
    config["arenas"] = [*config["arenas"], "rec"]
    config["cells"]["arenas"] = [*config["cells"]["arenas"], "rec"]
    config["cells"]["k"] = [10, 20, 100]
    validate(config, str(REPO / "workflow/schemas/config.schema.yaml"))
    return config


def test_a_dataset_passes_the_checks(recorded):
    check_config(recorded)


def test_a_dataset_not_named_in_arenas(recorded):
    recorded["arenas"].remove("rec")
    recorded["cells"]["arenas"].remove("rec")
    recorded["source_settings"] = {}
    with pytest.raises(
        ConfigError, match=r"datasets.rec: not in arenas .* \(or drop the entry: `datasets: \{rec: null\}`"
    ):
        check_config(recorded)


def test_a_dataset_named_as_an_arena_file(recorded):
    recorded["datasets"] = {"open": recorded["datasets"]["rec"]}
    recorded["source_settings"] = {}
    recorded["arenas"] = ["open", "walls"]
    recorded["cells"]["arenas"] = ["open", "walls"]
    with pytest.raises(ConfigError, match=r"datasets.open: the name is also the arena file"):
        check_config(recorded)


def test_a_dataset_row_without_its_image_is_refused_before_any_job(recorded, tmp_path):
    (tmp_path / "rec/images/img_007.png").unlink()
    with pytest.raises(ConfigError, match=r"datasets.rec: .*poses.csv: 1 pose row\(s\) have no image .* row 8"):
        check_config(recorded)


def test_a_dataset_with_poses_outside_the_rate_map_grid(recorded, tmp_path):
    import pandas as pd

    poses = pd.read_csv(tmp_path / "rec/poses.csv")
    poses["x"] += 5.0
    poses.to_csv(tmp_path / "rec/poses.csv", index=False)
    with pytest.raises(
        ConfigError,
        match=r"poses.csv rows 1, 2, 3, 4, 5 ... \(400 in all\) lie outside the rate-map grid \[-2.8, 2.8\]",
    ):
        check_config(recorded)
    recorded["source_settings"]["rec"]["rate_map_extent_m"] = 6.5
    check_config(recorded)


def test_a_dataset_too_small_for_its_distant_group(recorded):
    recorded["spatial_encoding"]["distant_min_m"] = 2.5  # the walk spans 2 m
    with pytest.raises(ConfigError, match=r"distant_min_m: 2.5 m is more than any two poses of dataset 'rec'"):
        check_config(recorded)
    recorded["source_settings"]["rec"]["distant_min_m"] = 1.5
    check_config(recorded)


def test_a_dataset_k_beyond_its_formation_images(recorded):
    recorded["cells"]["k"] = [10, 400]
    with pytest.raises(
        ConfigError, match=r"cells.k: \[400\] exceed the formation observations dataset 'rec' has \(320\)"
    ):
        check_config(recorded)


def test_probes_are_not_rendered_in_a_dataset(recorded):
    recorded["probes"]["wall1"] = [*recorded["probes"]["wall1"], "rec"]
    with pytest.raises(ConfigError, match=r"probes.wall1: \['rec'\] are datasets; probes are rendered in simulated"):
        check_config(recorded)


def test_a_dataset_takes_image_perturbations_only(recorded):
    recorded["robustness"] = {"n_poses": 20, "n_shuffles": 19, "figure_k": 100, "perturbations": {"blur": [1.0]}}
    check_config(recorded)
    recorded["robustness"]["perturbations"]["light_direction"] = [90.0]
    with pytest.raises(
        ConfigError, match=r"robustness.perturbations.light_direction: renders the world again, and \['rec'\] are"
    ):
        check_config(recorded)


def test_source_settings_of_an_unknown_source(recorded):
    recorded["source_settings"] = {"atlantis": {"close_max_m": 0.4}}
    with pytest.raises(ConfigError, match=r"source_settings: \['atlantis'\] are not in arenas"):
        check_config(recorded)


def test_source_settings_replace_the_global_values_for_that_source_only(recorded):
    from vpce.config import source_analysis_settings, source_spatial_encoding

    recorded["source_settings"] = {"rec": {"rate_map_extent_m": 4.0, "close_max_m": 0.3, "same_max_deg": 22.5}}
    assert source_analysis_settings(recorded, "rec")["rate_maps"]["extent_m"] == 4.0
    assert source_analysis_settings(recorded, "open")["rate_maps"]["extent_m"] == 2.8
    assert source_spatial_encoding(recorded, "rec")["close_max_m"] == 0.3
    assert source_spatial_encoding(recorded, "rec")["distant_min_m"] == 2.0
    assert source_spatial_encoding(recorded, "open")["close_max_m"] == 0.5
    assert source_spatial_encoding(recorded, "rec")["same_max_deg"] == 22.5
    assert source_spatial_encoding(recorded, "open")["same_max_deg"] == 0.0
    assert "place_cell_criteria" not in source_analysis_settings(recorded, "rec")


def test_a_dataset_whose_continuous_headings_fill_no_same_group(recorded):
    recorded["source_settings"] = {}  # same_max_deg 0: no two recorded headings are equal
    with pytest.raises(ConfigError, match=r"spatial_encoding.same_max_deg: no Table 2 reference of dataset 'rec'"):
        check_config(recorded)


def test_a_dataset_with_fewer_stops_than_stop_blocks(recorded, tmp_path):
    import pandas as pd

    poses = pd.read_csv(tmp_path / "rec/poses.csv").drop(columns="stop")  # 5 mm apart: one stop
    poses.to_csv(tmp_path / "rec/poses.csv", index=False)
    with pytest.raises(ConfigError, match=r"datasets.rec: 1 stop\(s\) \(defined by distance\) are fewer than"):
        check_config(recorded)


def test_a_bad_held_out_recording_is_refused_before_any_job(recorded, tmp_path):
    from test_recordings import make_recording

    held = make_recording(tmp_path / "held", n=40, columns={"stop": np.arange(40) // 4})
    (tmp_path / "held/images/img_003.png").unlink()
    recorded["datasets"]["rec"]["held_out"] = held
    with pytest.raises(ConfigError, match=r"datasets.rec.held_out: .* row 4 \('img_003.png'\)"):
        check_config(recorded)
    recorded["analysis"]["held_out_walk"] = False  # then it is not read
    check_config(recorded)


def test_a_dataset_entry_with_an_unknown_key_fails_the_schema(recorded):
    recorded["datasets"]["rec"]["fps"] = 30
    assert "fps" in _schema_error(recorded)


def test_no_wall_experiments_is_a_valid_config(config):
    config["wall_experiments"] = {}
    config["probes"] = {}
    check_config(config)


def test_the_readmes_dataset_only_config_plans_on_the_default(tmp_path):
    """The README's `Your own recording` config, merged over the default config as a user's
    file is, on a recording at the paths it names: the import and every later rule are
    planned, and nothing is simulated or rendered."""
    import os
    import subprocess

    import pandas as pd

    from test_recordings import make_recording

    readme = (REPO / "README.md").read_text()
    block = readme.split("A config that runs only a recording:")[1].split("```yaml\n", 1)[1].split("```")[0]
    (tmp_path / "config").mkdir()
    (tmp_path / "config/config.yaml").write_text((REPO / "config/config.yaml").read_text())
    (tmp_path / "resources").symlink_to(REPO / "resources")
    (tmp_path / "mine.yaml").write_text(block)
    entry = make_recording(tmp_path / "data/my_robot", n=800, size=(40, 30))
    poses = pd.read_csv(entry["poses"])
    poses["x"] = np.linspace(-3, 3, len(poses))  # inside the block's 4 m grid, 6 m across
    index = np.arange(len(poses))
    poses["timestamp"] = 2.0 * (index // 8) + 0.1 * (index % 8)  # 8 images a stop, 1.3 s between stops
    poses.to_csv(entry["poses"], index=False)
    command = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "-n", "--configfile", "mine.yaml"]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    result = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "results/seed1/my_robot/observations.parquet" in result.stdout
    assert "import_dataset" in result.stdout
    for unwanted in ("simulate", "render_probes", "wall_experiment", "results/seed1/open/"):
        assert unwanted not in result.stdout, unwanted


def test_published_values_given_as_numbers_stop_the_run_naming_the_entry(config, tmp_path):
    """`report.published` whose wall-test p is a YAML number (0.07 for the paper's "0.070"),
    or that is not YAML: refused by the config check, naming the file (and the entry)."""
    published = yaml.safe_load((REPO / config["report"]["published"]).read_text())
    published["wall_tests"][4]["p"] = 0.07
    path = tmp_path / "published.yaml"
    path.write_text(yaml.safe_dump(published, sort_keys=False))
    config["report"]["published"] = str(path)
    expected = rf"report.published: {path}: wall_tests\[4\].p: 0.07 is not of type 'string'"
    with pytest.raises(ConfigError, match=expected):
        check_config(config)
    path.write_text("wall_tests: [")
    with pytest.raises(ConfigError, match=rf"report.published: {path}: not valid YAML"):
        check_config(config)
