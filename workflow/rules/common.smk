from vpce.config import arena_path, probe_path, probe_renders

RESULTS = "results"
LOGS = f"{RESULTS}/logs"
BENCHMARKS = f"{RESULTS}/benchmarks"
ARENAS_IN_USE = list(dict.fromkeys(config["arenas"] + [a for a, _ in probe_renders(config)]))


wildcard_constraints:
    arena="|".join(ARENAS_IN_USE),
    probe_set="|".join(config["probes"]) or "^$",


def arena_file(wildcards):
    return str(arena_path(config, wildcards.arena))


def probe_file(wildcards):
    return str(probe_path(config, wildcards.probe_set))


def simulation_targets():
    targets = expand(f"{RESULTS}/{{arena}}/observations.parquet", arena=config["arenas"])
    targets += [f"{RESULTS}/{arena}/probes/{probe}.parquet" for arena, probe in probe_renders(config)]
    targets += expand(f"{RESULTS}/figures/arenas/{{arena}}.png", arena=ARENAS_IN_USE)
    return targets


def all_targets():
    return simulation_targets()
