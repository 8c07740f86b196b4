"""One definition per concept: the config schema, the extractors' options and the docs agree,
and the concepts the issue found re-derived live in one place."""

from __future__ import annotations

import ast
import re

import numpy as np
import pytest
import yaml

from conftest import REPO
from vpce.encoding.features import option_names
from vpce.encoding.features.cnn.options import (
    BOOLEANS,
    CHOICES,
    INTEGER_MINIMUM,
    ONNXRUNTIME_DEVICES,
    ONNXRUNTIME_PRECISIONS,
    OPTION_NAMES,
    CNNOptions,
)

SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
CONFIG_DOCS = (REPO / "config/README.md").read_text()


def schema_section(*path: str) -> dict:
    node = SCHEMA
    for key in path:
        node = node["properties"][key]
    return node["properties"]


def documented_keys(prefix: str) -> set[str]:
    """Keys `prefix.<key>` named in the first column of config/README.md's table."""
    keys = set()
    for line in CONFIG_DOCS.splitlines():
        if line.startswith("| `"):
            first_column = line.split("|")[1]
            keys |= {m for m in re.findall(rf"`{re.escape(prefix)}\.(\w+)`", first_column)}
    return keys


@pytest.mark.parametrize("method", ["cnn", "multimodal"])
def test_schema_extractor_and_docs_list_the_same_options(method):
    names = set(option_names(method))
    assert set(schema_section("features", method)) == names
    assert documented_keys(f"features.{method}") == names


def test_cnn_choices_and_ranges_are_the_schemas():
    section = schema_section("features", "cnn")
    for key, allowed in CHOICES.items():
        assert section[key]["enum"] == list(allowed), key
    for key in BOOLEANS:
        assert section[key]["type"] == "boolean", key
    for key, low in INTEGER_MINIMUM.items():
        assert section[key] == {"type": "integer", "minimum": low}, key


def test_what_onnx_runtime_can_take_is_the_schemas():
    cnn = SCHEMA["properties"]["features"]["properties"]["cnn"]
    assert cnn["if"] == {"properties": {"runtime": {"const": "onnxruntime"}}, "required": ["runtime"]}
    assert cnn["then"]["properties"]["precision"]["enum"] == list(ONNXRUNTIME_PRECISIONS)
    assert cnn["then"]["properties"]["device"]["enum"] == list(ONNXRUNTIME_DEVICES)


@pytest.mark.parametrize("key", sorted(CHOICES))
def test_a_value_the_schema_refuses_the_extractor_refuses(key):
    with pytest.raises(ValueError, match=key):
        CNNOptions(**{key: "not-a-choice"})


def test_the_shipped_cnn_config_builds_options():
    config = yaml.safe_load((REPO / "config/config.yaml").read_text())
    assert set(config["features"]["cnn"]) <= set(OPTION_NAMES)
    CNNOptions(**config["features"]["cnn"])


def test_one_definition_of_the_eight_headings():
    from vpce.analysis import decoding, place_fields
    from vpce.world import exploration, headings, probes

    assert headings.N_HEADINGS == 8
    np.testing.assert_array_equal(headings.HEADING_ANGLES, np.arange(8) * np.pi / 4)
    for module in (exploration, probes, decoding, place_fields):
        assert module.N_HEADINGS is headings.N_HEADINGS, module.__name__
    # No other module defines them again or spells the count: no 8 multiplying or
    # dividing, no range(8), no pi / 4.
    for path in (REPO / "src/vpce").rglob("*.py"):
        if path.name == "headings.py":
            continue
        source = strip_comments_and_docstrings(path)
        assert not re.search(r"(?<![\d.])8 \* |/ 8\b|range\(8\)|pi / 4", source), path
        assigned = {
            target.id
            for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Assign)
            for target in node.targets
            if isinstance(target, ast.Name)
        }
        assert not assigned & {"N_HEADINGS", "HEADING_STEP", "HEADING_ANGLES", "N_ACTIONS"}, path


def strip_comments_and_docstrings(path) -> str:
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(body, list)
            and body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
        ):
            body[0].value.value = ""
    return ast.unparse(tree)


def test_one_metadata_key():
    """Every reader and writer of the project's Parquet metadata uses io.METADATA_KEY."""
    for path in (REPO / "src/vpce").rglob("*.py"):
        if path.name == "io.py":
            continue
        text = strip_comments_and_docstrings(path)
        assert "b'vpce'" not in text and 'b"vpce"' not in text, path


def test_primary_condition_is_defined_once():
    """The rule 'after if the experiment has one, else before' lives in vpce.config."""
    from vpce.config import primary_condition

    assert primary_condition({"before": "walls"}) == "before"
    assert primary_condition({"before": "walls", "after": "walls_wall1_removed"}) == "after"
    sources = [*(REPO / "src/vpce").rglob("*.py"), *(REPO / "workflow/rules").glob("*.smk")]
    for path in sources:
        if path.name == "config.py":
            continue
        text = path.read_text()
        assert '"after" if' not in text and 'get("after"' not in text and '"after" in e' not in text, path


def test_place_field_conventions_are_the_schemas():
    from vpce.analysis.place_fields import CONVENTIONS

    assert SCHEMA["properties"]["analysis"]["properties"]["conventions"]["enum"] == list(CONVENTIONS)
    assert "`analysis.conventions`" in CONFIG_DOCS


def test_probe_roles_and_their_files_are_one_list():
    from vpce.analysis.wall_statistics import PROBE_ROLES
    from vpce.config import PROBE_FILES

    assert tuple(PROBE_FILES) == PROBE_ROLES
    for path in [*(REPO / "src/vpce").rglob("*.py"), *(REPO / "workflow/rules").glob("*.smk")]:
        if path.name != "config.py":
            assert '"inference_"' not in path.read_text(), path


def test_the_dataset_keys_are_the_schemas_and_documented_with_the_specs_defaults():
    """One list of a dataset entry's keys: the schema's, the config README's, and the
    defaults the README states are `RecordingSpec`'s."""
    import dataclasses

    from vpce.world.recordings import RecordingSpec

    entry = SCHEMA["properties"]["datasets"]["additionalProperties"]["properties"]
    assert documented_keys("datasets.<name>") == set(entry)
    defaults = {f.name: f.default for f in dataclasses.fields(RecordingSpec) if f.default is not dataclasses.MISSING}
    assert set(defaults) - {"resize_to"} <= set(entry)
    for key in ("stop_gap_s", "stop_distance_m", "drop_alpha"):
        row = next(line for line in CONFIG_DOCS.splitlines() if line.startswith(f"| `datasets.<name>.{key}`"))
        assert row.split("|")[2].strip() == str(defaults[key]).lower(), key
    settings = SCHEMA["properties"]["source_settings"]["additionalProperties"]["properties"]
    row = next(line for line in CONFIG_DOCS.splitlines() if line.startswith("| `source_settings.<name>`"))
    assert all(f"`{key}`" in row for key in settings)
