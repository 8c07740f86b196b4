from vpce.config import arena_path, probe_path, probe_renders
from vpce.seeds import integer_seed

RESULTS = "results"
LOGS = f"{RESULTS}/logs"
BENCHMARKS = f"{RESULTS}/benchmarks"
ARENAS_IN_USE = list(dict.fromkeys(config["arenas"] + [a for a, _ in probe_renders(config)]))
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
    targets = expand(f"{RESULTS}/{{arena}}/observations.parquet", arena=config["arenas"])
    targets += [f"{RESULTS}/{arena}/probes/{probe}.parquet" for arena, probe in probe_renders(config)]
    targets += expand(f"{RESULTS}/figures/arenas/{{arena}}.png", arena=ARENAS_IN_USE)
    return targets


def cells_targets():
    targets = expand(
        f"{RESULTS}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet",
        arena=FIT_ARENAS,
        method=METHODS,
        k=KS,
    )
    targets += [f"{RESULTS}/tables/clustering_quality.csv", f"{RESULTS}/figures/clustering_quality.png"]
    return targets


def all_targets():
    return simulation_targets() + cells_targets()
