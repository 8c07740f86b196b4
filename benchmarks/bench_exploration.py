"""Benchmark: the exploration's wall time by the number of threads its LiDAR scans use.

Usage: .venv/bin/python benchmarks/bench_exploration.py [--config config/config.yaml]
       [--arenas open walls] [--threads 1 2] [--rounds 3] [--seed 1]

The simulate rule explores before its render workers start, so that phase has the job's
threads to itself; `Simulator(scan_threads=)` casts each scan's rays on them (pybullet's
`rayTestBatch`). For each arena, each round explores the seed's walk once per thread count,
in turn, so that a change in the host's speed falls on all of them alike. Prints each
round's seconds, the median per thread count (1 is the baseline) and whether every count
gave the same stops, bit for bit. LiDAR only: the camera is 8 x 8 and nothing is rendered.
"""

from __future__ import annotations

import argparse
import statistics
import time

import yaml

from vpce.config import arena_path
from vpce.steps.simulation import exploration_spec, lidar_spec
from vpce.world.arena import load_arena
from vpce.world.exploration import explore_arena
from vpce.world.simulation import CameraSpec, Simulator


def explore_seconds(arena, config: dict, seed: int, threads: int) -> tuple[float, bytes]:
    with Simulator(arena, CameraSpec(width=8, height=8), lidar_spec(config), scan_threads=threads) as simulator:
        started = time.perf_counter()
        _, trace, _ = explore_arena(arena, simulator.scan, exploration_spec(config), seed)
        return time.perf_counter() - started, trace.stops.tobytes()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--arenas", nargs="+", default=["open", "walls"])
    parser.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=None, help="the walk's seed (default: the config's first)")
    args = parser.parse_args()
    config = yaml.safe_load(open(args.config))
    seed = args.seed if args.seed is not None else config["seeds"][0]
    print(f"iterations {config['exploration']['iterations']}, {config['lidar']['beams']} beams, seed {seed}")
    for name in args.arenas:
        arena = load_arena(arena_path(config, name))
        seconds, walks = {threads: [] for threads in args.threads}, set()
        for _ in range(args.rounds):
            for threads in args.threads:
                elapsed, stops = explore_seconds(arena, config, seed, threads)
                seconds[threads].append(elapsed)
                walks.add(stops)
        for threads, values in seconds.items():
            rounds = ", ".join(f"{value:.2f}" for value in values)
            print(f"{name:<8} {threads} thread(s): {rounds} s (median {statistics.median(values):.2f})")
        print(f"{name:<8} the same stops at every thread count: {len(walks) == 1}")


if __name__ == "__main__":
    main()
