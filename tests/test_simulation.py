"""The pybullet world: LiDAR ranges, wall blocking, and camera images that show the scene."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from vpce.world.arena import load_arena
from vpce.world.exploration import ExplorationSpec, move_is_feasible
from vpce.world.simulation import CameraSpec, LidarSpec, Simulator


@pytest.fixture(scope="module")
def walls(repo):
    return load_arena(repo / "resources/arenas/walls.yaml")


@pytest.fixture(scope="module")
def open_arena(repo):
    return load_arena(repo / "resources/arenas/open.yaml")


def test_lidar_reads_wall_distance(walls):
    with Simulator(walls, CameraSpec(width=32, height=32), LidarSpec()) as sim:
        ranges = sim.scan(0.0, -0.9)
    # Beam 270 points along -y, at wall1's north face (y = -1.35 + 0.025).
    assert ranges[270] == pytest.approx(0.425, abs=0.01)


def test_lidar_reads_landmark_distance(open_arena):
    red = next(lm for lm in open_arena.landmarks if lm.name == "red")
    with Simulator(open_arena, CameraSpec(width=32, height=32), LidarSpec(beams=16)) as sim:
        ranges = sim.scan(0.0, 0.0)
    # Beam 0 of 16 points along +x, straight at the red cylinder's centre.
    assert ranges[0] == pytest.approx(math.hypot(*red.position) - red.radius, abs=0.01)


def test_lidar_ranges_are_the_same_on_any_number_of_threads(walls):
    """The simulate rule casts its exploration's rays on its job's threads: every range must
    be the one a single thread gives, bit for bit, or the walk would depend on the host."""
    positions = np.random.default_rng(0).uniform(-2.0, 2.0, size=(40, 2))
    scans = {}
    for threads in (1, 2, 3):
        with Simulator(walls, CameraSpec(width=8, height=8), LidarSpec(), scan_threads=threads) as sim:
            scans[threads] = np.array([sim.scan(x, y) for x, y in positions])
    assert (scans[1] < LidarSpec().max_range).any()
    np.testing.assert_array_equal(scans[2], scans[1])
    np.testing.assert_array_equal(scans[3], scans[1])
    with pytest.raises(ValueError, match="scan_threads must be at least 1, not 0"):
        Simulator(walls, CameraSpec(width=8, height=8), LidarSpec(), scan_threads=0)


def test_wall_between_two_points_blocks_the_move(walls, open_arena):
    spec = ExplorationSpec()
    south = 6  # heading 3 pi / 2
    with Simulator(walls, CameraSpec(width=32, height=32), LidarSpec()) as sim:
        assert not move_is_feasible(sim.scan(0.0, -1.0), south, spec)
        assert move_is_feasible(sim.scan(0.0, -0.9), 0, spec)  # east, open space
    with Simulator(open_arena, CameraSpec(width=32, height=32), LidarSpec()) as sim:
        assert move_is_feasible(sim.scan(0.0, -1.0), south, spec)
    assert walls.move_crosses_wall((0.0, -1.1), (0.0, -1.4))


def test_camera_sees_landmark_colour_and_depth(open_arena):
    red = next(lm for lm in open_arena.landmarks if lm.name == "red")
    bearing = math.atan2(red.position[1], red.position[0])
    distance = 0.6  # camera to cylinder axis
    x = red.position[0] - distance * math.cos(bearing)
    y = red.position[1] - distance * math.sin(bearing)
    camera = CameraSpec(width=96, height=96)
    with Simulator(open_arena, camera, LidarSpec()) as sim:
        rgb, depth = sim.render(x, y, bearing)
    centre = rgb[48, 48].astype(int)
    assert centre[0] > 120 and centre[1] < 60 and centre[2] < 60, centre
    assert depth[48, 48] == pytest.approx(distance - red.radius, rel=0.02)


def test_camera_away_from_landmark_does_not_see_red(open_arena):
    with Simulator(open_arena, CameraSpec(width=96, height=96), LidarSpec()) as sim:
        rgb, _ = sim.render(0.0, 0.0, math.radians(22.5 + 180))  # facing the purple-ish side, away from red
    centre = rgb[48, 48].astype(int)
    assert not (centre[0] > 120 and centre[1] < 60 and centre[2] < 60)


def test_rendering_is_deterministic(walls):
    camera = CameraSpec(width=48, height=48)
    with Simulator(walls, camera, LidarSpec()) as first, Simulator(walls, camera, LidarSpec()) as second:
        a = first.render(0.3, 0.9, 1.0)
        b = second.render(0.3, 0.9, 1.0)
        c = first.render(0.3, 0.9, 1.0)
    for x, y in ((a, b), (a, c)):
        np.testing.assert_array_equal(x[0], y[0])
        np.testing.assert_array_equal(x[1], y[1])


def test_horizontal_field_of_view():
    assert CameraSpec(width=224, height=224, hfov_deg=45).vfov_deg == pytest.approx(45)
    assert CameraSpec(width=200, height=100, hfov_deg=90).vfov_deg == pytest.approx(2 * math.degrees(math.atan(0.5)))


def test_a_render_that_never_returns_ends_the_process_with_a_traceback(repo, tmp_path):
    """pybullet's TinyRenderer loops for ever on this pose (the eye in the plane of a
    diagonal wall's end), unless the eye is moved off it; the watchdog must turn such a
    render into a failed job, not a hung one."""
    script = tmp_path / "hang.py"
    script.write_text(
        "import math\n"
        "import vpce.world.simulation as simulation\n"
        "from vpce.world.arena import load_arena\n"
        "simulation.RENDER_TIMEOUT_S = 2.0\n"
        "simulation.FACE_PLANE_TOLERANCE_M = -1.0  # no eye is moved off a face's plane\n"
        f"arena = load_arena({str(repo / 'resources/arenas/walls.yaml')!r})\n"
        "with simulation.Simulator(arena, simulation.CameraSpec(), simulation.LidarSpec()) as sim:\n"
        "    sim.render(0.0, -1.0, 3 * math.pi / 4)\n"
        "print('rendered')\n"
    )
    result = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert "rendered" not in result.stdout, "pybullet no longer hangs here: keep the watchdog, drop this pose"
    assert result.returncode != 0 and "Timeout" in result.stderr and "in render" in result.stderr


def test_a_camera_in_the_plane_of_a_wall_face_renders_from_just_off_it(repo, tmp_path):
    """The poses that hang the renderer (the eye in the plane of the walled arena's diagonal
    end, y - x = -1) render once the eye is moved off it: the probe grid's (0.2, -0.8) at
    320 px and at a 30 degree field of view, and (0, -1) at 224 px, also from 20 nm off the
    plane, where pybullet hangs too. In a subprocess, because a hang ends the process."""
    script = tmp_path / "in_plane.py"
    script.write_text(
        "import math\n"
        "import vpce.world.simulation as simulation\n"
        "from vpce.world.arena import load_arena\n"
        "simulation.RENDER_TIMEOUT_S = 20.0\n"
        f"arena = load_arena({str(repo / 'resources/arenas/walls.yaml')!r})\n"
        "off = 2e-8 / math.sqrt(2)\n"
        "for camera, x, y in [(simulation.CameraSpec(width=320, height=320), 0.2, -0.8),\n"
        "                     (simulation.CameraSpec(width=320, height=320), 0.2 - off, -0.8 + off),\n"
        "                     (simulation.CameraSpec(hfov_deg=30.0), 0.2, -0.8),\n"
        "                     (simulation.CameraSpec(), 0.0, -1.0)]:\n"
        "    with simulation.Simulator(arena, camera, simulation.LidarSpec()) as sim:\n"
        "        assert len(sim._face_planes_holding(x, y)) >= 1, (x, y)\n"
        "        sim.render(x, y, 3 * math.pi / 4)\n"
        "print('rendered')\n"
    )
    result = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "rendered" in result.stdout, result.stderr[-2000:]


def test_from_just_off_a_wall_face_plane_the_image_changes_only_along_the_edge_it_held(walls, monkeypatch):
    """At 224 px (-0.2, -0.8) looking along 3 pi / 4 (in the plane of a diagonal wall's end)
    renders without hanging; the near wall's edge lies on the optical axis, in the middle
    column, and the moved eye's image differs from it in that column and a few pixels more."""
    import vpce.world.simulation as simulation

    with Simulator(walls, CameraSpec(), LidarSpec()) as sim:
        moved, _ = sim.render(-0.2, -0.8, 3 * math.pi / 4)
        monkeypatch.setattr(simulation, "FACE_PLANE_TOLERANCE_M", -1.0)
        unmoved, _ = sim.render(-0.2, -0.8, 3 * math.pi / 4)
    changed = (moved != unmoved).any(axis=2)
    assert changed[:, 112].sum() > 200 and 0 < changed.sum() - changed[:, 112].sum() < 30


def test_every_upright_face_of_a_wall_has_its_plane(walls):
    """Each wall box as pybullet holds it (its pose and half extents): its 4 upright edges
    lie in 2 of its face planes each, its centre in none."""
    import pybullet

    from vpce.world.simulation import wall_face_planes

    every = walls.all_walls()
    normals, offsets = wall_face_planes(every)
    assert normals.shape == (4 * len(every), 2) and np.allclose(np.linalg.norm(normals, axis=1), 1)
    with Simulator(walls, CameraSpec(width=8, height=8), LidarSpec()) as sim:
        for body, wall in enumerate(every):  # the walls are the first bodies, in this order
            centre, orientation = pybullet.getBasePositionAndOrientation(body, physicsClientId=sim._client)
            half = np.asarray(pybullet.getVisualShapeData(body, physicsClientId=sim._client)[0][3]) / 2
            rotation = np.asarray(pybullet.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:2, :2]
            own = slice(4 * body, 4 * body + 4)
            for sx, sy in [(1, 1), (1, -1), (-1, 1), (-1, -1)]:
                corner = np.asarray(centre[:2]) + rotation @ (half[:2] * [sx, sy])
                on = np.abs(normals[own] @ corner - offsets[own]) < 1e-9
                assert on.sum() == 2, (wall.name, corner)
            assert not (np.abs(normals[own] @ np.asarray(centre[:2]) - offsets[own]) < 1e-9).any(), wall.name


def test_renders_on_their_own_and_in_runs_are_watched_and_nothing_else_is(repo, tmp_path):
    """With a 1.5 s timeout: a run of renders longer than the timeout lives (re-armed), as
    do renders on their own and the caller's 1.8 s between runs (disarmed); a render that
    hangs inside a run ends the process. In a subprocess, because the watchdog ends it."""
    script = tmp_path / "watched.py"
    script.write_text(
        "import math, time\n"
        "import vpce.world.simulation as simulation\n"
        "from vpce.world.arena import load_arena\n"
        "simulation.RENDER_TIMEOUT_S = 1.5\n"
        "simulation.FACE_PLANE_TOLERANCE_M = -1.0\n"
        f"arena = load_arena({str(repo / 'resources/arenas/walls.yaml')!r})\n"
        "with simulation.Simulator(arena, simulation.CameraSpec(), simulation.LidarSpec()) as sim:\n"
        "    started = time.monotonic()\n"
        "    with sim.rendering():\n"
        "        while time.monotonic() - started < 2.0:\n"
        "            sim.render(0.3, 0.9, 1.0)\n"
        "    time.sleep(1.8)\n"
        "    sim.render(0.3, 0.9, 1.0)\n"
        "    time.sleep(1.8)\n"
        "    print('lived', flush=True)\n"
        "    with sim.rendering():\n"
        "        sim.render(0.3, 0.9, 1.0)\n"
        "        sim.render(0.0, -1.0, 3 * math.pi / 4)\n"
        "print('rendered')\n"
    )
    result = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert "lived" in result.stdout and "rendered" not in result.stdout, (result.stdout, result.stderr[-2000:])
    assert result.returncode != 0 and "Timeout" in result.stderr and "in render" in result.stderr


def walk_poses(n: int, seed: int = 3):
    """`n` poses of a made-up walk in the walled arena's south corridor, 8 headings a stop."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    return pd.DataFrame(
        {
            "obs_id": np.arange(n),
            "stop": np.arange(n) // 8,
            "x": rng.uniform(-1.2, 1.2, n),
            "y": rng.uniform(-1.2, -0.9, n),
            "theta": (np.arange(n) % 8) * np.pi / 4,
            "heading": np.arange(n) % 8,
            "split": "formation",
        }
    )


def render_workers_alive() -> int:
    """This process's render worker children still running (from /proc)."""
    import os
    from pathlib import Path

    alive = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            command = (stat.parent / "cmdline").read_bytes()
        except OSError:
            continue
        alive += int(fields[1]) == os.getpid() and fields[0] != "Z" and b"render_workers" in command
    return alive


def test_worker_processes_render_the_same_images_and_report_a_worker_failure(walls):
    """`render_batches` with 2 worker processes yields the batches one process renders, byte
    for byte and in order; an error inside a worker (at 128 px, where an answer overfills a
    pipe) stops the run with the worker's traceback and leaves no worker behind."""
    from vpce.world.observations import observation_schema, render_batches

    poses, schema = walk_poses(44), observation_schema()  # 6 batches of 8, the last one short
    with Simulator(walls, CameraSpec(width=32, height=32), LidarSpec()) as sim:
        alone = list(render_batches(sim, poses, schema, batch_size=8))
        parallel = list(render_batches(sim, poses, schema, batch_size=8, processes=2))
    assert [len(batch) for batch in parallel] == [8, 8, 8, 8, 8, 4]
    assert all(a.equals(b) for a, b in zip(alone, parallel, strict=True))
    unreadable = poses.astype({"x": object})
    unreadable.loc[9, "x"] = "east"  # batch 1, worker 1
    with Simulator(walls, CameraSpec(width=128, height=128), LidarSpec()) as sim:
        with pytest.raises(RuntimeError, match="(?s)render worker 1 failed on batch 1.*could not convert string"):
            list(render_batches(sim, unreadable, schema, batch_size=8, processes=2))
    assert render_workers_alive() == 0


def test_a_run_of_render_workers_ended_early_or_fed_large_batches_neither_hangs_nor_leaves_workers(walls):
    """A consumer that stops after the first batch (at 128 px, with answers waiting in full
    pipes) ends the workers at once; batches whose requests overfill a pipe (3,000 poses)
    render without a deadlock. An alarm fails the test instead of a hang."""
    import signal
    import time

    from vpce.world.observations import observation_schema, render_batches

    def hung(*_):
        raise TimeoutError("the render workers hung")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(120)
    try:
        with Simulator(walls, CameraSpec(width=128, height=128), LidarSpec()) as sim:
            batches = render_batches(sim, walk_poses(96), observation_schema(), batch_size=8, processes=2)
            next(batches)
            started = time.monotonic()
            batches.close()
            assert time.monotonic() - started < 5 and render_workers_alive() == 0
        with Simulator(walls, CameraSpec(width=8, height=8), LidarSpec()) as sim:
            large = list(render_batches(sim, walk_poses(9000), observation_schema(), batch_size=3000, processes=2))
        assert [len(batch) for batch in large] == [3000, 3000, 3000] and render_workers_alive() == 0
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def test_a_textured_floor_leaves_no_temporary_folder_behind_even_while_the_world_is_open(
    open_arena, tmp_path, monkeypatch
):
    """The floor texture's file is read by pybullet as it loads, and its folder removed at
    once: a process that ends without cleaning up (a watchdog's exit, SIGKILL) leaves none."""
    import tempfile

    assert open_arena.floor.texture is not None
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with Simulator(open_arena, CameraSpec(width=16, height=16), LidarSpec(beams=16)) as sim:
        rgb, _ = sim.render(0.0, 0.0, 0.0)
        assert not list(tmp_path.iterdir())
    assert rgb.std() > 0


def test_the_simulation_benchmark_measures_each_part_of_the_rules_work_per_image(repo, walls):
    """benchmarks/bench_simulation.py's breakdown: every part is measured (none is a
    constant), the LiDAR is its scans spread over the walk's images, and a render worker's
    start counts only where workers render."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_simulation", repo / "benchmarks/bench_simulation.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    poses = np.array([[0.0, 0.0, 0.0], [0.5, 0.3, 1.0], [-0.4, 0.6, 2.5]])
    camera, lidar = CameraSpec(width=32, height=32), LidarSpec(beams=36)
    alone = bench.rule_costs_per_image(walls, camera, lidar, poses, n_stops=2, n_images=16, processes=1)
    assert all(alone[part] > 0 for part in ("bare", "render", "rgb_png", "depth_png", "scan")), alone
    assert alone["scan_per_image"] == pytest.approx(alone["scan"] * 2 / 16)
    assert alone["worker_start"] == alone["worker_start_per_image"] == 0.0
    workers = bench.rule_costs_per_image(walls, camera, lidar, poses, n_stops=2, n_images=16, processes=2)
    assert workers["worker_start"] > 0
    assert workers["worker_start_per_image"] == pytest.approx(workers["worker_start"] * 2 / 16)
