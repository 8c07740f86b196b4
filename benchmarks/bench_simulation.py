"""Benchmark: images/s of the simulate rule's code path against bare pybullet getCameraImage.

Usage: .venv/bin/python benchmarks/bench_simulation.py [--arena walls] [--config config/config.yaml]

Runs (1) bare `getCameraImage` at the configured resolution on the
arena's scene in this process, (2) the full simulate step (exploration, rendering, PNG encoding, Parquet)
at the configured (paper) scale, rendered by `--processes` worker processes, (3) with
more than one process, bare `getCameraImage` in that many processes at once: what two
renderers sharing this host reach, so that the ratio per process can be told apart from the
host's own loss, and (4) the rule's work per image besides the bare render, in this
process: what `Simulator.render` adds to the bare call (the light direction, the eye's
nudge off a wall face's plane, the watchdog, the conversions of its buffers), the two PNG
encodings, the exploration's
LiDAR scans (one a stop) and, with workers, a worker's start; and the ratio that work alone
allows. Prints the rates, the ratios per process (issue 14's target >= 0.95, against (1)),
the costs of (4) and the wall time of (2).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq
import pybullet
import yaml

from vpce.config import arena_path
from vpce.io import encode_depth_png, encode_rgb_png, write_parquet_batches
from vpce.steps.simulation import camera_spec, lidar_spec, simulated_observations
from vpce.world.arena import load_arena
from vpce.world.render_workers import RenderWorkers
from vpce.world.simulation import Simulator


def bare_render(sim: Simulator, x: float, y: float, theta: float) -> None:
    """getCameraImage alone on `sim`'s scene: no light direction, no eye nudged off a face
    plane, no watchdog, no conversion of its buffers (what `Simulator.render` adds)."""
    camera = sim.camera
    eye = [x, y, camera.mount_height]
    target = [x + math.cos(theta), y + math.sin(theta), camera.mount_height]
    view = pybullet.computeViewMatrix(eye, target, [0, 0, 1], physicsClientId=sim._client)
    pybullet.getCameraImage(
        camera.width,
        camera.height,
        viewMatrix=view,
        projectionMatrix=sim._projection,
        renderer=pybullet.ER_TINY_RENDERER,
        shadow=0,
        flags=pybullet.ER_NO_SEGMENTATION_MASK,
        physicsClientId=sim._client,
    )


def bare_camera_rate(arena, camera, lidar, poses) -> float:
    """getCameraImage alone, at the same poses the rule rendered (cost depends on the view)."""
    with Simulator(arena, camera, lidar) as sim:
        started = time.perf_counter()
        for x, y, theta in poses:
            bare_render(sim, x, y, theta)
        return len(poses) / (time.perf_counter() - started)


def rule_costs_per_image(arena, camera, lidar, poses, n_stops: int, n_images: int, processes: int) -> dict[str, float]:
    """Seconds per image of each part of the rule's work besides the bare render, in this
    process, at `poses` (the rule's first ones): what bounds the ratio to the bare renderer
    (`n_stops` scans for the walk's `n_images` images, and with more than one process a
    render worker's start, each worker's share of the walk)."""
    with Simulator(arena, camera, lidar) as sim:
        bare, render, images = 0.0, 0.0, []
        with sim.rendering():
            for x, y, theta in poses:  # alternating, so that the difference is what render adds
                started = time.perf_counter()
                bare_render(sim, x, y, theta)
                between = time.perf_counter()
                images.append(sim.render(x, y, theta))
                bare, render = bare + between - started, render + time.perf_counter() - between
        started = time.perf_counter()
        for rgb, _ in images:
            encode_rgb_png(rgb)
        rgb_png = time.perf_counter() - started
        started = time.perf_counter()
        for _, depth in images:
            encode_depth_png(depth)
        depth_png = time.perf_counter() - started
        started = time.perf_counter()
        for x, y, _ in poses:
            sim.scan(x, y)
        scan = (time.perf_counter() - started) / len(poses)
        world = (sim.arena, sim.camera, sim.lidar, sim.lighting)
    worker_start = 0.0
    if processes > 1:
        started = time.perf_counter()
        with RenderWorkers(world, 1) as workers:
            list(workers.render([poses[:1]]))
        worker_start = time.perf_counter() - started - render / len(poses)
    return {
        "bare": bare / len(poses),
        "render": render / len(poses),
        "rgb_png": rgb_png / len(poses),
        "depth_png": depth_png / len(poses),
        "scan": scan,
        "scan_per_image": scan * n_stops / n_images,
        "worker_start": worker_start,
        "worker_start_per_image": worker_start * processes / n_images,
    }


def _bare_rate_of_arena_file(arena_file, camera, lidar, poses) -> float:
    return bare_camera_rate(load_arena(arena_file), camera, lidar, poses)


def concurrent_bare_rates(arena_file, camera, lidar, poses, processes: int) -> list[float]:
    """Bare `getCameraImage` in `processes` fresh processes at once, each at the same poses."""
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        return pool.starmap(_bare_rate_of_arena_file, [(arena_file, camera, lidar, poses)] * processes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--arena", default="walls")
    parser.add_argument("--bare-images", type=int, default=500)
    parser.add_argument("--seed", type=int, default=None, help="the walk's seed (default: the config's first)")
    parser.add_argument("--processes", type=int, default=1, help="render worker processes (render.threads)")
    args = parser.parse_args()
    config = yaml.safe_load(Path(args.config).read_text())
    arena_file = arena_path(config, args.arena)
    arena = load_arena(arena_file)
    camera, lidar = camera_spec(config), lidar_spec(config)

    params = {key: config[key] for key in ("camera", "lidar", "robot", "exploration")}
    params["seed"] = config["seeds"][0] if args.seed is None else args.seed  # as the rule's seed wildcard
    params["batch_size"] = config["render"]["batch_size"]
    with tempfile.TemporaryDirectory() as tmp:
        output = Path(tmp) / "observations.parquet"
        started = time.perf_counter()
        schema, batches = simulated_observations(str(arena_file), params, processes=args.processes)
        write_parquet_batches(output, schema, batches)
        elapsed = time.perf_counter() - started
        n_images = pq.read_metadata(output).num_rows
        walk = pq.read_table(output, columns=["stop", "x", "y", "theta"]).to_pandas()
        poses = walk[["x", "y", "theta"]].to_numpy()[: args.bare_images]
        n_stops = walk["stop"].nunique()
        size_mb = output.stat().st_size / 1e6
    bare = bare_camera_rate(arena, camera, lidar, poses)
    shared = concurrent_bare_rates(arena_file, camera, lidar, poses, args.processes) if args.processes > 1 else []
    costs = rule_costs_per_image(arena, camera, lidar, poses, n_stops, n_images, args.processes)
    rule_rate = n_images / elapsed
    print(f"arena {args.arena}, {camera.width}x{camera.height}, iterations {config['exploration']['iterations']}")
    print(f"bare getCameraImage      : {bare:8.1f} img/s ({len(poses)} of the same poses)")
    per_process = rule_rate / args.processes
    print(f"simulate rule code path  : {rule_rate:8.1f} img/s ({n_images} images in {elapsed:.1f} s, {size_mb:.1f} MB)")
    print(f"worker processes         : {args.processes:8d} ({per_process:.1f} img/s each)")
    print(f"ratio per process / bare : {per_process / bare:8.2f} (issue 14's target >= 0.95)")
    if shared:
        rates = ", ".join(f"{rate:.1f}" for rate in shared)
        mean = sum(shared) / len(shared)
        label = f"bare, {args.processes} at once"
        print(f"{label:<25}: {rates} img/s ({mean / bare:.2f} of one alone)")
        print(f"ratio per process / those: {per_process / mean:8.2f}")
    ms = {part: 1e3 * seconds for part, seconds in costs.items()}
    conversions = ms["render"] - ms["bare"]
    print(
        f"per image, this process  : Simulator.render {ms['render']:.2f} ms (bare {ms['bare']:.2f} beside it: "
        f"what it adds {conversions:.2f}), RGB PNG {ms['rgb_png']:.2f}, depth PNG {ms['depth_png']:.2f}, "
        f"LiDAR {ms['scan_per_image']:.2f} ({ms['scan']:.2f} a scan, {n_stops} stops)"
    )
    if args.processes > 1:
        start, share = costs["worker_start"], ms["worker_start_per_image"]
        print(f"render worker start      : {start:8.2f} s ({share:.2f} ms of each worker's images)")
    additions = conversions + ms["rgb_png"] + ms["depth_png"] + ms["scan_per_image"] + ms["worker_start_per_image"]
    print(f"ratio this work allows   : {ms['bare'] / (ms['bare'] + additions):8.2f} (bare / (bare + the above))")
    print(f"paper-scale wall time    : {elapsed:8.1f} s (target <= 180 s per arena)")


if __name__ == "__main__":
    main()
