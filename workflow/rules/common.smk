from vpce.config import arena_path, probe_path, probe_renders
from vpce.seeds import integer_seed

RESULTS = "results"
LOGS = f"{RESULTS}/logs"
BENCHMARKS = f"{RESULTS}/benchmarks"
ARENAS_IN_USE = list(
    dict.fromkeys([*config["arenas"], *(a for a, _ in probe_renders(config))])
)
METHODS = config["features"]["methods"]
FIT_ARENAS = config["cells"]["arenas"]
KS = config["cells"]["k"]


wildcard_constraints:
    arena="|".join(ARENAS_IN_USE),
    probe_arena="|".join(ARENAS_IN_USE),
    probe_set="|".join(config["probes"]) or "^$",
    method="|".join(METHODS),
    k=r"\d+",


def arena_file(wildcards):
    return str(arena_path(config, wildcards.arena))


def probe_file(wildcards):
    return str(probe_path(config, wildcards.probe_set))


def feature_threads(wildcards):
    """The CNN uses every thread given; the multimodal extractor is single-threaded."""
    return config["features"]["threads"] if wildcards.method == "cnn" else 1


def quality_files():
    return expand(
        f"{RESULTS}/{{arena}}/cells/{{method}}_k{{k}}.quality.json",
        arena=FIT_ARENAS,
        method=METHODS,
        k=KS,
    )


def simulation_targets():
    targets = expand(
        f"{RESULTS}/{{arena}}/observations.parquet", arena=config["arenas"]
    )
    targets += [
        f"{RESULTS}/{arena}/probes/{probe}.parquet"
        for arena, probe in probe_renders(config)
    ]
    targets += expand(f"{RESULTS}/figures/arenas/{{arena}}.png", arena=ARENAS_IN_USE)
    return targets


def cells_targets():
    targets = expand(
        f"{RESULTS}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet",
        arena=FIT_ARENAS,
        method=METHODS,
        k=KS,
    )
    targets += [
        f"{RESULTS}/tables/clustering_quality.csv",
        f"{RESULTS}/figures/clustering_quality.png",
    ]
    return targets


SPATIAL_FIGURE = config["spatial_encoding"]["figure"]
WALL_EXPERIMENTS = list(config["wall_experiments"])


def model_file(model, suffix):
    """A file of the model (arena, method, k), e.g. its cells or evaluation activations."""
    return f"{RESULTS}/{model['arena']}/{suffix.format(**model)}"


def wall_conditions(name):
    """Condition -> arena the probes are rendered in, for one wall experiment."""
    experiment = config["wall_experiments"][name]
    return {c: experiment[c] for c in ("before", "after") if c in experiment}


def wall_files(name):
    experiment = config["wall_experiments"][name]
    files = {}
    for condition, arena in wall_conditions(name).items():
        probe_set = experiment["probe_set"]
        files[f"{condition}_probes"] = f"{RESULTS}/{arena}/probes/{probe_set}.parquet"
        files[f"{condition}_activations"] = (
            f"{RESULTS}/{experiment['cells_arena']}/activations/"
            f"{experiment['method']}_k{experiment['k']}/probes/{arena}.{probe_set}.parquet"
        )
    return files


def wall_experiment_inputs(wildcards):
    return wall_files(wildcards.experiment)


def wall_figure_inputs(wildcards):
    inputs = {}
    for name in WALL_EXPERIMENTS:
        inputs.update({f"{name}.{key}": path for key, path in wall_files(name).items()})
        inputs[f"{name}.values"] = f"{RESULTS}/experiments/walls/{name}.values.parquet"
        for condition, arena in wall_conditions(name).items():
            inputs[f"{name}.{condition}_arena"] = str(arena_path(config, arena))
    return inputs


def experiment_targets():
    return [
        f"{RESULTS}/tables/spatial_encoding.csv",
        f"{RESULTS}/figures/spatial_grouping.png",
        f"{RESULTS}/tables/wall_tests.csv",
        f"{RESULTS}/figures/walls/probe_positions.png",
        f"{RESULTS}/figures/walls/walls_matrices.png",
        f"{RESULTS}/figures/walls/removal_matrices.png",
        f"{RESULTS}/figures/walls/boxplots.png",
        f"{RESULTS}/figures/activation_example.png",
        f"{RESULTS}/figures/pipeline.png",
    ] + expand(f"{RESULTS}/figures/arena_views/{{arena}}.png", arena=config["arenas"])


def report_targets():
    return [
        f"{RESULTS}/tables/paper_vs_run_table1.csv",
        f"{RESULTS}/tables/claims.csv",
        f"{RESULTS}/tables/run_info.csv",
    ]


CHANGE_EXPERIMENTS = [n for n, e in config["wall_experiments"].items() if "after" in e]


def analysis_models():
    return [
        {"arena": a, "method": m, "k": k}
        for a in FIT_ARENAS
        for m in METHODS
        for k in KS
    ]


def analysis_files(suffix):
    return [
        f"{RESULTS}/{m['arena']}/analysis/{m['method']}_k{m['k']}.{suffix}"
        for m in analysis_models()
    ]


def experiments_of_model(wildcards):
    """Wall experiments formed with this model, and the arena of their primary condition."""
    return {
        name: e.get("after", e["before"])
        for name, e in config["wall_experiments"].items()
        if (e["cells_arena"], e["method"], str(e["k"]))
        == (wildcards.arena, wildcards.method, wildcards.k)
    }


def analysis_inputs(wildcards):
    model = f"{RESULTS}/{wildcards.arena}"
    inputs = {
        "observations": f"{model}/observations.parquet",
        "features": f"{model}/features/{wildcards.method}.parquet",
        "cells": f"{model}/cells/{wildcards.method}_k{wildcards.k}.parquet",
        "groups": f"{model}/experiments/spatial_groups.parquet",
    }
    for name, arena in experiments_of_model(wildcards).items():
        probe_set = config["wall_experiments"][name]["probe_set"]
        inputs[f"{name}.probes"] = f"{RESULTS}/{arena}/probes/{probe_set}.parquet"
        inputs[f"{name}.features"] = (
            f"{RESULTS}/{arena}/probes/{probe_set}.{wildcards.method}.parquet"
        )
    return inputs


def analysis_targets():
    if not config["analysis"]["enabled"]:
        return []
    return [
        f"{RESULTS}/tables/place_fields.csv",
        f"{RESULTS}/figures/place_fields/gallery.png",
    ]


def all_targets():
    return (
        simulation_targets()
        + cells_targets()
        + experiment_targets()
        + report_targets()
        + analysis_targets()
    )
