"""Arenas of one design at other sizes: the template's plan scaled, for the study of how
many place cells an arena needs (the paper's Future Work).

What scales is the plan: the perimeter's circumradius, every internal wall's end points
(so walls, and the gaps between them, grow in proportion), the landmarks' positions and
an explicit start. What keeps its size is what the robot and the camera meet up close:
heights, thicknesses, landmark radii, the floor's tiles, and the robot itself. One
exception keeps the template's free-space topology: a landmark standing against the
perimeter (the gap behind it narrower than the robot can pass, as the template's corner
cylinders) keeps that gap, so no pocket opens behind it that the robot could enter only
in the larger arena. Exploration iterations scale with the free area the robot can reach,
so the iterations per square metre stay the template's, and with them coverage (a walk's
stops per square metre can still differ a little: the moves that are feasible differ).
Only the gap to a landmark's nearest perimeter edge is kept; its other gaps, and those of
wall ends near the perimeter, grow with the plan (the bundled templates are symmetric, and
the config check runs the connectivity check on every size).
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass
from pathlib import Path

from vpce.validation import load_yaml
from vpce.world.arena import Arena, arena_from_dict, load_arena, regular_apothem
from vpce.world.free_space import free_space


def scaled_arena_document(template: dict, circumradius: float, name: str, passage_m: float) -> dict:
    """The arena document of `template` (an arena file's YAML document) at `circumradius`.

    `passage_m`: the narrowest gap the robot passes (its diameter); a landmark whose gap to
    the perimeter is narrower keeps that gap (module docstring).
    """
    document = copy.deepcopy(template)
    perimeter = document["perimeter"]
    factor = circumradius / perimeter["circumradius"]
    sides, old_apothem = perimeter["sides"], regular_apothem(perimeter["sides"], perimeter["circumradius"])
    perimeter["circumradius"] = circumradius
    for wall in document["walls"]:
        wall["start"] = _scaled(wall["start"], factor)
        wall["end"] = _scaled(wall["end"], factor)
    for landmark in document["landmarks"]:
        position = landmark["position"]
        facing = _edge_facing(position, sides)
        gap = old_apothem - _dot(position, facing) - landmark["radius"]
        if gap < passage_m and math.hypot(*position) > 0:
            # Along its bearing, to the gap it had: the facing edge moved out by factor.
            along = _dot(position, facing) / math.hypot(*position)
            distance = (old_apothem * factor - landmark["radius"] - gap) / along
            landmark["position"] = _scaled(position, distance / math.hypot(*position))
        else:
            landmark["position"] = _scaled(position, factor)
    if "start" in document:
        document["start"] = _scaled(document["start"], factor)
    document["name"] = name
    description = document.get("description", template["name"]).rstrip(".")
    document["description"] = f"{description}; scaled from {template['name']!r} to circumradius {circumradius:g} m."
    return document


@dataclass(frozen=True)
class ScaledSize:
    """One size of the study: its arena, the factor on the template's plan, and the
    exploration iterations that keep the template's stops per square metre."""

    name: str
    circumradius: float
    factor: float
    iterations: int
    arena: Arena


@functools.lru_cache(maxsize=8)
def scale_design(
    template_file: str, sizes: tuple[tuple[str, float], ...], iterations: int, radius: float
) -> dict[str, ScaledSize]:
    """Every size of the study (`sizes`: (name, circumradius) pairs), built once a process:
    the config check and the workflow's parameters read the same arenas."""
    template = load_yaml(Path(template_file).read_text())
    template_arena = load_arena(template_file)
    template_area = free_space(template_arena, radius).area_m2
    design = {}
    for name, circumradius in sizes:
        arena = scaled_arena(template, circumradius, name, passage_m=2 * radius)
        design[name] = ScaledSize(
            name=name,
            circumradius=circumradius,
            factor=circumradius / template_arena.perimeter.circumradius,
            iterations=scaled_iterations(iterations, template_area, free_space(arena, radius).area_m2),
            arena=arena,
        )
    return design


def scaled_iterations(iterations: int, template_area_m2: float, scaled_area_m2: float) -> int:
    """The template's exploration iterations times the ratio of the free areas (a robot can
    stand in): the same stops per square metre in both arenas."""
    return max(1, round(iterations * scaled_area_m2 / template_area_m2))


def scaled_arena(template: dict, circumradius: float, name: str, passage_m: float) -> Arena:
    """The scaled arena itself, geometry-checked like any arena file."""
    document = scaled_arena_document(template, circumradius, name, passage_m)
    return arena_from_dict(document, source=f"{template['name']} scaled to {circumradius:g} m")


def arena_width_m(arena: Arena) -> float:
    """Across the perimeter from edge to edge (twice the apothem): the width a decoding
    error is a fraction of."""
    return 2 * arena.perimeter.apothem


def _edge_facing(point, sides: int) -> tuple[float, float]:
    """The outward unit normal of the perimeter edge nearest `point` (edge i spans vertices
    i and i + 1; the first vertex on +x)."""
    normals = [
        (math.cos(2 * math.pi * (i + 0.5) / sides), math.sin(2 * math.pi * (i + 0.5) / sides)) for i in range(sides)
    ]
    return max(normals, key=lambda normal: _dot(point, normal))


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1]


def _scaled(point, factor: float) -> list[float]:
    return [round(point[0] * factor, 6), round(point[1] * factor, 6)]
