"""Each workflow step as one call: the rule scripts unpack Snakemake objects and call these."""

from __future__ import annotations

import logging
from importlib.metadata import version

import pyarrow as pa

import vpce
from vpce.arena import load_arena
from vpce.config import camera_spec, exploration_spec, lidar_spec
from vpce.exploration import explore, observation_table, sample_start
from vpce.io import with_metadata
from vpce.observations import observation_schema, render_batches
from vpce.probes import check_probes_fit, load_probe_set, probe_table
from vpce.seeds import stream
from vpce.simulation import Simulator

log = logging.getLogger("vpce.pipeline")


def software_versions() -> dict:
    return {name: version(name) for name in ("numpy", "pyarrow", "pybullet", "opencv-python-headless")} | {
        "vpce": vpce.__version__
    }


def simulate_observations(arena_file: str, params: dict):
    """Explore the arena with the seeded policy; return the schema and a generator of rendered batches."""
    arena = load_arena(arena_file)
    camera, lidar, spec = camera_spec(params), lidar_spec(params), exploration_spec(params)
    simulator = Simulator(arena, camera, lidar)
    rng = stream(params["seed"], "exploration", arena.name)
    start = sample_start(arena.clearance, arena.perimeter.circumradius, spec.clearance, rng, spec.max_start_attempts)
    trace = explore(simulator.scan, start, spec, rng)
    poses = observation_table(
        trace.stops, params["exploration"]["formation_fraction"], stream(params["seed"], "split", arena.name)
    )
    log.info(
        "arena %s: %d iterations, %d feasible moves, %d observations",
        arena.name,
        spec.iterations,
        len(trace.stops),
        len(poses),
    )
    metadata = {
        "kind": "observations",
        "arena": arena.name,
        "arena_sha256": arena.sha256,
        "seed": params["seed"],
        "camera": params["camera"],
        "lidar": params["lidar"],
        "robot": params["robot"],
        "exploration": params["exploration"],
        "start": list(trace.start),
        "n_stops": len(trace.stops),
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema(), metadata)
    return schema, _closing(simulator, render_batches(simulator, poses, schema, params["batch_size"]))


def render_probe_observations(arena_file: str, probe_file: str, params: dict):
    """Render a probe set in an arena; return the schema and a generator of batches."""
    arena = load_arena(arena_file)
    probe_set = load_probe_set(probe_file)
    check_probes_fit(probe_set, arena, probe_file)
    poses = probe_table(probe_set)
    simulator = Simulator(arena, camera_spec(params), lidar_spec(params))
    metadata = {
        "kind": "probes",
        "arena": arena.name,
        "arena_sha256": arena.sha256,
        "probe_set": probe_set.name,
        "wall": {"name": probe_set.wall_name, "start": list(probe_set.wall_start), "end": list(probe_set.wall_end)},
        "camera": params["camera"],
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema([pa.field("side", pa.string())]), metadata)
    return schema, _closing(simulator, render_batches(simulator, poses, schema, params["batch_size"]))


def _closing(simulator: Simulator, batches):
    with simulator:
        yield from batches
