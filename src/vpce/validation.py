"""JSON-schema validation of YAML documents, with errors that name the offending item."""

from __future__ import annotations

from importlib import resources

import jsonschema
import yaml

# libyaml's parser where PyYAML's wheel has it (the same documents, several times faster:
# every Snakemake start reads the schemas, arenas and probe sets).
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml(text: str | bytes):
    """A YAML document, loaded safely (plain data only)."""
    return yaml.load(text, Loader=_SAFE_LOADER)


def load_yaml_document(text: str | bytes, source: str, error_type: type[Exception]):
    """`load_yaml` of a user's file: a parse error is raised as `error_type`, naming `source`."""
    try:
        return load_yaml(text)
    except yaml.YAMLError as error:
        raise error_type(f"{source}: not valid YAML: {error}") from error


def load_schema(name: str) -> dict:
    """A schema shipped in the package (`vpce/schemas/<name>.schema.yaml`)."""
    return load_yaml(resources.files("vpce").joinpath(f"schemas/{name}.schema.yaml").read_text())


def validate_document(document, schema: dict, source: str, error_type: type[Exception]) -> None:
    """Raise `error_type` naming the file and the first invalid item, e.g. `landmarks[2] (red).radius`."""
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(document), key=lambda e: list(e.absolute_path))
    if errors:
        error = errors[0]
        raise error_type(f"{source}: {json_path(error.absolute_path, document)}: {error.message}")


def json_path(path, document) -> str:
    """A readable location, naming list items by their `name` where they have one."""
    parts, node = [], document
    for key in path:
        if isinstance(key, int):
            label = f"[{key}]"
            if isinstance(node, list) and isinstance(node[key], dict) and "name" in node[key]:
                label += f" ({node[key]['name']})"
            parts.append(label)
        else:
            parts.append(("." if parts else "") + str(key))
        node = node[key]
    return "".join(parts) or "(top level)"
