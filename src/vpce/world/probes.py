"""Probe sets for the wall experiments: positions on each side of a named wall (paper 4.4-4.5)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from vpce.validation import load_schema, load_yaml_document, validate_document
from vpce.world.arena import Arena
from vpce.world.headings import HEADING_ANGLES, N_HEADINGS


class ProbeSetError(ValueError):
    """A probe set that cannot be used; the message names the file and the item."""


@dataclass(frozen=True)
class ProbeSet:
    name: str
    wall_name: str
    wall_start: tuple[float, float]
    wall_end: tuple[float, float]
    sides: dict[str, tuple[tuple[float, float], ...]]
    description: str = ""

    def side_of(self, x: float, y: float) -> float:
        """Signed area test: which side of the wall's line a point lies on."""
        (ax, ay), (bx, by) = self.wall_start, self.wall_end
        return (bx - ax) * (y - ay) - (by - ay) * (x - ax)


def load_probe_set(path: str | Path) -> ProbeSet:
    path = Path(path)
    if not path.is_file():
        raise ProbeSetError(f"probe set file {path} does not exist")
    document = load_yaml_document(path.read_text(), str(path), ProbeSetError)
    validate_document(document, load_schema("probes"), str(path), ProbeSetError)
    probe_set = ProbeSet(
        name=document["name"],
        wall_name=document["wall"]["name"],
        wall_start=tuple(document["wall"]["start"]),
        wall_end=tuple(document["wall"]["end"]),
        sides={side: tuple(tuple(p) for p in points) for side, points in document["sides"].items()},
        description=document.get("description", ""),
    )
    points = [(side, p) for side, side_points in probe_set.sides.items() for p in side_points]
    for side, p in points:
        if not all(np.isfinite(p)):
            raise ProbeSetError(f"{path}: side {side!r}: position {list(p)} is not finite")
    seen = {}
    for side, p in points:
        key = tuple(np.round(p, 6))
        if key in seen:
            raise ProbeSetError(
                f"{path}: position {list(p)} of side {side!r} repeats one of side {seen[key]!r}: identical positions "
                "give identical images, and their pairs would count as evidence"
            )
        seen[key] = side
    signs = {side: {np.sign(probe_set.side_of(*p)) for p in points} for side, points in probe_set.sides.items()}
    for side, found in signs.items():
        if found != {1.0} and found != {-1.0}:
            raise ProbeSetError(f"{path}: side {side!r} has positions on both sides of (or on) the wall line")
    if len({next(iter(s)) for s in signs.values()}) != 2:
        raise ProbeSetError(f"{path}: both sides lie on the same side of wall {probe_set.wall_name!r}")
    return probe_set


def check_probes_fit(probe_set: ProbeSet, arena: Arena, radius: float, source: str = "") -> None:
    """Every probe position must be where the robot can stand: clearance >= its collision radius."""
    for side, points in probe_set.sides.items():
        for x, y in points:
            clearance = arena.clearance(x, y)
            if clearance < radius:
                where = (
                    "inside an obstacle or outside the perimeter"
                    if clearance <= 0
                    else f"{clearance:.3f} m from an obstacle"
                )
                raise ProbeSetError(
                    f"{source or probe_set.name}: probe set {probe_set.name!r}, side {side!r}, position "
                    f"[{x}, {y}] is {where} in arena {arena.name!r}; the robot needs {radius} m "
                    "(robot.collision_radius)"
                )


def probe_table(probe_set: ProbeSet) -> pd.DataFrame:
    """One row per (position, heading); `stop` numbers the positions, split is 'probe'."""
    rows = []
    position = 0
    for side, points in probe_set.sides.items():
        for x, y in points:
            for heading in range(N_HEADINGS):
                rows.append((position, float(x), float(y), float(HEADING_ANGLES[heading]), heading, side))
            position += 1
    frame = pd.DataFrame(rows, columns=["stop", "x", "y", "theta", "heading", "side"])
    frame.insert(0, "obs_id", np.arange(len(frame), dtype=np.int64))
    frame.insert(6, "split", "probe")
    return frame
