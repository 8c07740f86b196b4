"""Random exploration (paper Algorithm 1) and the formation/evaluation split.

The policy is a pure function of a LiDAR scan function and a random generator, so it can
be tested without a renderer. Reading of Algorithm 1 used here (documented in the README):

- 8 actions at headings 0, pi/4, ..., 7pi/4; each moves `step` metres.
- The choice is biased towards the previous action: weight `bias_weights[c]` for an
  action c steps (circularly) away from the previous one, softmax over the candidates.
- The chosen action is checked with the LiDAR. An infeasible choice uses up its
  iteration ("select a new action in the next iteration") and, from then on at the same
  stop, has probability 0: it is dropped from the candidates the next choice is drawn
  from (the authors' code let infeasible actions keep weight; we do not copy that).
- A move is feasible when the smallest range in the move's +-sector exceeds
  step + clearance (authors' rule) and every LiDAR return stays further than clearance
  from the straight path, so the robot never ends up closer than its collision radius
  to an obstacle that the sector test does not look at. Returns behind the robot (on
  the far side of the line through it, perpendicular to the move) are not counted:
  the move only takes the robot away from them. The path test keeps a margin of
  (step + clearance) tan(pi / beams): the most of an obstacle corner that can hide
  between two beams at the distances the test looks at, so a realised stop never has
  less than `clearance` (a stop below it would refuse every move and end the walk).
- Imperfect actuation (not in the paper; a physical robot has it): each chosen move is
  realised with a seeded heading error (normal, `heading_noise_deg`) and length error
  (normal, `step_noise_m`). The path test checks the realised path, so the realised
  stop keeps the clearance the move was checked for. Without it, 0.3 m moves on 8
  headings return to the same poses exactly and the renderer produces identical images.
  The 8 camera headings at a stop stay exact multiples of pi/4.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from vpce.seeds import stream
from vpce.world.free_space import check_connected, coverage, start_position
from vpce.world.headings import HEADING_ANGLES, N_HEADINGS

WALKS = ("fitted", "held_out")


@dataclass(frozen=True)
class ExplorationSpec:
    iterations: int = 1000
    step: float = 0.3
    clearance: float = 0.25
    sector_half_width_deg: float = 22.5
    bias_weights: tuple[float, ...] = (3.0, 2.0, 1.0, 0.0, 0.0)
    step_noise_m: float = 0.0
    heading_noise_deg: float = 0.0
    max_start_attempts: int = 10000


@dataclass(frozen=True)
class ExplorationTrace:
    """Stops visited (in order, start excluded) and what happened at every iteration."""

    start: tuple[float, float]
    stops: np.ndarray  # (n_stops, 2)
    actions: np.ndarray  # (n_stops,), action that led to each stop
    chosen: np.ndarray  # (iterations,), action drawn at each iteration (-1: no candidate)
    feasible: np.ndarray  # (iterations,), whether that draw was feasible


def action_probabilities(previous: int, excluded: set[int], bias_weights) -> np.ndarray:
    """Softmax of the bias weights over the actions not excluded; zeros if none remain."""
    offsets = np.abs((np.arange(N_HEADINGS) - previous + N_HEADINGS // 2) % N_HEADINGS - N_HEADINGS // 2)
    weights = np.asarray(bias_weights, dtype=float)[offsets]
    allowed = np.array([a not in excluded for a in range(N_HEADINGS)])
    if not allowed.any():
        return np.zeros(N_HEADINGS)
    logits = np.where(allowed, weights, -np.inf)
    expd = np.exp(logits - logits[allowed].max())
    return expd / expd.sum()


def move_is_feasible(ranges: np.ndarray, action: int, spec: ExplorationSpec, move=None) -> bool:
    """LiDAR test of one move from the current position (ranges in the world frame, beam 0 on +x).

    The sector test looks along the commanded heading; the path test along `move` (the
    realised displacement), by default the commanded one.
    """
    beams = len(ranges)
    angles = 2 * np.pi * np.arange(beams) / beams
    heading = HEADING_ANGLES[action]
    off = np.abs(np.angle(np.exp(1j * (angles - heading))))
    sector = off <= np.radians(spec.sector_half_width_deg) + 1e-9
    if ranges[sector].min() <= spec.step + spec.clearance:
        return False
    if move is None:
        move = commanded_move(action, spec.step)
    length = float(np.linalg.norm(move))
    direction = move / length
    points = ranges[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    projection = points @ direction
    ahead = projection > 0  # returns behind the robot only recede as it moves
    along = np.minimum(projection[ahead], length)
    gaps = np.linalg.norm(points[ahead] - along[:, None] * direction, axis=1)
    margin = (spec.step + spec.clearance) * np.tan(np.pi / beams)
    return bool(gaps.size == 0 or gaps.min() > spec.clearance + margin)


def commanded_move(action: int, step: float) -> np.ndarray:
    return step * np.array([np.cos(HEADING_ANGLES[action]), np.sin(HEADING_ANGLES[action])])


def realised_move(action: int, spec: ExplorationSpec, rng) -> np.ndarray:
    """The displacement a commanded move produces, with the seeded actuation error."""
    heading_error, length_error = rng.normal(0.0, 1.0, size=2)
    heading = HEADING_ANGLES[action] + np.radians(spec.heading_noise_deg) * heading_error
    length = max(spec.step + spec.step_noise_m * length_error, 0.0)
    return length * np.array([np.cos(heading), np.sin(heading)])


def explore(scan: Callable[[float, float], np.ndarray], start, spec: ExplorationSpec, rng) -> ExplorationTrace:
    """Run Algorithm 1 from `start`; `scan(x, y)` returns the LiDAR ranges at a position."""
    position = np.asarray(start, dtype=float)
    previous = int(rng.integers(N_HEADINGS))
    excluded: set[int] = set()
    noisy = spec.step_noise_m > 0 or spec.heading_noise_deg > 0
    ranges = scan(*position)
    stops, actions, chosen, feasible = [], [], [], []
    for _ in range(spec.iterations):
        probabilities = action_probabilities(previous, excluded, spec.bias_weights)
        if probabilities.sum() == 0:
            chosen.append(-1)
            feasible.append(False)
            continue
        action = int(rng.choice(N_HEADINGS, p=probabilities))
        chosen.append(action)
        move = realised_move(action, spec, rng) if noisy else commanded_move(action, spec.step)
        if not move_is_feasible(ranges, action, spec, move):
            feasible.append(False)
            excluded.add(action)
            continue
        feasible.append(True)
        position = position + move
        stops.append(position.copy())
        actions.append(action)
        previous, excluded = action, set()
        ranges = scan(*position)
    return ExplorationTrace(
        start=(float(start[0]), float(start[1])),
        stops=np.array(stops).reshape(-1, 2),
        actions=np.array(actions, dtype=np.int64),
        chosen=np.array(chosen, dtype=np.int64),
        feasible=np.array(feasible, dtype=bool),
    )


def split_labels(n: int, formation_fraction: float, rng: np.random.Generator) -> np.ndarray:
    """`formation` for a seeded `formation_fraction` of n observations, else `evaluation`."""
    order = rng.permutation(n)
    split = np.full(n, "evaluation", dtype=object)
    split[order[: int(round(formation_fraction * n))]] = "formation"
    return split


def observation_table(stops: np.ndarray, formation_fraction: float, rng) -> pd.DataFrame:
    """One row per (stop, heading) in capture order, with a shuffled formation/evaluation split."""
    n_stops = len(stops)
    stop = np.repeat(np.arange(n_stops), N_HEADINGS)
    heading = np.tile(np.arange(N_HEADINGS), n_stops)
    n = len(stop)
    split = split_labels(n, formation_fraction, rng)
    return pd.DataFrame(
        {
            "obs_id": np.arange(n, dtype=np.int64),
            "stop": stop.astype(np.int64),
            "x": stops[stop, 0] if n else np.zeros(0),
            "y": stops[stop, 1] if n else np.zeros(0),
            "theta": HEADING_ANGLES[heading],
            "heading": heading.astype(np.int64),
            "split": split,
        }
    )


class ExplorationError(RuntimeError):
    """An exploration that broke what the simulator guarantees; the message names the pose."""


def check_trace(arena, trace: ExplorationTrace, clearance: float) -> None:
    """Every stop inside the free space (clearance >= the robot's collision radius), and at
    least one: checked in the job that explores, so that no later job meets a bad walk."""
    if len(trace.stops) == 0:
        raise ExplorationError(
            f"arena {arena.name!r}: no feasible move in {len(trace.feasible)} iterations from the start "
            f"({trace.start[0]:.3f}, {trace.start[1]:.3f}): the walk has no stop"
        )
    clearances = arena.clearance_at(trace.stops)
    bad = np.flatnonzero(clearances < clearance - 1e-9)
    if len(bad):
        stop = int(bad[0])
        x, y = trace.stops[stop]
        raise ExplorationError(
            f"arena {arena.name!r}: stop {stop} at ({x:.3f}, {y:.3f}) has clearance {clearances[stop]:.3f} m, below "
            f"the robot's collision radius {clearance} m ({len(bad)} of {len(trace.stops)} stops): the feasibility "
            "test let the robot into an obstacle or out of the arena"
        )


def explore_arena(
    arena, scan: Callable[[float, float], np.ndarray], spec: ExplorationSpec, seed: int, walk: str = "fitted"
):
    """Algorithm 1 in one arena, LiDAR only: its free space, the trace, and coverage facts.

    `walk` names the exploration: the `fitted` one (the cells are formed on it) or a
    `held_out` one, an independent walk of the same seed (its own stream, its own start).
    """
    if walk not in WALKS:
        raise ValueError(f"walk must be one of {', '.join(WALKS)}; got {walk!r}")
    space = check_connected(arena, spec.clearance)
    rng = (
        stream(seed, "exploration", arena.name)
        if walk == "fitted"
        else stream(seed, "held_out_exploration", arena.name)
    )
    start = start_position(arena, space, rng, spec.max_start_attempts)
    trace = explore(scan, start, spec, rng)
    check_trace(arena, trace, spec.clearance)
    return space, trace, exploration_summary(space, trace, spec)


def exploration_summary(space, trace: ExplorationTrace, spec: ExplorationSpec) -> dict:
    """Coverage and repetition of one exploration, for run_info and the coverage table."""
    n_feasible = int(trace.feasible.sum())
    return {
        **free_space_summary(space, trace.stops, spec.step),
        **stop_summary(trace.stops),
        "feasible_iterations": n_feasible,
        "infeasible_iterations": int(len(trace.feasible) - n_feasible),
    }


def free_space_summary(space, stops: np.ndarray, reach: float) -> dict:
    """The free space of a walk's arena, and the share of it within `reach` of a stop."""
    return {
        "free_area_m2": round(space.area_m2, 4),
        "n_free_components": len(space.places()),
        "reached_share": round(coverage(space, stops, reach), 4),
    }


def stop_summary(stops: np.ndarray) -> dict:
    """How many stops a walk made (n, 2), and how many of them at distinct positions."""
    distinct = len(np.unique(np.round(stops, 9), axis=0)) if len(stops) else 0
    return {
        "n_stops": len(stops),
        "n_distinct_stops": int(distinct),
        "distinct_pose_share": round(distinct / len(stops), 4) if len(stops) else float("nan"),
    }
