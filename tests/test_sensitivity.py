"""The sensitivity study: a setting's config is the default's with its values changed and
the opt-in studies left out, verdicts over seeds and settings have known answers, and bad
settings are refused naming the setting and key."""

from __future__ import annotations

import copy
from pathlib import Path

import pandas as pd
import pytest
import yaml

from conftest import REPO
from vpce.analysis.sensitivity import VERDICTS, claim_sensitivity, setting_verdicts, verdict_of
from vpce.config import GROUPING_KEYS, reuses_default_run, setting_config, source_spatial_encoding, with_overrides
from vpce.config_checks import ConfigError, check_config
from vpce.figures import sensitivity_figure

SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())


@pytest.fixture
def config(monkeypatch):
    monkeypatch.chdir(REPO)
    return copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))


def test_overrides_set_dotted_keys_on_a_copy_and_name_a_key_the_config_lacks(config):
    changed = with_overrides(config, {"camera.hfov_deg": 60.0, "exploration.bias_weights": [1, 1, 1, 0, 0]})
    assert changed["camera"]["hfov_deg"] == 60.0 and config["camera"]["hfov_deg"] == 45.0
    assert changed["exploration"]["bias_weights"] == [1, 1, 1, 0, 0] and changed["camera"]["width"] == 224
    with pytest.raises(KeyError, match="camera.fov is not a key of the config"):
        with_overrides(config, {"camera.fov": 60})
    with pytest.raises(KeyError, match="camera.hfov_deg.x is not a key of the config"):
        with_overrides(config, {"camera.hfov_deg.x": 1})


def test_a_setting_leaves_out_the_opt_in_studies_and_what_no_claim_reads(config):
    config.update(yaml.safe_load((REPO / "config/future.yaml").read_text()))
    config["sensitivity"] = {"settings": {"wide": {"camera.hfov_deg": 60.0}}}
    changed = setting_config(config, {"camera.hfov_deg": 60.0}, REPO)
    assert not {"sensitivity", "scale", "robustness"} & set(changed) and "clusterings" not in changed["cells"]
    assert changed["analysis"]["held_out_walk"] is False and changed["export"]["nwb"] is False
    assert Path(changed["arena_dir"]) == REPO / "resources/arenas" and Path(changed["report"]["published"]).is_file()
    assert "scale" in config and config["analysis"]["held_out_walk"] is True  # the original is untouched


def test_only_settings_of_what_the_groups_read_reuse_the_default_run(config):
    """The grouping keys are exactly what `draw_groups` is given, so a setting of them alone
    can share every file before the groups; any other key makes the setting a module."""
    assert set(GROUPING_KEYS) == {f"spatial_encoding.{key}" for key in source_spatial_encoding(config, "open")}
    # Who reads the section: the groups' spec (draw_groups, and a threshold setting's copy of
    # it), the figure's model, the config checks. A new reader must be added here, and if
    # it is not a figure or a check, to GROUPING_KEYS' exclusions.
    readers = sorted(
        f"{path.relative_to(REPO).as_posix()}: {line.strip()}"
        for folder in ("src", "workflow/rules")
        for path in sorted((REPO / folder).rglob("*"))
        if path.suffix in (".py", ".smk")
        for line in path.read_text().splitlines()
        if ('"spatial_encoding"]' in line or "source_spatial_encoding(" in line) and "def " not in line
    )
    assert [reader.split(":")[0] for reader in readers] == [
        "src/vpce/config.py",
        "src/vpce/config_checks.py",
        "src/vpce/config_checks.py",
        "src/vpce/config_checks.py",
        "workflow/rules/common.smk",
        "workflow/rules/common.smk",
        "workflow/rules/experiments.smk",
    ], readers
    future = yaml.safe_load((REPO / "config/future.yaml").read_text())["sensitivity"]["settings"]
    reusing = {name for name, overrides in future.items() if reuses_default_run(overrides)}
    assert reusing == {"close_0_3", "close_0_75", "distant_1_5", "distant_2_5"}
    assert reuses_default_run({"spatial_encoding.n_references": 10, "spatial_encoding.same_max_deg": 5.0})
    assert not reuses_default_run({"spatial_encoding.close_max_m": 0.3, "camera.hfov_deg": 45.0})
    assert not reuses_default_run({"spatial_encoding.figure": {"arena": "walls", "method": "cnn", "k": 100}})


def claims_of(reproduced: dict) -> pd.DataFrame:
    return pd.DataFrame([{"claim": c, "text": c, "scope": "open", "reproduced": r} for c, r in reproduced.items()])


def test_verdicts_over_seeds_and_counts_over_settings_have_known_answers():
    claims = {
        "default": [claims_of({"a": True, "b": False, "c": None}), claims_of({"a": True, "b": True, "c": None})],
        "wide": [claims_of({"a": False, "b": True, "c": None}), claims_of({"a": False, "b": True, "c": True})],
        "small": [claims_of({"a": "True", "b": "False"}), claims_of({"a": None, "b": "False"})],
    }
    verdicts = setting_verdicts(claims, [1, 2])
    by_key = verdicts.set_index(["setting", "claim"])["verdict"]
    assert by_key[("default", "a")] == "holds" and by_key[("default", "b")] == "mixed"
    assert by_key[("default", "c")] == "untestable" and by_key[("wide", "a")] == "fails"
    assert by_key[("wide", "c")] == "holds" and by_key[("small", "a")] == "holds"
    assert by_key[("small", "c")] == "missing", "a claim the setting's run does not make"
    assert len(verdicts) == 9
    summary = claim_sensitivity(verdicts, "default").set_index("claim")
    assert summary.loc["a", ["default", "n_settings", "n_holds", "n_fails"]].tolist() == ["holds", 2, 1, 1]
    assert summary.loc["a", "not_holding_in"] == "wide"
    assert summary.loc["a", "statement"] == "holds by default; holds in 1 of 2 testable settings (not in wide)"
    assert summary.loc["b", "statement"] == (
        "holds in some seeds by default; holds in 1 of 2 testable settings (not in small)"
    )
    assert summary.loc["c", "n_settings"] == 2 and summary.loc["c", "n_missing"] == 1
    assert summary.loc["c", "statement"] == (
        "is untestable by default; holds in 1 of 1 testable settings; not made in 1"
    )
    assert (verdict_of(0, 0), verdict_of(3, 3), verdict_of(3, 1), verdict_of(3, 0)) == (
        "untestable",
        "holds",
        "mixed",
        "fails",
    )
    figure = sensitivity_figure(verdicts, ["default", "wide", "small"])
    grid = figure.axes[0].images[0].get_array()
    assert [[VERDICTS[int(value)] for value in row] for row in grid] == [
        ["holds", "fails", "holds"],
        ["mixed", "holds", "fails"],
        ["untestable", "holds", "missing"],
    ]


def test_a_claim_without_a_scope_keeps_its_rows():
    claims = {"default": [claims_of({"a": True}).assign(scope=None)], "wide": [claims_of({"a": False})]}
    verdicts = setting_verdicts(claims, [1])
    assert len(verdicts) == 4 and verdicts["verdict"].tolist().count("missing") == 2
    assert len(claim_sensitivity(verdicts, "default")) == 2


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"default": {"camera.hfov_deg": 60.0}}, r"sensitivity.settings.default: 'default' names the run"),
        ({"grouping": {"camera.hfov_deg": 60.0}}, r"sensitivity.settings.grouping: 'grouping' names the threshold"),
        ({"wide": {"camera.fov": 60.0}}, r"sensitivity.settings.wide: camera.fov is not a key of the config"),
        ({"again": {"seeds": [2]}}, r"sensitivity.settings.again: \['seeds'\] cannot change in a setting"),
        ({"walk": {"analysis.held_out_walk": True}}, r"sensitivity.settings.walk: \['analysis.held_out_walk'\] cannot"),
        ({"gmm": {"cells.clusterings.gmm": [100]}}, r"\['cells.clusterings.gmm'\] cannot change in a setting"),
        ({"wide": {"camera.hfov_deg": "wide"}}, r"sensitivity.settings.wide: camera.hfov_deg: 'wide' is not of type"),
        ({"near": {"camera.near": 20.0}}, r"sensitivity.settings.near: camera.near \(20.0\) must be smaller"),
    ],
)
def test_bad_settings_are_refused_naming_the_setting_and_key(config, settings, message):
    config["sensitivity"] = {"settings": settings}
    with pytest.raises(ConfigError, match=message):
        check_config(config, SCHEMA)


def test_a_valid_setting_passes(config):
    config["sensitivity"] = {"settings": {"wide": {"camera.hfov_deg": 60.0}}}
    check_config(config, SCHEMA)
