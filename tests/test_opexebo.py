"""Our place-field statistics against opexebo 0.7.2 (the Kavli Institute's port of BNT) on the
same rate maps: equal under `convention="bnt"`, and the documented relation under `skaggs`."""

from __future__ import annotations

import warnings

import numpy as np
import opexebo  # noqa: E402  (in the lock)
import pytest

from vpce.analysis.place_fields import (
    RateMapSpec,
    coherence,
    rate_maps,
    selectivity,
    sparsity,
    spatial_information,
)

RTOL = 1e-9  # both sides are float64 sums over at most 784 bins: agreement to ~1e-13 is expected


@pytest.fixture(scope="module")
def maps():
    """Smoothed and raw rate maps of 24 cells on an octagon-sized disk: Gaussian fields of
    several widths, a flat cell, a silent corner, noise; bins outside the disk are masked."""
    rng = np.random.default_rng(3)
    n = 4000
    radius, angle = 2.4 * np.sqrt(rng.uniform(size=n)), rng.uniform(0, 2 * np.pi, n)
    x, y = radius * np.cos(angle), radius * np.sin(angle)
    centres = rng.uniform(-1.8, 1.8, size=(22, 2))
    widths = rng.uniform(0.2, 1.5, size=22)
    d2 = (x[:, None] - centres[:, 0]) ** 2 + (y[:, None] - centres[:, 1]) ** 2
    fields = np.exp(-d2 / (2 * widths**2)) + 0.05 * rng.uniform(size=(n, 22))
    activations = np.column_stack([fields, np.full(n, 0.3), np.where(x > 1.5, 0.0, rng.uniform(size=n))])
    spec = RateMapSpec()
    smoothed, occupancy = rate_maps(x, y, activations, spec)
    raw, _ = rate_maps(x, y, activations, RateMapSpec(smoothing_sigma_bins=0.0))
    assert np.isnan(smoothed).any() and np.isnan(raw).any()  # masked bins are part of the test
    return smoothed, occupancy, raw


def opexebo_stats(rate_map, occupancy):
    """opexebo's statistics of one map; the time map is masked where the rate map is, as
    opexebo's own pipeline produces them."""
    masked = np.ma.masked_invalid(rate_map)
    time_map = np.ma.masked_array(occupancy, mask=masked.mask)
    return opexebo.analysis.rate_map_stats(masked, time_map)


def test_bnt_convention_equals_opexebo(maps):
    smoothed, occupancy, raw = maps
    ours = {
        "spatial_information_content": spatial_information(smoothed, occupancy, "bnt"),
        "sparsity": sparsity(smoothed, occupancy),
        "selectivity": selectivity(smoothed, occupancy),
    }
    for cell in range(len(smoothed)):
        theirs = opexebo_stats(smoothed[cell], occupancy)
        for key, values in ours.items():
            assert values[cell] == pytest.approx(theirs[key], rel=RTOL, abs=1e-12), (key, cell)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        theirs = np.array([opexebo.analysis.rate_map_coherence(raw[cell]) for cell in range(len(raw))])
    np.testing.assert_allclose(coherence(raw, "bnt"), theirs, rtol=RTOL, atol=1e-12)


def test_skaggs_convention_relates_to_opexebo_as_documented(maps):
    smoothed, occupancy, raw = maps
    skaggs = spatial_information(smoothed, occupancy, "skaggs")
    bnt = np.array([opexebo_stats(m, occupancy)["spatial_information_content"] for m in smoothed])
    # skaggs = bnt + sum over bins below the mean of p_i (r_i / r) log2(r_i / r)
    finite = np.isfinite(smoothed)
    p = np.where(finite, occupancy, 0.0)
    p = p / p.sum(axis=(-2, -1), keepdims=True)
    rates = np.where(finite, smoothed, 0.0)
    mean = (p * rates).sum(axis=(-2, -1), keepdims=True)
    ratio = rates / mean
    below = (ratio > 0) & (ratio < 1)
    negative = np.where(below, p * ratio * np.log2(np.where(below, ratio, 1.0)), 0.0).sum(axis=(-2, -1))
    np.testing.assert_allclose(skaggs, bnt + negative, rtol=RTOL, atol=1e-12)
    assert (skaggs <= bnt + 1e-12).all() and (negative < 0).all()
    # Sparsity and selectivity are one formula in both conventions.
    np.testing.assert_allclose(
        sparsity(smoothed, occupancy), [opexebo_stats(m, occupancy)["sparsity"] for m in smoothed], rtol=RTOL
    )


def test_the_two_coherences_on_an_unmasked_map_differ_only_at_the_border():
    """Unmasked: bnt divides every neighbour sum by 8 (outside bins are rate 0), skaggs by the
    number of neighbours inside the grid; the same in the interior."""
    rate_map = np.random.default_rng(0).uniform(size=(6, 7))
    padded = np.pad(rate_map, 1)
    neighbour_sum = sum(
        np.roll(np.roll(padded, dy, 0), dx, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)
    )[1:-1, 1:-1]
    inside = np.pad(np.ones_like(rate_map), 1)
    count = sum(np.roll(np.roll(inside, dy, 0), dx, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0))[
        1:-1, 1:-1
    ]
    bnt = np.corrcoef(rate_map.ravel(), (neighbour_sum / 8).ravel())[0, 1]
    skaggs = np.corrcoef(rate_map.ravel(), (neighbour_sum / count).ravel())[0, 1]
    assert coherence(rate_map, "bnt") == pytest.approx(bnt, rel=1e-12)
    assert coherence(rate_map, "skaggs") == pytest.approx(skaggs, rel=1e-12)
    assert abs(bnt - skaggs) > 1e-3
