"""Steps of `rules/simulation.smk`: explore and render arenas, render probe sets, and the
figures and table of the world (arena drawings, arena views, coverage)."""

from __future__ import annotations

import logging
from importlib.metadata import version

import pandas as pd
import pyarrow as pa

import vpce
from vpce.io import read_metadata, with_metadata, write_csv, write_parquet_batches
from vpce.seeds import stream
from vpce.steps.files import images_of, read_poses, stop_positions
from vpce.world.arena import load_arena, optional_arena
from vpce.world.exploration import ExplorationSpec, explore_arena, observation_table
from vpce.world.free_space import free_space, reached
from vpce.world.observations import observation_schema, render_batches
from vpce.world.probes import check_probes_fit, load_probe_set, probe_table
from vpce.world.simulation import CameraSpec, LidarSpec, Simulator

log = logging.getLogger("vpce.steps.simulation")

COVERAGE_COLUMNS = [
    "arena",
    "free_area_m2",
    "n_free_components",
    "reached_share",
    "n_stops",
    "n_distinct_stops",
    "distinct_pose_share",
    "feasible_iterations",
    "infeasible_iterations",
]


def camera_spec(config: dict) -> CameraSpec:
    return CameraSpec(**config["camera"])


def lidar_spec(config: dict) -> LidarSpec:
    return LidarSpec(**config["lidar"])


def exploration_spec(config: dict) -> ExplorationSpec:
    section = config["exploration"]
    return ExplorationSpec(
        iterations=section["iterations"],
        step=section["step"],
        clearance=config["robot"]["collision_radius"],
        sector_half_width_deg=section["sector_half_width_deg"],
        bias_weights=tuple(section["bias_weights"]),
        step_noise_m=section["actuation_noise"]["step_m"],
        heading_noise_deg=section["actuation_noise"]["heading_deg"],
    )


def software_versions() -> dict:
    return {name: version(name) for name in ("numpy", "pyarrow", "pybullet", "opencv-python-headless")} | {
        "vpce": vpce.__version__
    }


def simulated_observations(arena_file: str, params: dict, walk: str = "fitted", processes: int = 1):
    """Explore the arena with the seeded policy; return the schema and a generator of rendered
    batches (rendered by `processes` worker processes when more than one; the exploration
    before them casts its LiDAR rays on as many threads).

    The `held_out` walk (an independent exploration, for decoding) has no formation split:
    every row's split is `held_out`.
    """
    arena = load_arena(arena_file)
    camera, lidar, spec = camera_spec(params), lidar_spec(params), exploration_spec(params)
    simulator = Simulator(arena, camera, lidar, scan_threads=processes)
    _, trace, summary = explore_arena(arena, simulator.scan, spec, params["seed"], walk)
    poses = observation_table(
        trace.stops, params["exploration"]["formation_fraction"], stream(params["seed"], "split", arena.name)
    )
    if walk == "held_out":
        poses["split"] = "held_out"
    log.info("arena %s: %d iterations, %d observations, %s", arena.name, spec.iterations, len(poses), summary)
    metadata = {
        "kind": "observations",
        "walk": walk,
        "arena": arena.name,
        "arena_sha256": arena.sha256,
        "seed": params["seed"],
        "camera": params["camera"],
        "lidar": params["lidar"],
        "robot": params["robot"],
        "exploration": params["exploration"],
        "start": list(trace.start),
        "coverage": summary,
        "n_stops": len(trace.stops),
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema(), metadata)
    batches = render_batches(simulator, poses, schema, params["batch_size"], processes)
    return schema, _closing(simulator, batches)


def simulate(arena_file: str, params: dict, output: str, walk: str = "fitted", processes: int = 1) -> None:
    write_parquet_batches(output, *simulated_observations(arena_file, params, walk, processes))


def probe_observations(arena_file: str, probe_file: str, params: dict):
    """Render a probe set in an arena; return the schema and a generator of batches."""
    arena = load_arena(arena_file)
    probe_set = load_probe_set(probe_file)
    check_probes_fit(probe_set, arena, params["robot"]["collision_radius"], probe_file)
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


def render_probes(arena_file: str, probe_file: str, params: dict, output: str) -> None:
    write_parquet_batches(output, *probe_observations(arena_file, probe_file, params))


def render_probe_sets(renders: list[tuple[str, str, str]], params: dict) -> None:
    """Each (arena file, probe file, output) in turn: all probe renders in one job, as each
    takes about a job's start-up."""
    for arena_file, probe_file, output in renders:
        render_probes(arena_file, probe_file, params, output)


def _closing(simulator: Simulator, batches):
    with simulator:
        yield from batches


def draw_arenas(drawings: list[tuple[str, str]]) -> None:
    """Each (arena file, output) in turn: every arena drawing in one job, as each takes
    about a job's start-up."""
    from vpce.figures import arena_figure, save_figure

    for arena_file, output in drawings:
        save_figure(arena_figure(load_arena(arena_file)), output)


def arena_views(arena_file: str | None, observations_file: str, output: str) -> None:
    """The arena from above with the stops in order, and the images of the middle stop
    (its first 8, by heading)."""
    from vpce.figures import arena_view_figure, save_figure

    poses = read_poses(observations_file, ["obs_id", "stop", "x", "y", "theta", "heading"])
    middle = poses[poses["stop"] == poses["stop"].max() // 2].sort_values(["heading", "obs_id"]).head(8)
    images = images_of(observations_file, middle["obs_id"])
    figure = arena_view_figure(
        read_metadata(observations_file)["arena"],
        optional_arena(arena_file),
        stop_positions(observations_file),
        images,
        middle[["heading", "theta"]],
        middle[["x", "y"]].iloc[0].to_numpy(),
    )
    save_figure(figure, output)


def coverage_table(observation_files: list[str]) -> pd.DataFrame:
    """One row per explored arena: its free area and how much of it the exploration reached."""
    rows = [{"arena": read_metadata(path)["arena"], **read_metadata(path)["coverage"]} for path in observation_files]
    return pd.DataFrame(rows, columns=COVERAGE_COLUMNS).sort_values("arena").reset_index(drop=True)


def coverage_panels(arena_files: list[str | None], observation_files: list[str]):
    """Per source: its name, arena, free space, the reached cells and the stops (arena and
    space None for a recording without an arena file)."""
    panels = []
    for arena_file, observations_file in zip(arena_files, observation_files, strict=True):
        meta = read_metadata(observations_file)
        stops = stop_positions(observations_file)
        arena = optional_arena(arena_file)
        if arena is None:
            panels.append((meta["arena"], None, None, None, stops, meta["coverage"]))
            continue
        if arena.sha256 != meta["arena_sha256"]:
            raise ValueError(f"{observations_file} was not made with the arena file {arena_file}")
        space = free_space(arena, meta["robot"]["collision_radius"])
        reached_mask = reached(space, stops, meta["exploration"]["step"])
        panels.append((meta["arena"], arena, space, reached_mask, stops, meta["coverage"]))
    return panels


def coverage(
    arena_files: list[str | None], observation_files: list[str], table_output: str, figure_output: str
) -> None:
    from vpce.figures import coverage_figure, save_figure

    write_csv(table_output, coverage_table(observation_files))
    save_figure(coverage_figure(coverage_panels(arena_files, observation_files)), figure_output)
