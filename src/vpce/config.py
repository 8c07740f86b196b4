"""The workflow config as data: where its files are, which sources it runs, what a wall
experiment reads, how a user's file and the command line merge into it.

Every job imports this module, so it imports no library beyond the standard one: a job
reads names and paths here, and the checks a config passes before any job (and their
libraries) live in `vpce.config_checks`.
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
from pathlib import Path

from vpce.encoding.clusterings import CLUSTERINGS, KMEANS


def arena_path(config: dict, name: str) -> Path:
    return Path(config["arena_dir"]) / f"{name}.yaml"


def probe_path(config: dict, name: str) -> Path:
    return Path(config["probe_dir"]) / f"{name}.yaml"


# Sources: a name in `arenas` is a recorded dataset when it is a key of `datasets`, else a
# simulated arena (a file in arena_dir). Every later rule treats both alike.


def is_dataset(config: dict, name: str) -> bool:
    return name in config.get("datasets", {})


def simulated_arenas(config: dict, names) -> list[str]:
    return [name for name in names if not is_dataset(config, name)]


def source_arena_file(config: dict, name: str) -> str | None:
    """The arena file of a source: a simulated arena's own, a dataset's optional outline."""
    if is_dataset(config, name):
        return config["datasets"][name].get("arena")
    if name in scaled_arenas(config):
        return f"{GENERATED_ARENA_DIR}/{name}.yaml"
    return str(arena_path(config, name))


# The arena-scale study (`scale`, opt-in): the template's plan at each circumradius is an
# arena of its own, named by its size, its file written by rule `scale_arena`.
GENERATED_ARENA_DIR = "results/arenas"


def scaled_arena_name(template: str, circumradius: float) -> str:
    """`<template>_r<circumradius in cm>`: open at 4 m is `open_r400`."""
    return f"{template}_r{round(circumradius * 100)}"


def scaled_arenas(config: dict) -> dict[str, float]:
    """The scale study's arenas, name -> circumradius (none without `scale`)."""
    section = config.get("scale") or {}
    return {scaled_arena_name(section["template"], r): r for r in section.get("circumradii", [])}


def stream_name(config: dict, name: str) -> str:
    """The name a source's seeded streams are keyed by: a dataset's `stream_name`, if set
    (a recording of a simulated walk then draws exactly that walk's numbers), else its name."""
    if is_dataset(config, name):
        return config["datasets"][name].get("stream_name", name)
    return name


def fit_options(config: dict) -> dict:
    """The `cells` settings every fit passes to `VisualPlaceCells` (the other `cells` keys
    say which models to fit and with how many threads)."""
    return {key: config["cells"][key] for key in ("alpha", "normalize", "n_init", "max_iter", "tol")}


def has_held_out_walk(config: dict, name: str) -> bool:
    """Whether decoding gets a held-out walk of the source: simulated, or a dataset's `held_out`."""
    if not config["analysis"]["held_out_walk"]:
        return False
    return not is_dataset(config, name) or bool(config["datasets"][name].get("held_out"))


# Place-cell models: the k-means cells of `cells.k` (the paper's), and the clusterings
# of `cells.clusterings`, each with its k list. A model is named in paths by its label:
# "100" for k-means, "100-gmm" for another clustering, so k-means paths never change.
MODEL_LABEL_PATTERN = r"\d+(-(" + "|".join(CLUSTERINGS[1:]) + "))?"


def model_label(k: int, clustering: str = KMEANS) -> str:
    return str(k) if clustering == KMEANS else f"{k}-{clustering}"


def parse_model_label(label: str) -> tuple[int, str]:
    """(k, clustering) of a model label; the inverse of `model_label`."""
    k, _, clustering = str(label).partition("-")
    return int(k), clustering or KMEANS


def extra_clusterings(config: dict) -> dict[str, list[int]]:
    """`cells.clusterings`: the clusterings beyond k-means and their k lists (none by default)."""
    return config["cells"].get("clusterings") or {}


def model_labels(config: dict) -> list[str]:
    """Every fitted model's label: the k-means k first, then each other clustering's."""
    return [model_label(k) for k in config["cells"]["k"]] + clustering_model_labels(config)


def clustering_model_labels(config: dict) -> list[str]:
    """The labels of the models of `cells.clusterings`, clustering by clustering."""
    return [model_label(k, clustering) for clustering, ks in extra_clusterings(config).items() for k in ks]


def compared_model_labels(config: dict) -> list[str]:
    """The models the clustering claims compare: the k-means cells at every k another
    clustering is fitted at, then those clusterings' models (none without one)."""
    ks = sorted({k for ks in extra_clusterings(config).values() for k in ks})
    return [model_label(k) for k in ks] + clustering_model_labels(config)


SOURCE_SPATIAL_KEYS = ("close_max_m", "distant_min_m", "same_max_deg", "different_min_deg")


def source_settings_of(config: dict, name: str) -> dict:
    """A source's `source_settings` entry; a scaled arena has its template's."""
    if name in scaled_arenas(config):
        name = config["scale"]["template"]
    return config.get("source_settings", {}).get(name, {})


def source_spatial_encoding(config: dict, name: str) -> dict:
    """The Table 2 grouping settings of a source: `spatial_encoding` (without its figure),
    with the source's `source_settings` distances and angles in place of the global ones."""
    spec = {key: value for key, value in config["spatial_encoding"].items() if key != "figure"}
    own = source_settings_of(config, name)
    return spec | {key: own[key] for key in SOURCE_SPATIAL_KEYS if key in own}


def source_analysis_settings(config: dict, name: str) -> dict:
    """`analysis` of a source, with its own rate-map extent when `source_settings` gives one
    (a scaled arena: its template's, which the workflow scales with the plan); without the
    place-cell thresholds, which only `analysis_tables` applies."""
    settings = {key: value for key, value in config["analysis"].items() if key != "place_cell_criteria"}
    own = source_settings_of(config, name)
    if "rate_map_extent_m" in own:
        settings["rate_maps"] = settings["rate_maps"] | {"extent_m": own["rate_map_extent_m"]}
    return settings


# The sensitivity study (`sensitivity`, opt-in): each setting is the paper's pipeline rerun
# with a few config values changed, a Snakemake module whose files live under
# `SENSITIVITY_DIR/<setting>/` in a run's own layout (a setting of the Table 2 groups alone
# reuses the default run's files: `reuses_default_run`). The default run is the setting
# `DEFAULT_SETTING`.
SENSITIVITY_DIR = "results/sensitivity"
DEFAULT_SETTING = "default"
# The key a setting's module config carries its name under (the workflow adds it after the
# checks; the schema refuses it in a user's config).
SETTING_KEY = "sensitivity_setting"
# What a setting's run leaves out: the opt-in studies, and what no claim reads (the held-out
# walk decodes only; the NWB export).
SETTING_DROPPED = ("sensitivity", "scale", "robustness")
# Values every setting's run sets itself (no claim reads them), so a setting may not.
SETTING_FORCED = {"cells.clusterings": None, "analysis.held_out_walk": False, "export.nwb": False}
# Keys a setting may not change: the replicates, the studies it leaves out, what it forces.
SETTING_FIXED = ("seeds", *SETTING_DROPPED, *SETTING_FORCED)
# Config values that are paths, made absolute in a setting's config so that the module's
# prefix (which moves every relative input and output) leaves them where they are.
CONFIG_PATHS = (("arena_dir",), ("probe_dir",), ("report", "published"), ("report", "ca1_literature"))
# Keys only the Table 2 groups read (`draw_groups`): a setting that changes nothing else
# has the default run's walks, features, cells, Table 1, wall tests and place-cell table, so
# it reuses them and builds only its own groups, Table 2 and claims (rules named
# `sensitivity_<GROUPING_RULES>_<rule>`), not a module of its own.
GROUPING_KEYS = tuple(f"spatial_encoding.{key}" for key in ("n_references", "group_size", *SOURCE_SPATIAL_KEYS))
GROUPING_RULES = "grouping"  # rules/sensitivity.smk names them so: no setting may be called so


def reuses_default_run(overrides: dict) -> bool:
    """Whether a sensitivity setting changes only `GROUPING_KEYS` (then the default run's
    files are the setting's own up to the groups)."""
    return all(key in GROUPING_KEYS for key in overrides)


def sensitivity_settings(config: dict) -> dict[str, dict]:
    """`sensitivity.settings`: setting name -> {dotted config key: value} (none by default)."""
    return (config.get("sensitivity") or {}).get("settings", {})


def with_overrides(config: dict, overrides: dict) -> dict:
    """A deep copy of `config` with each dotted key (`camera.hfov_deg`) set to its value;
    KeyError naming a key the config does not have."""
    changed = copy.deepcopy(config)
    for dotted, value in overrides.items():
        *parents, last = dotted.split(".")
        node = changed
        for depth, key in enumerate([*parents, last]):
            if not isinstance(node, dict) or key not in node:
                raise KeyError(f"{'.'.join([*parents, last][: depth + 1])} is not a key of the config")
            if depth < len(parents):
                node = node[key]
        node[last] = copy.deepcopy(value)
    return changed


def setting_config(config: dict, overrides: dict, root: Path) -> dict:
    """The config of one sensitivity setting: `config` with `overrides`, without
    `SETTING_DROPPED`, the other clusterings, the held-out walk and the NWB export, and with
    its paths absolute (against `root`, the working directory)."""
    changed = with_overrides({k: v for k, v in config.items() if k not in SETTING_DROPPED}, overrides)
    changed["cells"].pop("clusterings", None)
    changed = with_overrides(changed, {key: value for key, value in SETTING_FORCED.items() if value is not None})
    for path in CONFIG_PATHS:
        node = changed
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = str((root / node[path[-1]]).resolve())
    return changed


# Probe role (`vpce.analysis.wall_statistics.PROBE_ROLES`) -> the prefix of its file keys
# in a wall experiment's inputs, and its key in the experiment's config entry.
PROBE_FILES = {"paper": ("", "probe_set"), "inference": ("inference_", "inference_probe_set")}


def wall_conditions(experiment: dict) -> dict[str, str]:
    """Condition -> arena the probes are rendered in, of one `wall_experiments` entry."""
    return {condition: experiment[condition] for condition in ("before", "after") if condition in experiment}


def primary_condition(experiment: dict) -> str:
    """The condition the paper reports: `after` in a change experiment, else `before`."""
    return "after" if "after" in experiment else "before"


def experiment_renders(experiment: dict) -> list[tuple[str, str]]:
    """(arena, probe set) of every probe render one wall experiment reads: each probe role's
    set, in each condition's arena."""
    return [
        (arena, experiment[key]) for _, key in PROBE_FILES.values() for arena in wall_conditions(experiment).values()
    ]


def probe_renders(config: dict) -> list[tuple[str, str]]:
    """(arena, probe set) pairs that some wall experiment reads, in `probes` order: a render
    nothing reads is not scheduled, so a config that drops experiments drops their renders."""
    used = {render for experiment in config["wall_experiments"].values() for render in experiment_renders(experiment)}
    return [(arena, probe) for probe, arenas in config["probes"].items() for arena in arenas if (arena, probe) in used]


def probe_encodings(config: dict) -> list[tuple[str, str, int, str, str]]:
    """(cells arena, method, k, probe arena, probe set): every probe render a wall experiment
    encodes with its cells, in `probe_renders` order and each once (two experiments can
    share a model and a render)."""
    encodings = {
        (experiment["cells_arena"], experiment["method"], experiment["k"], *render): None
        for experiment in config["wall_experiments"].values()
        for render in experiment_renders(experiment)
    }
    order = {render: index for index, render in enumerate(probe_renders(config))}
    return sorted(encodings, key=lambda encoding: (order[encoding[3:]], encoding[:3]))


def probe_features(config: dict) -> list[tuple[str, str, str]]:
    """(probe arena, probe set, method): the probe features some wall experiment reads (its
    cells encode them, and `analyse_model` decodes the inference set's), each once."""
    return list(dict.fromkeys((arena, probe_set, method) for _, method, _, arena, probe_set in probe_encodings(config)))


# Sections of named entries that a user's config file merges into the default's; an entry
# set to null there is dropped (Snakemake merges mappings key by key, so without this a
# user could only add entries, never remove the default's).
NAMED_ENTRY_SECTIONS = ("probes", "wall_experiments", "datasets", "source_settings")


def drop_null_entries(config: dict) -> None:
    """Remove, in place, the entries of `NAMED_ENTRY_SECTIONS` a config set to null (in a
    file) or to `null` (on the command line, where Snakemake passes it as text)."""
    for section in NAMED_ENTRY_SECTIONS:
        entries = config.get(section)
        if isinstance(entries, dict):
            for name in [name for name, entry in entries.items() if entry is None or entry == "null"]:
                del entries[name]


def typed_command_line_values(config: dict, schema: dict) -> None:
    """`--config` values arrive as text inside lists and mappings (`seeds=[3]` gives ['3'],
    `export={nwb: true}` gives {'nwb': 'true'}): turn, in place, each string where the
    schema wants a boolean, an integer, a number or allows null into one, if it reads as
    one. Strings only come from the command line, and from YAML 1.1 numbers without a dot
    (`1e-4`), which are meant as numbers too; anything else is left for the schema to
    refuse by name. A named entry set to the text `null` is dropped by `drop_null_entries`."""

    def resolve(node: dict) -> dict:
        while isinstance(node, dict) and "$ref" in node:
            node = schema["$defs"][node["$ref"].rsplit("/", 1)[1]]
        return node if isinstance(node, dict) else {}

    def typed(value: str, kind):
        kinds = kind if isinstance(kind, list) else [kind]
        text = value.strip()
        if "null" in kinds and text in ("null", "~"):
            return None
        if "boolean" in kinds and text.lower() in ("true", "false"):
            return text.lower() == "true"
        if "integer" in kinds and re.fullmatch(r"-?\d+", text):
            return int(text)
        if "number" in kinds and re.fullmatch(r"-?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", text):
            return float(text)
        return value

    def visit(value, node):
        node = resolve(node)
        if isinstance(value, dict):
            properties, extra = node.get("properties", {}), node.get("additionalProperties")
            for key in value:
                child = properties.get(key, extra if isinstance(extra, dict) else None)
                if child is not None:
                    value[key] = visit(value[key], child)
        elif isinstance(value, list) and isinstance(node.get("items"), dict):
            value[:] = [visit(item, node["items"]) for item in value]
        elif isinstance(value, str):
            return typed(value, node.get("type"))
        return value

    visit(config, schema)


# The config sections that decide a fitted model (with its arena file and seed): the walk,
# its images, the features and the cells.
MODEL_SECTIONS = ("camera", "lidar", "robot", "exploration", "features", "cells")


def model_config_sha256(config: dict) -> str:
    """SHA-256 of `MODEL_SECTIONS` of the config as canonical JSON (keys sorted): names the
    settings a model was made with, and changes with nothing else (a report path, an
    analysis threshold), so a job that records it reruns only when the model would."""
    sections = {name: config[name] for name in MODEL_SECTIONS}
    return hashlib.sha256(json.dumps(sections, sort_keys=True).encode()).hexdigest()


def canonical(value):
    """The config with every mapping's keys sorted, so that rule params (which Snakemake
    compares as text) do not change when a user's file merely orders keys differently."""
    if isinstance(value, dict):
        return {key: canonical(value[key]) for key in sorted(value)}
    if isinstance(value, list):
        return [canonical(item) for item in value]
    return value
