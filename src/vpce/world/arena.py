"""Arenas as data: loading, validating and querying the geometry of a simulated arena.

An arena is a regular-polygon perimeter (first vertex on +x), straight internal walls
and cylindrical landmarks. Everything the simulator and the exploration policy need to
know about obstacles is derived here, so that geometry checks (inside the perimeter,
clearance, a move crossing a wall) are pure functions over the arena, independent of
pybullet.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vpce.validation import load_schema, load_yaml_document, validate_document

DEFAULT_WALL_RGBA = (0.75, 0.75, 0.75, 1.0)
DEFAULT_FLOOR_RGBA = (0.55, 0.5, 0.45, 1.0)


class ArenaError(ValueError):
    """An arena file that cannot describe a valid arena; the message names the item."""


@dataclass(frozen=True)
class Wall:
    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    height: float
    thickness: float
    rgba: tuple[float, float, float, float] = DEFAULT_WALL_RGBA

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    @property
    def yaw(self) -> float:
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])

    @property
    def midpoint(self) -> tuple[float, float]:
        return ((self.start[0] + self.end[0]) / 2, (self.start[1] + self.end[1]) / 2)


@dataclass(frozen=True)
class Landmark:
    name: str
    kind: str
    position: tuple[float, float]
    radius: float
    height: float
    rgba: tuple[float, float, float, float]


def regular_apothem(sides: int, circumradius: float) -> float:
    """A regular polygon's distance from its centre to the middle of an edge."""
    return circumradius * math.cos(math.pi / sides)


@dataclass(frozen=True)
class Perimeter:
    sides: int
    circumradius: float
    height: float
    thickness: float
    rgba: tuple[float, float, float, float] = DEFAULT_WALL_RGBA

    @property
    def apothem(self) -> float:
        """From the centre to the middle of an edge."""
        return regular_apothem(self.sides, self.circumradius)

    def vertices(self) -> np.ndarray:
        """Polygon vertices, counter-clockwise, the first one on +x."""
        angles = 2 * np.pi * np.arange(self.sides) / self.sides
        return self.circumradius * np.column_stack([np.cos(angles), np.sin(angles)])

    def walls(self) -> list[Wall]:
        v = self.vertices()
        return [
            Wall(
                name=f"perimeter_{i}",
                start=tuple(v[i]),
                end=tuple(v[(i + 1) % self.sides]),
                height=self.height,
                thickness=self.thickness,
                rgba=self.rgba,
            )
            for i in range(self.sides)
        ]


@dataclass(frozen=True)
class FloorTexture:
    tile: float = 0.5
    contrast: float = 0.12
    noise: float = 0.04
    seed: int = 0


@dataclass(frozen=True)
class Floor:
    rgba: tuple[float, float, float, float] = DEFAULT_FLOOR_RGBA
    texture: FloorTexture | None = field(default_factory=FloorTexture)


@dataclass(frozen=True)
class Arena:
    name: str
    perimeter: Perimeter
    walls: tuple[Wall, ...]
    landmarks: tuple[Landmark, ...]
    floor: Floor = field(default_factory=Floor)
    description: str = ""
    start: tuple[float, float] | None = None
    allow_disconnected: bool = False
    sha256: str = ""

    def all_walls(self) -> list[Wall]:
        """Perimeter walls followed by the internal walls."""
        return self.perimeter.walls() + list(self.walls)

    def wall(self, name: str) -> Wall:
        for wall in self.walls:
            if wall.name == name:
                return wall
        raise KeyError(f"arena {self.name!r} has no wall named {name!r}")

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) lies strictly inside the perimeter polygon."""
        return _inside_convex_polygon(np.array([x, y]), self.perimeter.vertices())

    def clearance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest obstacle surface; negative inside one or outside the perimeter."""
        return float(self.clearance_at(np.array([[x, y]], dtype=float))[0])

    def clearance_at(self, points: np.ndarray) -> np.ndarray:
        """`clearance` of every row of an (n, 2) array of points."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        nearest = np.full(len(points), np.inf)
        for wall in self.all_walls():
            nearest = np.minimum(nearest, _points_wall_distance(points, wall))
        for lm in self.landmarks:
            nearest = np.minimum(nearest, np.hypot(*(points - np.asarray(lm.position)).T) - lm.radius)
        inside = _inside_convex_polygon_many(points, self.perimeter.vertices())
        return np.where(inside, nearest, -np.abs(nearest))

    def move_crosses_wall(self, start, end) -> bool:
        """Whether the straight move start -> end crosses the centre line of any wall."""
        a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        return any(_segments_intersect(a, b, np.array(w.start), np.array(w.end)) for w in self.all_walls())


def load_arena(path: str | Path) -> Arena:
    """Read, schema-check and geometry-check one arena file."""
    path = Path(path)
    if not path.is_file():
        raise ArenaError(f"arena file {path} does not exist")
    raw_bytes = path.read_bytes()
    document = load_yaml_document(raw_bytes, str(path), ArenaError)
    arena = arena_from_dict(document, source=str(path))
    return Arena(**{**arena.__dict__, "sha256": hashlib.sha256(raw_bytes).hexdigest()})


def optional_arena(path: str | Path | None) -> Arena | None:
    """The arena of a file, or None where a source has none (a recording without an outline)."""
    return load_arena(path) if path else None


def arena_from_dict(document: dict, source: str = "<arena>") -> Arena:
    """Build an Arena from its YAML document, raising ArenaError that names the offending item."""
    validate_document(document, load_schema("arena"), source, ArenaError)
    perimeter = Perimeter(**_tupled(document["perimeter"]))
    walls = tuple(Wall(**_tupled(w)) for w in document["walls"])
    landmarks = tuple(Landmark(**_tupled(lm)) for lm in document["landmarks"])
    floor_doc = document.get("floor", {})
    texture_doc = floor_doc.get("texture")
    floor = Floor(
        rgba=tuple(floor_doc.get("rgba", DEFAULT_FLOOR_RGBA)),
        texture=FloorTexture(**texture_doc) if texture_doc is not None else None,
    )
    arena = Arena(
        name=document["name"],
        perimeter=perimeter,
        walls=walls,
        landmarks=landmarks,
        floor=floor,
        description=document.get("description", ""),
        start=tuple(document["start"]) if "start" in document else None,
        allow_disconnected=bool(document.get("allow_disconnected", False)),
    )
    check_geometry(arena, source)
    return arena


def check_geometry(arena: Arena, source: str = "<arena>") -> None:
    """Reject duplicate names, zero-length walls, items outside the perimeter, landmarks
    touching walls or each other."""
    names = [w.name for w in arena.walls] + [lm.name for lm in arena.landmarks]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ArenaError(f"{source}: duplicate wall/landmark name(s): {', '.join(duplicates)}")
    vertices = arena.perimeter.vertices()
    for wall in arena.walls:
        if wall.length < 1e-6:
            raise ArenaError(f"{source}: wall {wall.name!r} has length 0 (start = end = {list(wall.start)})")
        for end_name, end in (("start", wall.start), ("end", wall.end)):
            if not _inside_convex_polygon(np.array(end), vertices):
                raise ArenaError(f"{source}: wall {wall.name!r} {end_name} {list(end)} lies outside the perimeter")
    perimeter_walls = arena.perimeter.walls()
    for lm in arena.landmarks:
        centre = np.array(lm.position)
        edge_distance = min(
            _point_segment_distance(centre, np.array(w.start), np.array(w.end)) for w in perimeter_walls
        )
        if not _inside_convex_polygon(centre, vertices) or edge_distance < lm.radius:
            raise ArenaError(
                f"{source}: landmark {lm.name!r} at {list(lm.position)} (radius {lm.radius}) "
                "does not lie inside the perimeter"
            )
        for wall in arena.walls:
            gap = _point_segment_distance(centre, np.array(wall.start), np.array(wall.end))
            if gap < lm.radius + wall.thickness / 2:
                raise ArenaError(f"{source}: landmark {lm.name!r} at {list(lm.position)} intersects wall {wall.name!r}")
    for index, lm in enumerate(arena.landmarks):
        for other in arena.landmarks[index + 1 :]:
            if math.dist(lm.position, other.position) < lm.radius + other.radius:
                raise ArenaError(
                    f"{source}: landmarks {lm.name!r} at {list(lm.position)} and {other.name!r} at "
                    f"{list(other.position)} overlap (radii {lm.radius} and {other.radius})"
                )


def _tupled(mapping: dict) -> dict:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in mapping.items()}


def _inside_convex_polygon(point: np.ndarray, vertices: np.ndarray) -> bool:
    return bool(_inside_convex_polygon_many(np.asarray(point, dtype=float).reshape(1, 2), vertices)[0])


def _inside_convex_polygon_many(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    edges = np.roll(vertices, -1, axis=0) - vertices
    to_point = points[:, None, :] - vertices[None, :, :]
    cross = edges[None, :, 0] * to_point[..., 1] - edges[None, :, 1] * to_point[..., 0]
    return np.all(cross > 0, axis=1)


def _point_segment_distance(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0 else float(np.clip((point - a) @ ab / denom, 0.0, 1.0))
    return float(np.linalg.norm(point - (a + t * ab)))


def _segments_intersect(a, b, c, d) -> bool:
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    return (o1 * o2 < 0) and (o3 * o4 < 0)


def _points_wall_distance(points: np.ndarray, wall: Wall) -> np.ndarray:
    """Signed distance from points (n, 2) to the wall's box footprint (negative inside)."""
    direction = np.array([math.cos(wall.yaw), math.sin(wall.yaw)])
    offset = points - np.array(wall.midpoint)
    u = np.abs(offset @ direction) - wall.length / 2
    v = np.abs(offset @ np.array([-direction[1], direction[0]])) - wall.thickness / 2
    outside = np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))
    return np.where((u <= 0) & (v <= 0), np.maximum(u, v), outside)
