"""Algorithm 1: the biased policy, LiDAR feasibility, invariants of a run, split and determinism."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from vpce.io import read_metadata, write_parquet_batches
from vpce.seeds import stream
from vpce.steps.simulation import simulated_observations
from vpce.world.arena import load_arena
from vpce.world.exploration import (
    HEADING_ANGLES,
    ExplorationSpec,
    action_probabilities,
    explore,
    move_is_feasible,
    observation_table,
)
from vpce.world.free_space import free_space, start_position
from vpce.world.simulation import CameraSpec, LidarSpec, Simulator

WEIGHTS = (3.0, 2.0, 1.0, 0.0, 0.0)


def test_bias_towards_previous_action():
    p = action_probabilities(2, set(), WEIGHTS)
    assert p.sum() == pytest.approx(1.0)
    assert p.argmax() == 2
    assert p[1] == pytest.approx(p[3]) and p[0] == pytest.approx(p[4])
    assert p[2] > p[3] > p[4] > 0 and p[5] == pytest.approx(p[6]) == pytest.approx(p[7])
    expected = np.exp([1, 2, 3, 2, 1, 0, 0, 0]) / np.exp([1, 2, 3, 2, 1, 0, 0, 0]).sum()
    np.testing.assert_allclose(p, expected)


def test_infeasible_actions_get_probability_zero():
    p = action_probabilities(2, {2, 3}, WEIGHTS)
    assert p[2] == 0 and p[3] == 0
    assert p.sum() == pytest.approx(1.0)
    assert action_probabilities(0, set(range(8)), WEIGHTS).sum() == 0


@pytest.fixture(scope="module")
def walled_run(repo):
    arena = load_arena(repo / "resources/arenas/walls.yaml")
    spec = ExplorationSpec(iterations=300)
    rng = np.random.default_rng(3)
    with Simulator(arena, CameraSpec(width=32, height=32), LidarSpec()) as sim:
        start = start_position(arena, free_space(arena, spec.clearance), rng)
        trace = explore(sim.scan, start, spec, rng)
    return arena, spec, trace


@pytest.fixture(scope="module")
def noisy_run(repo):
    arena = load_arena(repo / "resources/arenas/walls.yaml")
    spec = ExplorationSpec(iterations=400, step_noise_m=0.02, heading_noise_deg=4.0)
    rng = np.random.default_rng(5)
    with Simulator(arena, CameraSpec(width=32, height=32), LidarSpec()) as sim:
        start = start_position(arena, free_space(arena, spec.clearance), rng)
        trace = explore(sim.scan, start, spec, rng)
    return arena, spec, trace


def test_actuation_noise_moves_the_pose_within_its_spread(noisy_run):
    arena, spec, trace = noisy_run
    path = np.vstack([trace.start, trace.stops])
    moves = np.diff(path, axis=0)
    length = np.linalg.norm(moves, axis=1)
    heading_error = np.degrees(
        np.angle(np.exp(1j * (np.arctan2(moves[:, 1], moves[:, 0]) - HEADING_ANGLES[trace.actions])))
    )
    assert abs(length.mean() - spec.step) < 0.005 and 0.01 < length.std() < 0.03
    assert abs(heading_error.mean()) < 1.0 and 2.0 < heading_error.std() < 6.0
    assert len(np.unique(trace.stops.round(6), axis=0)) == len(trace.stops), "no pose is revisited exactly"


def test_realised_stops_keep_the_clearance_they_were_checked_for(noisy_run):
    arena, spec, trace = noisy_run
    assert len(trace.stops) > 100
    assert arena.clearance_at(trace.stops).min() >= spec.clearance
    path = np.vstack([trace.start, trace.stops])
    assert not any(arena.move_crosses_wall(a, b) for a, b in zip(path[:-1], path[1:]))


def test_without_noise_poses_repeat_exactly(walled_run):
    _, _, trace = walled_run
    assert len(np.unique(trace.stops.round(6), axis=0)) < len(trace.stops)


def test_a_stop_beside_an_obstacle_can_move_away_from_it():
    """The path test ignores returns behind the robot: backing away from a close wall is allowed."""
    spec = ExplorationSpec()
    angles = 2 * np.pi * np.arange(360) / 360
    ranges = np.full(360, 10.0)
    ranges[np.abs(np.angle(np.exp(1j * (angles - np.pi)))) < np.radians(60)] = (
        spec.clearance + 0.001
    )  # wall behind (-x)
    assert move_is_feasible(ranges, 0, spec)  # straight away from it
    assert not move_is_feasible(ranges, 4, spec)  # into it


def test_every_stop_inside_with_clearance(walled_run):
    arena, spec, trace = walled_run
    assert len(trace.stops) > 50
    for x, y in trace.stops:
        assert arena.contains(x, y)
        assert arena.clearance(x, y) >= spec.clearance - 1e-6, (x, y, arena.clearance(x, y))


def test_consecutive_stops_one_step_along_a_heading(walled_run):
    _, spec, trace = walled_run
    path = np.vstack([trace.start, trace.stops])
    moves = np.diff(path, axis=0)
    np.testing.assert_allclose(np.linalg.norm(moves, axis=1), spec.step, atol=1e-9)
    expected = spec.step * np.column_stack(
        [np.cos(HEADING_ANGLES[trace.actions]), np.sin(HEADING_ANGLES[trace.actions])]
    )
    np.testing.assert_allclose(moves, expected, atol=1e-9)


def test_no_move_crosses_a_wall(walled_run):
    arena, _, trace = walled_run
    path = np.vstack([trace.start, trace.stops])
    assert not any(arena.move_crosses_wall(a, b) for a, b in zip(path[:-1], path[1:]))


def test_infeasible_choice_uses_up_its_iteration(walled_run):
    _, spec, trace = walled_run
    assert len(trace.chosen) == spec.iterations
    assert trace.feasible.sum() == len(trace.stops)
    assert (~trace.feasible).sum() > 0, "the walled arena must reject some moves"
    # Between two moves, an action found infeasible is never drawn again.
    rejected: set[int] = set()
    for action, feasible in zip(trace.chosen, trace.feasible):
        if feasible:
            rejected = set()
        else:
            assert action not in rejected
            rejected.add(int(action))


def test_eight_images_per_stop_and_split(walled_run):
    _, _, trace = walled_run
    table = observation_table(trace.stops, 0.8, np.random.default_rng(0))
    assert len(table) == 8 * len(trace.stops)
    assert (table.groupby("stop")["heading"].apply(sorted) == pd.Series([list(range(8))] * len(trace.stops))).all()
    n_formation = (table["split"] == "formation").sum()
    assert abs(n_formation - 0.8 * len(table)) <= 1
    assert set(table["split"]) == {"formation", "evaluation"}
    assert table["obs_id"].is_unique


def test_split_is_shuffled_not_a_prefix():
    table = observation_table(np.zeros((50, 2)), 0.8, np.random.default_rng(0))
    assert (table["split"].iloc[-80:] == "formation").any()


def _params(seed):
    return {
        "seed": seed,
        "camera": {"width": 32, "height": 32, "hfov_deg": 45.0, "mount_height": 0.15, "near": 0.02, "far": 15.0},
        "lidar": {"beams": 360, "min_range": 0.05, "max_range": 12.0, "mount_height": 0.2},
        "robot": {"collision_radius": 0.25},
        "exploration": {
            "iterations": 25,
            "step": 0.3,
            "sector_half_width_deg": 22.5,
            "bias_weights": list(WEIGHTS),
            "formation_fraction": 0.8,
            "actuation_noise": {"step_m": 0.01, "heading_deg": 2.0},
        },
        "batch_size": 50,
    }


def _simulate(repo, tmp_path, seed, name):
    path = tmp_path / f"{name}.parquet"
    schema, batches = simulated_observations(str(repo / "resources/arenas/open.yaml"), _params(seed))
    write_parquet_batches(path, schema, batches)
    return path


def test_same_seed_same_parquet_other_seed_other_path(repo, tmp_path):
    first = _simulate(repo, tmp_path, 11, "a")
    again = _simulate(repo, tmp_path, 11, "b")
    other = _simulate(repo, tmp_path, 12, "c")
    assert first.read_bytes() == again.read_bytes()
    a, c = pq.read_table(first).to_pandas(), pq.read_table(other).to_pandas()
    assert not (len(a) == len(c) and np.allclose(a[["x", "y"]], c[["x", "y"]]))
    assert list(a.columns) == ["obs_id", "stop", "x", "y", "theta", "heading", "split", "rgb_png", "depth_png"]
    meta = read_metadata(first)
    assert meta["arena"] == "open" and meta["seed"] == 11 and meta["n_stops"] == a["stop"].nunique()


def test_named_streams_are_independent():
    a = stream(1, "exploration", "open").random(3)
    assert np.array_equal(a, stream(1, "exploration", "open").random(3))
    assert not np.array_equal(a, stream(1, "split", "open").random(3))
    assert not np.array_equal(a, stream(2, "exploration", "open").random(3))


def test_a_walk_that_leaves_the_free_space_fails_in_its_own_job(repo):
    """The invariant is checked where the walk is made, naming the stop and its pose."""
    from vpce.world.exploration import ExplorationError, ExplorationTrace, check_trace

    arena = load_arena(repo / "resources/arenas/walls.yaml")
    outside = ExplorationTrace(
        start=(1.8, 0.3),
        stops=np.array([[0.9, 0.9], [0.0, -3.0]]),
        actions=np.array([6, 6]),
        chosen=np.array([6, 6]),
        feasible=np.array([True, True]),
    )
    with pytest.raises(ExplorationError, match=r"stop 1 at \(0.000, -3.000\) has clearance -"):
        check_trace(arena, outside, 0.25)
    stuck = ExplorationTrace(
        start=(1.8, 0.3),
        stops=np.zeros((0, 2)),
        actions=np.zeros(0, int),
        chosen=np.full(5, -1),
        feasible=np.zeros(5, bool),
    )
    with pytest.raises(ExplorationError, match=r"no feasible move in 5 iterations from the start \(1.800, 0.300\)"):
        check_trace(arena, stuck, 0.25)
