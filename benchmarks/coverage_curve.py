"""Coverage of the free space against exploration iterations, per arena and seed (LiDAR only).

Explores each arena with Algorithm 1 as the `simulate` rule does (same seed streams,
start and actuation noise), without rendering, and prints the reached share (free space
with a stop within one step) after every `--every` iterations, so that the default
`exploration.iterations` can be chosen from a measured curve.

    .venv/bin/python benchmarks/coverage_curve.py --configfile config/replicates.yaml
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
import yaml

from vpce.config import arena_path
from vpce.steps.simulation import exploration_spec, lidar_spec
from vpce.world.arena import load_arena
from vpce.world.exploration import explore_arena
from vpce.world.free_space import coverage
from vpce.world.simulation import CameraSpec, Simulator


def coverage_curve(config: dict, arenas: list[str], seeds: list[int], iterations: int, every: int) -> pd.DataFrame:
    spec = exploration_spec(config)
    spec = type(spec)(**{**spec.__dict__, "iterations": iterations})
    rows = []
    for name in arenas:
        arena = load_arena(arena_path(config, name))
        with Simulator(arena, CameraSpec(width=8, height=8), lidar_spec(config)) as simulator:
            for seed in seeds:
                space, trace, _ = explore_arena(arena, simulator.scan, spec, seed)
                reached_stops = np.cumsum(trace.feasible)
                for n in range(every, iterations + 1, every):
                    rows.append(
                        {
                            "arena": name,
                            "seed": seed,
                            "iterations": n,
                            "reached_share": coverage(space, trace.stops[: reached_stops[n - 1]], spec.step),
                        }
                    )
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configfile", default=None, help="config on top of config/config.yaml (its seeds are used)")
    parser.add_argument("--arenas", nargs="*", default=None, help="default: every arena of the config and its probes")
    parser.add_argument("--iterations", type=int, default=3000)
    parser.add_argument("--every", type=int, default=250)
    args = parser.parse_args()
    config = yaml.safe_load(open("config/config.yaml"))
    if args.configfile:
        config.update(yaml.safe_load(open(args.configfile)))
    arenas = args.arenas or list(
        dict.fromkeys([*config["arenas"], *(a for arenas in config["probes"].values() for a in arenas)])
    )
    curve = coverage_curve(config, arenas, config["seeds"], args.iterations, args.every)
    wide = curve.pivot_table(index=["arena", "iterations"], columns="seed", values="reached_share")
    wide["min"], wide["median"] = wide.min(axis=1), wide.median(axis=1)
    print(wide.round(3).to_string())


if __name__ == "__main__":
    main()
