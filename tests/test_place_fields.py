"""Tests for vpce.analysis.place_fields against answers known in closed form or built by hand."""

import numpy as np
import pandas as pd
import pytest
from scipy import integrate

from vpce.analysis.place_fields import (
    RateMapSpec,
    _shuffle_permutations,
    cell_statistics,
    coherence,
    field_statistics,
    heading_selectivity,
    information_significance,
    place_fields,
    rate_maps,
    rate_maps_by_heading,
    selectivity,
    shuffled_information,
    sparsity,
    spatial_information,
    split_half_stability,
)

SPEC = RateMapSpec()


def bump(xx, yy, cx, cy, s):
    return np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * s**2))


def grid(n, half=1.0):
    """Bin centres of an n x n grid over [-half, half]^2, as (xx, yy) indexed [y, x]."""
    c = -half + (np.arange(n) + 0.5) * (2 * half / n)
    return np.meshgrid(c, c)


def smooth_walk(n, rng, step=0.08, radius=2.4):
    """A smooth random walk (heading diffuses) reflected inside a disc: exploration order."""
    pos = np.zeros((n, 2))
    angle = rng.uniform(0, 2 * np.pi)
    for i in range(1, n):
        angle += rng.normal(scale=0.3)
        nxt = pos[i - 1] + step * np.array([np.cos(angle), np.sin(angle)])
        if np.hypot(*nxt) > radius:
            angle += np.pi
            nxt = pos[i - 1]
        pos[i] = nxt
    return pos[:, 0], pos[:, 1]


# ------------------------------------------------------------------ information etc.


def test_uniform_map_has_zero_information_unit_sparsity_and_selectivity():
    maps = np.full((3, 20, 20), 0.0) + np.array([0.2, 0.5, 1.0])[:, None, None]
    occ = np.ones((20, 20))
    np.testing.assert_allclose(spatial_information(maps, occ), 0.0, atol=1e-9)
    np.testing.assert_allclose(sparsity(maps, occ), 1.0, atol=1e-12)
    np.testing.assert_allclose(selectivity(maps, occ), 1.0, atol=1e-12)


def test_two_bin_map_by_hand():
    # Half the time at rate 1, half at rate 0: r = 0.5, SI = 0.5 * 2 * log2(2) = 1 bit,
    # sparsity = 0.25 / 0.5 = 0.5; the zero-rate bins contribute 0; masked bins are ignored.
    m = np.array([[[1.0, 0.0, np.nan]]])
    occ = np.array([[3.0, 3.0, 50.0]])
    np.testing.assert_allclose(spatial_information(m, occ), [1.0])
    np.testing.assert_allclose(sparsity(m, occ), [0.5])
    np.testing.assert_allclose(selectivity(m, occ), [2.0])
    # Unequal occupancy: p = (1/4, 3/4), rates (1, 0): r = 1/4, SI = 1/4 * 4 * log2 4 = 2,
    # selectivity = peak / occupancy-weighted mean = 4 (the unweighted mean would give 2).
    np.testing.assert_allclose(spatial_information(m, np.array([[1.0, 3.0, 0.0]])), [2.0])
    np.testing.assert_allclose(selectivity(m, np.array([[1.0, 3.0, 0.0]])), [4.0])


def test_bnt_information_drops_the_bins_below_the_mean():
    # Rates (1, 0.25, 0.25), equal occupancy: r = 0.5, ratios (2, 0.5, 0.5).
    # Skaggs: 1/3 * 2 * 1 + 2 * 1/3 * 0.5 * (-1) = 1/3; BNT clamps log2(0.5) to 0: 2/3.
    m = np.array([[[1.0, 0.25, 0.25]]])
    occ = np.ones((1, 3))
    np.testing.assert_allclose(spatial_information(m, occ, "skaggs"), [1 / 3])
    np.testing.assert_allclose(spatial_information(m, occ, "bnt"), [2 / 3])
    with pytest.raises(ValueError, match="convention"):
        spatial_information(m, occ, "other")


def test_information_is_not_clamped_and_zero_rate_is_nan():
    # Ratios below 1 enter with their (negative) log: the plain formula on (2, 1, 1, 0).
    rates = np.array([2.0, 1.0, 1.0, 0.0])
    mean = rates.mean()
    ratio = rates[:3] / mean
    expected = np.sum(0.25 * ratio * np.log2(ratio))
    m = np.array([rates.reshape(2, 2), np.zeros((2, 2))])
    si = spatial_information(m, np.ones((2, 2)))
    np.testing.assert_allclose(si[0], expected)
    assert np.isnan(si[1])
    assert np.isnan(sparsity(m, np.ones((2, 2)))[1])


def analytic_gaussian_information(cx, cy, s, half):
    """Skaggs information of exp(-d^2 / 2 s^2) on [-half, half]^2, uniform occupancy."""
    area = (2 * half) ** 2

    def rate(y, x):
        return np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * s**2))

    opts = dict(epsabs=1e-12, epsrel=1e-10)
    mean = integrate.dblquad(rate, -half, half, -half, half, **opts)[0] / area

    def term(y, x):
        ratio = rate(y, x) / mean
        return ratio * np.log2(ratio)

    return integrate.dblquad(term, -half, half, -half, half, **opts)[0] / area


def test_gaussian_bump_information_matches_numerical_integral():
    cx, cy, s, half = 0.15, -0.2, 0.25, 1.0
    expected = analytic_gaussian_information(cx, cy, s, half)
    xx, yy = grid(200, half)
    si = spatial_information(bump(xx, yy, cx, cy, s)[None], np.ones_like(xx))[0]
    assert expected > 1.0  # a compact field carries well over a bit
    assert si == pytest.approx(expected, rel=0.05)
    # Sanity of the test itself: a wider bump is clearly less informative.
    wide = spatial_information(bump(xx, yy, cx, cy, 2 * s)[None], np.ones_like(xx))[0]
    assert wide < 0.8 * si


def test_per_heading_occupancy_broadcasts():
    xx, yy = grid(10)
    maps = np.stack([bump(xx, yy, 0, 0, 0.3)[None]] * 8)  # (8, 1, ny, nx)
    occ = np.ones((8, 10, 10))
    si = spatial_information(maps, occ)
    assert si.shape == (8, 1)
    np.testing.assert_allclose(si, spatial_information(maps[0], occ[0])[0])


# ------------------------------------------------------------------------ rate maps


def test_a_bin_no_observation_lies_in_is_masked_however_much_smoothing_spreads_into_it():
    """Smoothing spreads a crowded bin's occupancy into its empty neighbours (inside a wall,
    beyond the perimeter): the maps keep only bins the walk took an image in, as opexebo
    and BNT do, so the visited area is not inflated by the smoothing."""
    spec = RateMapSpec(bin_size_m=0.2, extent_m=1.0, smoothing_sigma_bins=1.0, min_occupancy=1.0)
    x = np.full(80, 0.1)  # 80 observations in the bin at (0.1, 0.1)
    maps, occupancy = rate_maps(x, x, np.ones((80, 1)), spec)
    visited = np.isfinite(maps[0])
    assert visited.sum() == 1 and visited[5, 5]
    assert (occupancy >= spec.min_occupancy).sum() > 1, "the smoothed occupancy spreads beyond the bin"


def test_rate_maps_recover_known_field_and_mask_unvisited_bins():
    rng = np.random.default_rng(0)
    r = 2.3 * np.sqrt(rng.random(5000))
    phi = rng.uniform(0, 2 * np.pi, 5000)
    x, y = r * np.cos(phi), r * np.sin(phi)
    centre = (0.5, -0.5)
    act = np.stack([bump(x, y, *centre, 0.4), np.full_like(x, 0.3)], axis=1)
    maps, occ = rate_maps(x, y, act, SPEC)
    n = SPEC.n_bins
    assert maps.shape == (2, n, n) and occ.shape == (n, n)
    iy, ix = np.unravel_index(np.nanargmax(maps[0]), (n, n))
    true_ix, true_iy = (np.array(centre) + SPEC.extent_m) // SPEC.bin_size_m
    assert abs(ix - true_ix) <= 1 and abs(iy - true_iy) <= 1
    # Masking follows the raw occupancy; unvisited corners are masked.
    counts, _, _ = np.histogram2d(y, x, bins=[SPEC.edges, SPEC.edges])
    np.testing.assert_array_equal(np.isnan(maps[0]), counts < SPEC.min_occupancy)
    for corner in [(0, 0), (0, n - 1), (n - 1, 0), (n - 1, n - 1)]:
        assert np.isnan(maps[0][corner]) and np.isnan(maps[1][corner])
    assert np.isfinite(maps[0][n // 2, n // 2])
    # A constant activation gives a constant map: smoothing sums and occupancy separately.
    np.testing.assert_allclose(maps[1][np.isfinite(maps[1])], 0.3)
    # Occupancy integrates to the number of observations inside the grid (minus the
    # little mass the Gaussian pushes over the grid edge with zero padding).
    assert occ.sum() == pytest.approx(5000, rel=1e-3)


def test_unsmoothed_rate_map_is_per_bin_mean():
    spec = RateMapSpec(smoothing_sigma_bins=0.0)
    x = np.array([0.05, 0.15, -1.0, 2.79, 2.8, 3.5])
    y = np.array([0.05, 0.15, -1.0, 2.79, 2.8, 0.0])
    a = np.array([0.2, 0.6, 1.0, 0.4, 0.8, 0.9])
    maps, occ = rate_maps(x, y, a, spec)
    # x = 0.05 and 0.15 share bin [0, 0.2); a point on the last edge goes to the last bin;
    # the point outside the grid is dropped.
    assert occ.sum() == 5
    i0 = 14  # bin [0, 0.2) of 28 bins starting at -2.8
    assert maps[0, i0, i0] == pytest.approx(0.4)
    assert maps[0, -1, -1] == pytest.approx(0.6)
    assert occ[-1, -1] == 2
    assert np.isnan(maps[0, 0, 0])
    hist, _, _ = np.histogram2d(y, x, bins=[spec.edges, spec.edges])
    np.testing.assert_array_equal(occ, hist)


def test_rate_maps_by_heading_split_observations():
    rng = np.random.default_rng(1)
    x = rng.uniform(-2, 2, 4000)
    y = rng.uniform(-2, 2, 4000)
    heading = rng.integers(0, 8, 4000)
    act = (heading == 3).astype(float)
    maps, occ = rate_maps_by_heading(x, y, heading, act, SPEC)
    assert maps.shape == (8, 1, SPEC.n_bins, SPEC.n_bins) and occ.shape[0] == 8
    np.testing.assert_allclose(np.nansum(occ, axis=(1, 2)), np.bincount(heading), rtol=1e-6)
    np.testing.assert_allclose(maps[3][np.isfinite(maps[3])], 1.0)
    np.testing.assert_allclose(maps[0][np.isfinite(maps[0])], 0.0)


# --------------------------------------------------------------------------- shuffles


def test_circular_shifts_stay_away_from_zero():
    rng = np.random.default_rng(0)
    order = rng.permutation(100)  # rows not in exploration order
    seq = np.argsort(order)
    for perm in _shuffle_permutations(order, 200, rng, "circular"):
        # The shift, read in exploration order, is the same for every observation.
        shift = (order[perm[seq]] - order[seq]) % 100
        assert np.all(shift == shift[0])
        assert 10 <= shift[0] <= 90


def test_shuffle_separates_place_cell_from_noise():
    rng = np.random.default_rng(3)
    n = 1500
    x, y = smooth_walk(n, rng)
    n_noise = 30
    act = np.column_stack([bump(x, y, 0.8, 0.6, 0.5), rng.random((n, n_noise))])
    order = np.arange(n)
    maps, occ = rate_maps(x, y, act, SPEC)
    observed = spatial_information(maps, occ)
    null = shuffled_information(x, y, act, order, SPEC, 200, rng, mode="circular")
    assert null.shape == (200, 1 + n_noise)
    result = information_significance(observed, null)
    assert result["p_values"][0] < 0.05
    assert result["significant"][0]
    noise = result["p_values"][1:]
    assert np.mean(noise < 0.05) < 0.2
    assert 0.25 < np.mean(noise) < 0.75  # roughly uniform, not piled at 0 or 1
    assert 0 < result["fraction_significant"] < 0.2


def test_permutation_mode_and_significance_by_hand():
    rng = np.random.default_rng(4)
    x, y = rng.uniform(-2, 2, 400), rng.uniform(-2, 2, 400)
    act = bump(x, y, 0.0, 0.0, 0.5)
    null = shuffled_information(x, y, act, None, SPEC, 20, rng, mode="permutation")
    assert null.shape == (20, 1) and np.all(np.isfinite(null))
    with pytest.raises(ValueError):
        shuffled_information(x, y, act, None, SPEC, 1, rng, mode="bogus")
    null = np.array([[0.0, 1.0], [1.0, 2.0], [2.0, 3.0], [3.0, 4.0]])
    res = information_significance(np.array([2.0, 10.0]), null)
    np.testing.assert_allclose(res["p_values"], [(1 + 2) / 5, 1 / 5])
    np.testing.assert_allclose(res["null_mean"], [1.5, 2.5])
    np.testing.assert_array_equal(res["significant"], [False, True])
    assert res["fraction_significant"] == 0.5


def test_information_ignores_the_rates_scale_but_falls_with_a_baseline():
    """The README's numbers: a Gaussian field of peak 1 on a 20 x 20 grid of equal
    occupancy, times 5, plus 0.3, and that thresholded at 0.5."""
    xx, yy = grid(20, 2.0)
    field = np.exp(-((xx - 0.5) ** 2 + yy**2) / (2 * 0.4**2))[None]
    occupancy = np.ones(field.shape[1:])
    bits = [spatial_information(maps, occupancy)[0] for maps in (field, 5 * field, field + 0.3)]
    thresholded = np.where(field + 0.3 >= 0.5, field + 0.3, 0.0)
    bits.append(spatial_information(thresholded, occupancy)[0])
    assert bits[0] == pytest.approx(bits[1])
    np.testing.assert_allclose(np.round(bits, 2)[[0, 2, 3]], [2.55, 0.11, 3.38])


def test_significance_is_the_95th_percentile_so_its_p_reaches_6_in_101_with_100_shuffles():
    """What the README's criteria table says: `significant` compares with the linearly
    interpolated 95th percentile of the cell's shuffles, not p < 0.05. With 100 shuffles
    valued 0 .. 99 (the percentile is 94.05), a value of 94.5 has 5 shuffles above it:
    significant at p = 6/101; 94.0 is not (p 7/101), and 95.5 is at p = 5/101."""
    null = np.tile(np.arange(100.0)[:, None], (1, 3))
    result = information_significance(np.array([94.0, 94.5, 95.5]), null)
    np.testing.assert_allclose(result["null_95th"], 94.05)
    np.testing.assert_array_equal(result["significant"], [False, True, True])
    np.testing.assert_allclose(result["p_values"], [7 / 101, 6 / 101, 5 / 101])


# ---------------------------------------------------------------------- place fields


def test_place_fields_count_bumps_and_drop_small_ones():
    xx, yy = grid(40, 2.0)
    one = bump(xx, yy, -0.8, 0.5, 0.3)
    two = one + bump(xx, yy, 1.0, -0.9, 0.3)
    assert len(place_fields(one)) == 1
    fields = place_fields(two)
    assert len(fields) == 2
    assert not np.any(fields[0] & fields[1])
    # A tiny secondary bump (3 bins above threshold) is not a field with min_bins=4.
    tiny = one.copy()
    tiny[30, 30:33] = 0.9
    assert len(place_fields(tiny, min_bins=4)) == 1
    assert len(place_fields(tiny, min_bins=3)) == 2
    # Diagonal neighbours are connected (8-connectivity).
    diag = np.zeros((10, 10))
    diag[np.arange(6), np.arange(6)] = 1.0
    assert len(place_fields(diag, min_bins=6)) == 1
    # NaN bins are never part of a field; an all-zero map has none.
    cut = two.copy()
    cut[:, 20] = np.nan
    assert len(place_fields(cut)) == 2
    assert place_fields(np.zeros((5, 5))) == []


def test_field_statistics_columns_and_areas():
    xx, yy = grid(SPEC.n_bins, SPEC.extent_m)
    one = bump(xx, yy, -1.0, 1.0, 0.3)
    two = one + bump(xx, yy, 1.2, -1.0, 0.3)
    maps = np.stack([one, two, np.zeros_like(one)])
    maps[:, 0, :] = np.nan
    df = field_statistics(maps, SPEC, 0.2, 4)
    assert list(df.columns) == [
        "cell",
        "n_fields",
        "total_field_area_m2",
        "largest_field_area_m2",
        "peak_rate",
        "mean_rate",
    ]
    assert df["n_fields"].tolist() == [1, 2, 0]
    area = SPEC.bin_area_m2
    expected = [f.sum() * area for f in place_fields(two)]
    assert df.loc[1, "total_field_area_m2"] == pytest.approx(sum(expected))
    assert df.loc[1, "largest_field_area_m2"] == pytest.approx(max(expected))
    assert df.loc[0, "total_field_area_m2"] == pytest.approx(place_fields(one)[0].sum() * area)
    assert df.loc[2, "largest_field_area_m2"] == 0.0
    assert df.loc[0, "peak_rate"] == pytest.approx(np.nanmax(one[1:]))
    assert df.loc[1, "mean_rate"] == pytest.approx(np.nanmean(maps[1]))


# ------------------------------------------------------------------- heading tuning


def test_heading_selectivity_known_values():
    heading = np.tile(np.arange(8), 50)
    theta = heading * np.pi / 4
    flat = np.full(heading.shape, 0.4)
    only_one = (heading == 5).astype(float)
    # Cosine tuning a + b cos(theta - mu): resultant length b / (2a).
    cosine = 1.0 + 0.6 * np.cos(theta - 0.7)
    r = heading_selectivity(heading, np.column_stack([flat, only_one, cosine]))
    assert r[0] == pytest.approx(0.0, abs=1e-9)
    assert r[1] == pytest.approx(1.0, abs=1e-12)
    assert r[2] == pytest.approx(0.3, abs=1e-12)
    # Means, not sums: unequal sampling per heading does not create tuning.
    uneven = np.concatenate([heading, np.zeros(100, dtype=int)])
    assert heading_selectivity(uneven, np.full(uneven.shape, 0.4))[0] == pytest.approx(0.0, abs=1e-9)


# ------------------------------------------------------------------------- coherence


def test_coherence_smooth_vs_noise():
    xx, yy = grid(28, 2.8)
    smooth = bump(xx, yy, 0.3, -0.4, 0.8)
    noise = np.random.default_rng(5).random((28, 28))
    c = coherence(np.stack([smooth, noise]))
    assert c[0] > 0.8
    assert abs(c[1]) < 0.3
    # Masked bins are skipped rather than read as zeros.
    masked = smooth.copy()
    masked[::3, ::3] = np.nan
    assert coherence(masked) > 0.8
    assert np.isnan(coherence(np.ones((5, 5))))


def test_coherence_by_hand_on_tiny_map():
    m = np.array([[0.0, 1.0], [2.0, np.nan]])
    # Neighbour means: bin (0,0): mean(1, 2) = 1.5; (0,1): mean(0, 2) = 1; (1,0): 0.5.
    expected = np.corrcoef([0.0, 1.0, 2.0], [1.5, 1.0, 0.5])[0, 1]
    assert coherence(m) == pytest.approx(expected)


# -------------------------------------------------------------------------- summary


def test_cell_statistics_table():
    rng = np.random.default_rng(6)
    n_stops = 150
    sx, sy = smooth_walk(n_stops, rng, step=0.3)
    x, y = np.repeat(sx, 8), np.repeat(sy, 8)
    heading = np.tile(np.arange(8), n_stops)
    place = bump(x, y, -0.5, 0.5, 0.5)
    view = (heading == 2).astype(float)
    noise = rng.random(x.size)
    act = np.column_stack([place, view, noise])
    df = cell_statistics(x, y, heading, np.arange(x.size), act, SPEC, 50, rng)
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == [
        "cell",
        "spatial_information",
        "si_p_value",
        "si_significant",
        "si_shuffle_mean",
        "sparsity",
        "selectivity",
        "coherence",
        "n_fields",
        "total_field_area_m2",
        "largest_field_area_m2",
        "largest_field_fraction",
        "stability",
        "peak_x_m",
        "peak_y_m",
        "heading_selectivity",
        "mean_activation",
    ]
    assert df["si_significant"].dtype == bool
    place_row, view_row, noise_row = df.iloc[0], df.iloc[1], df.iloc[2]
    assert place_row["si_significant"] and place_row["si_p_value"] < 0.05
    assert place_row["spatial_information"] > 5 * noise_row["spatial_information"]
    # noise carries what its shuffles do: its bias-corrected information is about 0
    corrected = df["spatial_information"] - df["si_shuffle_mean"]
    assert abs(corrected.iloc[2]) < 0.5 * noise_row["spatial_information"] < corrected.iloc[0]
    assert place_row["n_fields"] >= 1
    assert place_row["coherence"] > noise_row["coherence"]
    assert view_row["heading_selectivity"] == pytest.approx(1.0)
    assert place_row["heading_selectivity"] < 0.05
    np.testing.assert_allclose(df["mean_activation"], act.mean(axis=0))
    assert place_row["stability"] > 0.8 and abs(noise_row["stability"]) < 0.5
    visited = np.isfinite(rate_maps(x, y, act, SPEC)[0][0]).sum() * SPEC.bin_area_m2
    assert place_row["largest_field_fraction"] == pytest.approx(place_row["largest_field_area_m2"] / visited)
    assert 0 < place_row["largest_field_fraction"] < 1


def test_split_half_stability_tells_a_fixed_field_from_one_that_moves():
    """First half of the walk and second half: a field that stays correlates, one that
    jumps across the arena halfway through anticorrelates; the halves follow `order`."""
    rng = np.random.default_rng(11)
    sx, sy = smooth_walk(400, rng, step=0.3)
    sx, sy = np.concatenate([sx, sx]), np.concatenate([sy, sy])  # both halves visit the same bins
    late = np.arange(sx.size) >= sx.size // 2
    fixed = bump(sx, sy, 0.5, 0.5, 0.5)
    moving = np.where(late, bump(sx, sy, -0.8, -0.8, 0.5), bump(sx, sy, 0.8, 0.8, 0.5))
    act = np.column_stack([fixed, moving])
    r = split_half_stability(sx, sy, np.arange(sx.size), act, SPEC)
    assert r[0] > 0.99 and r[1] < 0
    reversed_order = split_half_stability(sx, sy, np.arange(sx.size)[::-1], act, SPEC)
    np.testing.assert_allclose(reversed_order, r)  # the same two halves, swapped
    shuffled = rng.permutation(sx.size)
    assert split_half_stability(sx, sy, shuffled, act, SPEC)[1] > 0.5  # halves mixed: the jump averages out
