"""The robot's free configuration space in an arena, its connected parts, and coverage.

Conventions:

* The free space is where the robot's centre may be: clearance (distance to the nearest
  wall, landmark or perimeter surface, `Arena.clearance_at`) at least the collision
  radius. It is sampled on a square grid of `resolution` metres (cell centres on
  multiples of the resolution) and split into 8-connected components.
* A component smaller than the robot's footprint (pi r^2) is a sliver between obstacles,
  not a place; it is ignored by the connectivity check.
* The gap that closes a component off is found by lowering the required clearance c
  until the component joins the largest one: the passage between them is then 2 c wide
  (obstacle surface to obstacle surface), to the grid's resolution.
* Coverage: the share of free cells with a visited stop within `reach` metres (one
  exploration step), so a robot that reaches every part of the arena scores 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from vpce.world.arena import Arena

DEFAULT_RESOLUTION_M = 0.02
_GAP_TOLERANCE_M = 1e-3
_EIGHT_CONNECTED = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class Component:
    """One connected part of the free space."""

    label: int
    area_m2: float
    centroid: tuple[float, float]


@dataclass(frozen=True)
class Gap:
    """The widest passage joining a component to the largest one."""

    component: Component
    width_m: float
    at: tuple[float, float]


@dataclass(frozen=True)
class FreeSpace:
    """The clearance grid of one arena for a robot of `radius`, and its components."""

    arena_name: str
    radius: float
    resolution: float
    xs: np.ndarray  # (nx,) cell-centre x
    ys: np.ndarray  # (ny,) cell-centre y
    clearance: np.ndarray  # (ny, nx) metres; negative outside the perimeter or inside obstacles
    labels: np.ndarray  # (ny, nx) 0 outside the free space, else 1.. by decreasing area
    components: tuple[Component, ...]  # every component, largest first

    @property
    def free(self) -> np.ndarray:
        return self.labels > 0

    @property
    def area_m2(self) -> float:
        return float(self.free.sum()) * self.resolution**2

    @property
    def footprint_m2(self) -> float:
        return math.pi * self.radius**2

    def places(self) -> tuple[Component, ...]:
        """Components at least as large as the robot's footprint."""
        return tuple(c for c in self.components if c.area_m2 >= self.footprint_m2)

    def label_at(self, x: float, y: float) -> int:
        """Component label of the cell holding (x, y); 0 where the robot cannot be."""
        ix = int(round((x - self.xs[0]) / self.resolution))
        iy = int(round((y - self.ys[0]) / self.resolution))
        if not (0 <= ix < len(self.xs) and 0 <= iy < len(self.ys)):
            return 0
        return int(self.labels[iy, ix])

    def cell_centres(self, mask: np.ndarray) -> np.ndarray:
        iy, ix = np.nonzero(mask)
        return np.column_stack([self.xs[ix], self.ys[iy]])

    def gaps(self) -> list[Gap]:
        """For each place but the largest, the widest passage that would join it to the largest."""
        places = self.places()
        return [_gap_to_largest(self, places[0], place) for place in places[1:]]


def free_space(arena: Arena, radius: float, resolution: float = DEFAULT_RESOLUTION_M) -> FreeSpace:
    """Clearance grid and connected free components of `arena` for a robot of `radius`."""
    extent = arena.perimeter.circumradius
    n = int(math.ceil(extent / resolution))
    axis = resolution * np.arange(-n, n + 1)
    grid_x, grid_y = np.meshgrid(axis, axis)
    clearance = arena.clearance_at(np.column_stack([grid_x.ravel(), grid_y.ravel()])).reshape(grid_x.shape)
    labels, components = _components(clearance >= radius, axis, axis, resolution)
    return FreeSpace(arena.name, radius, resolution, axis, axis, clearance, labels, components)


def _components(mask: np.ndarray, xs: np.ndarray, ys: np.ndarray, resolution: float):
    raw, count = ndimage.label(mask, structure=_EIGHT_CONNECTED)
    if count == 0:
        return raw, ()
    sizes = np.bincount(raw.ravel(), minlength=count + 1)[1:]
    order = np.argsort(-sizes, kind="stable")  # largest first, ties in scan order
    relabel = np.zeros(count + 1, dtype=np.int32)
    relabel[order + 1] = np.arange(1, count + 1)
    labels = relabel[raw]
    centroids = ndimage.center_of_mass(mask, labels, range(1, count + 1))
    components = tuple(
        Component(
            label=i + 1,
            area_m2=float(sizes[order[i]]) * resolution**2,
            centroid=(float(np.interp(cx, np.arange(len(xs)), xs)), float(np.interp(cy, np.arange(len(ys)), ys))),
        )
        for i, (cy, cx) in enumerate(centroids)
    )
    return labels, components


def _gap_to_largest(space: FreeSpace, largest: Component, place: Component) -> Gap:
    """Bisect the clearance threshold at which `place` first joins `largest`; the gap lies
    where the two components come closest."""
    cells_a = space.cell_centres(space.labels == largest.label)
    cells_b = space.cell_centres(space.labels == place.label)
    seed_a, seed_b = np.argwhere(space.labels == largest.label)[0], np.argwhere(space.labels == place.label)[0]

    def joined(threshold: float) -> bool:
        raw, _ = ndimage.label(space.clearance >= threshold, structure=_EIGHT_CONNECTED)
        return raw[tuple(seed_a)] == raw[tuple(seed_b)]

    low, high = 0.0, space.radius  # apart at the radius; joined at 0 unless an obstacle seals the place off
    if joined(low):
        while high - low > _GAP_TOLERANCE_M:
            middle = (low + high) / 2
            low, high = (middle, high) if joined(middle) else (low, middle)
    distance, nearest = cKDTree(cells_a).query(cells_b)
    closest = int(np.argmin(distance))
    at = (cells_b[closest] + cells_a[nearest[closest]]) / 2
    return Gap(place, 2 * low, (float(at[0]), float(at[1])))


class DisconnectedArenaError(ValueError):
    """The robot cannot reach every part of an arena; the message says where it is cut."""


def check_connected(
    arena: Arena, radius: float, resolution: float = DEFAULT_RESOLUTION_M, source: str = ""
) -> FreeSpace:
    """The arena's free space, or DisconnectedArenaError if it holds more than one place.

    An arena file with `allow_disconnected: true` is accepted as it is (exploration then
    keeps to the component it starts in). An arena with no place at all is always an
    error: the robot cannot stand anywhere.
    """
    space = free_space(arena, radius, resolution)
    where = source or f"arena {arena.name!r}"
    places = space.places()
    if not places:
        raise DisconnectedArenaError(
            f"{where}: no free space for a robot of collision radius {radius} m "
            f"(largest clearance {space.clearance.max():.3f} m)"
        )
    if len(places) > 1 and not arena.allow_disconnected:
        details = "; ".join(
            f"{gap.component.area_m2:.2f} m2 around ({gap.component.centroid[0]:.2f}, {gap.component.centroid[1]:.2f}) "
            f"joins it only through a gap {gap.width_m:.2f} m wide at ({gap.at[0]:.2f}, {gap.at[1]:.2f})"
            for gap in space.gaps()
        )
        raise DisconnectedArenaError(
            f"{where}: the free space of a robot of collision radius {radius} m (needs gaps of "
            f"{2 * radius:.2f} m) falls into {len(places)} parts: the largest is {places[0].area_m2:.2f} m2; "
            f"{details}. Widen the gaps, or set allow_disconnected: true in the arena file"
        )
    return space


def check_start(arena: Arena, radius: float) -> None:
    """An arena file's `start` must be where the robot can stand."""
    if arena.start is not None and arena.clearance(*arena.start) < radius:
        raise DisconnectedArenaError(
            f"arena {arena.name!r}: start {list(arena.start)} has clearance "
            f"{arena.clearance(*arena.start):.3f} m, below the robot's collision radius {radius} m"
        )


def sample_start(allowed: Callable[[float, float], bool], radius: float, rng, attempts: int):
    """A uniform random position in the square of half-side `radius` where `allowed(x, y)`."""
    for _ in range(attempts):
        x, y = rng.uniform(-radius, radius, size=2)
        if allowed(x, y):
            return float(x), float(y)
    raise RuntimeError(f"no allowed start position found in {attempts} uniform draws")


def start_position(arena: Arena, space: FreeSpace, rng, attempts: int = 10000) -> tuple[float, float]:
    """The arena file's `start`, else a seeded uniform draw in the largest free component."""
    if arena.start is not None:
        check_start(arena, space.radius)
        return float(arena.start[0]), float(arena.start[1])
    largest = space.components[0].label if space.components else -1

    def allowed(x: float, y: float) -> bool:
        return space.label_at(x, y) == largest and arena.clearance(x, y) >= space.radius

    return sample_start(allowed, arena.perimeter.circumradius, rng, attempts)


def reached(space: FreeSpace, stops: np.ndarray, reach: float) -> np.ndarray:
    """(ny, nx) mask of the free cells with a stop within `reach` metres."""
    mask = np.zeros_like(space.free)
    cells = space.cell_centres(space.free)
    if len(cells) and len(stops):
        distance, _ = cKDTree(np.asarray(stops, dtype=float)).query(cells, distance_upper_bound=reach + 1e-9)
        mask[space.free] = np.isfinite(distance)
    return mask


def coverage(space: FreeSpace, stops: np.ndarray, reach: float) -> float:
    """Share of the free space with a stop within `reach` metres (NaN if there is no free space)."""
    n_free = int(space.free.sum())
    return float(reached(space, stops, reach).sum() / n_free) if n_free else float("nan")
