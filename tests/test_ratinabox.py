"""Ground truth from a package nobody here wrote: RatInABox's ideal Gaussian place cells, with
known centres and widths, evaluated on this project's own exploration of the open arena and
put through the place-field pipeline. The pipeline must recover where and how large each
field is."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from vpce.analysis.ideal_cells import ideal_place_cells, width_of_field
from vpce.analysis.place_fields import RateMapSpec, cell_statistics
from vpce.steps.simulation import exploration_spec, lidar_spec
from vpce.world.arena import load_arena
from vpce.world.exploration import explore_arena
from vpce.world.simulation import CameraSpec, Simulator

SPEC = RateMapSpec()  # the workflow's default grid: 0.2 m bins, smoothed by 1 bin
THRESHOLD = 0.2  # a field: bins at >= 20 % of the peak (the workflow's default)


@pytest.fixture(scope="module")
def ideal_cells(repo):
    """RatInABox cells on the positions of the default exploration (seed 1, 8 views a stop)."""
    default_config = yaml.safe_load((repo / "config/config.yaml").read_text())
    arena = load_arena(repo / "resources/arenas/open.yaml")
    with Simulator(arena, CameraSpec(width=16, height=16), lidar_spec(default_config)) as simulator:
        _, trace, _ = explore_arena(arena, simulator.scan, exploration_spec(default_config), 1)
    xy = np.repeat(trace.stops, 8, axis=0)
    centres = np.array([[x, y] for x in (-1.2, -0.4, 0.4, 1.2) for y in (-1.2, -0.4, 0.4, 1.2)])
    widths = np.resize([0.25, 0.35, 0.5], len(centres))
    activations = ideal_place_cells(xy, centres, widths, arena.perimeter.vertices())
    heading = np.tile(np.arange(8), len(trace.stops))
    table = cell_statistics(
        xy[:, 0],
        xy[:, 1],
        heading,
        np.arange(len(xy)),
        activations,
        SPEC,
        n_shuffles=20,
        rng=0,
        threshold_fraction=THRESHOLD,
        min_bins=4,
    )
    return centres, widths, table, visited_bins(xy)


def visited_bins(xy) -> np.ndarray:
    """The bins the rate maps keep: those holding at least `min_occupancy` observations,
    indexed [y, x] as the maps are."""
    counts, _, _ = np.histogram2d(xy[:, 1], xy[:, 0], bins=[SPEC.edges, SPEC.edges])
    return counts >= SPEC.min_occupancy


def test_recovered_field_centres_are_the_true_ones(ideal_cells):
    """Within one bin diagonal: the peak is reported at a bin centre (up to half a diagonal
    away) and uneven occupancy can move the smoothed peak by up to one more half bin."""
    centres, _, table, _ = ideal_cells
    error = np.hypot(table["peak_x_m"] - centres[:, 0], table["peak_y_m"] - centres[:, 1])
    assert (error <= SPEC.bin_size_m * math.sqrt(2)).all(), error.round(3).tolist()


def predicted_field_area(centre, width, visited) -> float:
    """The field a Gaussian of `width` at `centre` must give on this grid: binning (a box of
    one bin, variance b^2 / 12) and smoothing (a Gaussian of one bin) widen it to
    s_eff^2 = s^2 + b^2 / 12 + (sigma b)^2; the field is every visited bin whose centre is at
    >= 20 % of the highest bin centre (not of the true peak, which may fall between bin
    centres). Counted on the grid, not as the disc area: on 0.2 m bins the two differ by up
    to 30 %; and only where the walk took an image, as the maps are masked."""
    b = SPEC.bin_size_m
    centres = SPEC.edges[:-1] + b / 2
    x, y = np.meshgrid(centres, centres)
    s2 = width**2 + b**2 / 12 + (SPEC.smoothing_sigma_bins * b) ** 2
    value = np.exp(-((x - centre[0]) ** 2 + (y - centre[1]) ** 2) / (2 * s2))
    return float(((value >= THRESHOLD * value.max()) & visited).sum() * b * b)


def test_recovered_field_sizes_are_the_true_ones(ideal_cells):
    """Under uniform occupancy the prediction is exact (checked: 9 of 9 centres and widths).
    The default walk samples a 0.2 m bin at a median of 2 stops, so a bin holds the field's
    value at its stops, up to 0.14 m from the bin centre. On the 20 % contour of these
    fields (radius 0.6-1.0 m) that moves a value by a factor of up to about 1.5, enough to
    take any bin of the contour ring in or out; the ring holds 2 pi r / b, about 20-30 bins,
    against 30-80 inside. Measured on this walk: 0.77 to 1.15 of the prediction, mean 0.99."""
    centres, widths, table, visited = ideal_cells
    expected = np.array([predicted_field_area(c, w, visited) for c, w in zip(centres, widths, strict=True)])
    ratio = table["largest_field_area_m2"].to_numpy() / expected
    assert (table["n_fields"] == 1).all()
    assert (np.abs(ratio - 1) <= 0.25).all(), ratio.round(3).tolist()
    assert 0.95 <= ratio.mean() <= 1.15


def test_narrower_fields_carry_more_information(ideal_cells):
    _, widths, table, _ = ideal_cells
    by_width = table.groupby(widths)["spatial_information"].median()
    assert by_width.is_monotonic_decreasing and table["si_significant"].all()


def test_width_of_field_inverts_the_field_area():
    assert width_of_field(2 * math.pi * 0.3**2 * math.log(5), 0.2) == pytest.approx(0.3)
