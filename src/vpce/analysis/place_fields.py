"""Place-field analysis of visual place cells, as done for recorded hippocampal place cells.

Each observation (a robot stop and one of 8 headings) gives a position and an activation
per cell. Here the cells are characterised the way a neuroscientist characterises place
cells: occupancy-normalised rate maps, Skaggs spatial information with a shuffle null,
sparsity, selectivity, spatial coherence, place fields and heading tuning.

Conventions used throughout (they matter for reproducing numbers):

* Grid: square bins of ``bin_size_m`` covering ``[-extent_m, extent_m]^2`` (the number of
  bins per axis is ``ceil(2 * extent / bin)``, so a non-divisible extent is extended on
  the positive side). Positions outside the grid, or non-finite, are ignored.
* Smoothing: the activation-sum map and the occupancy map (both in units of observations)
  are smoothed separately by a Gaussian of ``smoothing_sigma_bins`` bins, with zero
  padding beyond the grid, and then divided. ``smoothing_sigma_bins=0`` gives raw maps.
* Masking: a bin whose *raw* (unsmoothed) occupancy is below ``min_occupancy``
  observations is NaN in every rate map, as opexebo and BNT mask the bins the animal never
  visited: smoothing spreads occupancy into bins no observation lies in (inside walls,
  beyond the perimeter), and masking by the smoothed occupancy counted them as visited
  (about twice the free area of the walled arena). ``min_occupancy=0`` keeps every bin
  with smoothed occupancy. Every statistic uses only finite bins (bins with positive
  occupancy, for the occupancy-weighted ones); a cell with no usable bins, or with rate 0
  everywhere where a ratio to the mean is needed, gets NaN.
* Occupancy returned by the map functions is the smoothed occupancy (the one the rates were
  divided by), unmasked; the NaNs of the rate maps say which bins count.
* Coherence is meant for the *unsmoothed* map (smoothing alone makes any map coherent);
  ``cell_statistics`` computes it on raw maps, ``smoothing_sigma_bins=0``, same mask rule.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import ndimage, sparse
from scipy.special import xlogy

from vpce.world.headings import HEADING_STEP, N_HEADINGS

_SHUFFLE_MODES = ("circular", "permutation")
CONVENTIONS = ("skaggs", "bnt")  # the literature's formulas; BNT/opexebo's (see the module docstring)
_MIN_SHIFT_FRACTION = 0.1


@dataclass(frozen=True)
class RateMapSpec:
    """Binning, smoothing and masking of rate maps (see the module docstring)."""

    bin_size_m: float = 0.2
    extent_m: float = 2.8
    smoothing_sigma_bins: float = 1.0
    min_occupancy: float = 1.0

    @property
    def n_bins(self) -> int:
        """Bins per axis."""
        return int(np.ceil(2 * self.extent_m / self.bin_size_m - 1e-9))

    @property
    def edges(self) -> np.ndarray:
        """Bin edges (the same for x and y), in metres."""
        return -self.extent_m + self.bin_size_m * np.arange(self.n_bins + 1)

    @property
    def centres(self) -> np.ndarray:
        """Bin centres (the same for x and y), in metres; maps are indexed [y, x]."""
        return self.edges[:-1] + self.bin_size_m / 2

    @property
    def bin_area_m2(self) -> float:
        return self.bin_size_m**2


# --------------------------------------------------------------------------- rate maps


def _bin_index(x, y, spec: RateMapSpec) -> np.ndarray:
    """Flat bin index ``iy * nx + ix`` per observation; -1 outside the grid.

    Like ``numpy.histogram2d``, a position exactly on the last edge falls in the last bin.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError("x and y must be 1-D arrays of the same length")
    n, lo, hi = spec.n_bins, spec.edges[0], spec.edges[-1]
    inside = np.isfinite(x) & np.isfinite(y) & (x >= lo) & (x <= hi) & (y >= lo) & (y <= hi)
    ix = np.clip(np.floor((np.where(inside, x, lo) - lo) / spec.bin_size_m), 0, n - 1)
    iy = np.clip(np.floor((np.where(inside, y, lo) - lo) / spec.bin_size_m), 0, n - 1)
    return np.where(inside, iy.astype(np.int64) * n + ix.astype(np.int64), -1)


def _as_activations(activations, n_obs: int) -> np.ndarray:
    a = np.asarray(activations, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] != n_obs:
        raise ValueError(f"activations must be (n_observations={n_obs}, k), got {a.shape}")
    return a


def _binned_sums(bin_index: np.ndarray, values: np.ndarray, n_bins_total: int) -> np.ndarray:
    """Per-bin sums of every column of ``values`` at once: (n_bins_total, k).

    A sparse one-hot (bins x observations) product costs n_obs * k, far less than a dense
    one-hot matrix, and needs no Python loop over cells.
    """
    keep = bin_index >= 0
    cols = np.flatnonzero(keep)
    onehot = sparse.csr_array((np.ones(cols.size), (bin_index[keep], cols)), shape=(n_bins_total, len(bin_index)))
    return np.asarray(onehot @ values)


def _smooth(arr: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian smoothing over the last two axes only, zero padding beyond the grid."""
    if sigma <= 0:
        return arr
    sigmas = (0.0,) * (arr.ndim - 2) + (sigma, sigma)
    return ndimage.gaussian_filter(arr, sigmas, mode="constant", cval=0.0)


def _occupancy(bin_index: np.ndarray, spec: RateMapSpec) -> tuple[np.ndarray, np.ndarray]:
    """The smoothed occupancy (ny, nx), and which bins the rate maps keep (the raw
    occupancy's, see the module docstring)."""
    n = spec.n_bins
    counts = np.bincount(bin_index[bin_index >= 0], minlength=n * n).astype(float).reshape(n, n)
    occupancy = _smooth(counts, spec.smoothing_sigma_bins)
    return occupancy, (counts >= spec.min_occupancy) & (occupancy > 0)


def _maps_from_sums(sums: np.ndarray, occupancy: np.ndarray, valid: np.ndarray, spec: RateMapSpec) -> np.ndarray:
    """(n_bins^2, k) raw sums -> (k, ny, nx) smoothed, occupancy-normalised maps, NaN
    outside `valid`."""
    n = spec.n_bins
    smoothed = _smooth(sums.T.reshape(-1, n, n), spec.smoothing_sigma_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(valid, smoothed / np.where(valid, occupancy, 1.0), np.nan)


def rate_maps(x, y, activations, spec: RateMapSpec = RateMapSpec()):
    """Occupancy-normalised rate maps of all cells: mean activation per bin.

    Returns ``(maps, occupancy)``: maps (k, ny, nx) with NaN in masked bins, and the
    smoothed occupancy (ny, nx) in observations. Indexing is ``maps[cell, iy, ix]`` with
    bin centres ``spec.centres``.
    """
    b = _bin_index(x, y, spec)
    a = _as_activations(activations, len(b))
    occupancy, valid = _occupancy(b, spec)
    return _maps_from_sums(_binned_sums(b, a, spec.n_bins**2), occupancy, valid, spec), occupancy


def rate_maps_by_heading(x, y, heading, activations, spec: RateMapSpec = RateMapSpec()):
    """Rate maps restricted to each of the 8 headings: (8, k, ny, nx) and (8, ny, nx).

    Useful because a visual cell may be tuned to a view rather than a place; each
    heading sees one eighth of the observations, so expect more masked bins.
    """
    b = _bin_index(x, y, spec)
    a = _as_activations(activations, len(b))
    heading = np.asarray(heading)
    maps, occs = [], []
    for h in range(N_HEADINGS):
        bh = np.where(heading == h, b, -1)
        occ, valid = _occupancy(bh, spec)
        maps.append(_maps_from_sums(_binned_sums(bh, a, spec.n_bins**2), occ, valid, spec))
        occs.append(occ)
    return np.stack(maps), np.stack(occs)


# ------------------------------------------------------------------- map statistics


def _check_convention(convention: str) -> None:
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {', '.join(CONVENTIONS)}; got {convention!r}")


def _occupancy_probability(maps: np.ndarray, occupancy) -> tuple[np.ndarray, np.ndarray]:
    """Rates with masked bins zeroed, and per-cell occupancy probabilities over valid bins.

    ``occupancy`` is (ny, nx) for maps (k, ny, nx); in general it has the shape of
    ``maps`` without its cell axis (e.g. (8, ny, nx) for (8, k, ny, nx)), or broadcasts.
    """
    maps = np.asarray(maps, dtype=float)
    occ = np.asarray(occupancy, dtype=float)
    if occ.ndim == maps.ndim - 1:
        occ = np.expand_dims(occ, -3)
    valid = np.isfinite(maps) & np.isfinite(occ) & (occ > 0)
    weight = np.where(valid, occ, 0.0)
    total = weight.sum(axis=(-2, -1), keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = weight / total
    return np.where(valid, maps, 0.0), p


def spatial_information(maps, occupancy, convention: str = "skaggs") -> np.ndarray:
    """Spatial information, bits per unit activation, per cell (Skaggs et al. 1993).

    ``sum_i p_i (r_i / r) log2(r_i / r)`` with ``p_i`` the occupancy probability over
    unmasked bins and ``r = sum_i p_i r_i``. Bins with ``r_i = 0`` contribute 0 (the
    limit); ``r = 0`` or no unmasked bins gives NaN. Rates must be non-negative.
    ``convention="bnt"`` clamps the log's argument at 1, as BNT and opexebo do, so bins
    below the mean contribute 0 instead of a negative term: bnt >= skaggs, and
    ``skaggs = bnt + sum_{r_i < r} p_i (r_i / r) log2(r_i / r)``.
    """
    _check_convention(convention)
    rates, p = _occupancy_probability(maps, occupancy)
    mean = (p * rates).sum(axis=(-2, -1), keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = rates / mean
        if convention == "bnt":
            terms = p * ratio * np.log2(np.maximum(ratio, 1.0))
        else:
            terms = p * xlogy(ratio, ratio) / np.log(2)
        info = terms.sum(axis=(-2, -1))
    return np.where(mean[..., 0, 0] > 0, info, np.nan)


def sparsity(maps, occupancy) -> np.ndarray:
    """Skaggs sparsity ``(sum p_i r_i)^2 / sum p_i r_i^2``: 1 for a flat map, small for a
    compact field (about the fraction of the arena where the cell is active)."""
    rates, p = _occupancy_probability(maps, occupancy)
    first = (p * rates).sum(axis=(-2, -1))
    second = (p * rates**2).sum(axis=(-2, -1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(second > 0, first**2 / second, np.nan)


def selectivity(maps, occupancy) -> np.ndarray:
    """Peak rate over the occupancy-weighted mean rate (Skaggs et al. 1996; BNT, opexebo):
    1 for a flat map. NaN without unmasked bins or with a mean of 0."""
    rates, p = _occupancy_probability(maps, occupancy)
    maps = np.asarray(maps, dtype=float)
    finite = np.isfinite(maps)
    peak = np.where(finite, maps, -np.inf).max(axis=(-2, -1))
    mean = (p * rates).sum(axis=(-2, -1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(finite.any(axis=(-2, -1)) & (mean > 0), peak / mean, np.nan)


_NEIGHBOURS = np.array([[1.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0]])


def coherence(maps, convention: str = "skaggs") -> np.ndarray:
    """Spatial coherence (Muller & Kubie 1989) per cell, as a Pearson r (no Fisher z).

    ``skaggs``: the correlation, over unmasked bins that have at least one unmasked
    neighbour, between a bin's rate and the mean rate of its (up to 8) unmasked
    neighbours; bins outside the grid are not neighbours.
    ``bnt`` (BNT, opexebo ``rate_map_coherence``): the neighbour mean drops masked
    neighbours but counts bins outside the grid as rate 0; then masked bins are set to 0
    in both maps (the neighbour mean of a masked bin is kept) and the correlation runs
    over the whole grid.
    Pass the UNSMOOTHED maps (``rate_maps`` with ``smoothing_sigma_bins=0``): smoothing
    correlates neighbours by construction. A constant map (zero variance) gives NaN.
    """
    _check_convention(convention)
    maps = np.asarray(maps, dtype=float)
    squeeze = maps.ndim == 2
    if squeeze:
        maps = maps[None]
    finite = np.isfinite(maps)
    kernel = _NEIGHBOURS.reshape((1,) * (maps.ndim - 2) + (3, 3))
    values = np.where(finite, maps, 0.0)
    nb_sum = ndimage.correlate(values, kernel, mode="constant")
    outside_counts = 1.0 if convention == "bnt" else 0.0
    nb_count = ndimage.correlate(finite.astype(float), kernel, mode="constant", cval=outside_counts)
    if convention == "bnt":
        use = np.ones_like(finite)
        with np.errstate(invalid="ignore", divide="ignore"):
            neighbour_mean = np.where(nb_count > 0.5, nb_sum / np.where(nb_count > 0.5, nb_count, 1.0), 0.0)
        r = _pearson(values, neighbour_mean, use)
    else:
        use = finite & (nb_count > 0.5)
        r = _pearson(values, np.where(use, nb_sum / np.where(use, nb_count, 1.0), 0.0), use)
    return r[0] if squeeze else r


def _pearson(a: np.ndarray, b: np.ndarray, use: np.ndarray) -> np.ndarray:
    """Pearson r of a and b over the bins `use` of each map (last two axes); NaN below 3 bins."""
    n = use.sum(axis=(-2, -1))
    with np.errstate(invalid="ignore", divide="ignore"):
        a, b = np.where(use, a, 0.0), np.where(use, b, 0.0)
        ma = a.sum(axis=(-2, -1), keepdims=True) / n[..., None, None]
        mb = b.sum(axis=(-2, -1), keepdims=True) / n[..., None, None]
        da, db = np.where(use, a - ma, 0.0), np.where(use, b - mb, 0.0)
        cov = (da * db).sum(axis=(-2, -1))
        var = (da**2).sum(axis=(-2, -1)) * (db**2).sum(axis=(-2, -1))
        return np.where((n > 2) & (var > 0), cov / np.sqrt(var), np.nan)


def peak_positions(maps, spec: RateMapSpec) -> np.ndarray:
    """(k, 2) x, y of each cell's peak bin centre (its field centre); NaN for a map with no
    unmasked bin."""
    maps = np.asarray(maps, dtype=float)
    flat = np.where(np.isfinite(maps), maps, -np.inf).reshape(len(maps), -1)
    index = flat.argmax(axis=1)
    row, col = np.unravel_index(index, maps.shape[-2:])
    xy = np.column_stack([spec.centres[col], spec.centres[row]])
    xy[~np.isfinite(flat).any(axis=1)] = np.nan
    return xy


def split_half_stability(x, y, order, activations, spec: RateMapSpec = RateMapSpec()) -> np.ndarray:
    """Pearson r, per cell, between the rate maps of the first and the second half of the
    observations in `order` (exploration order), over bins unmasked in both: does the
    field stay where it is as the walk goes on. NaN below 3 shared bins."""
    order = np.asarray(order)
    a = _as_activations(activations, len(order))
    first = np.zeros(len(order), dtype=bool)
    first[np.argsort(order, kind="stable")[: len(order) // 2]] = True
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    early, _ = rate_maps(x[first], y[first], a[first], spec)
    late, _ = rate_maps(x[~first], y[~first], a[~first], spec)
    return _pearson(early, late, np.isfinite(early) & np.isfinite(late))


# ------------------------------------------------------------------------ place fields

_STRUCTURE_8 = np.ones((3, 3), dtype=bool)


def _field_labels(maps: np.ndarray, threshold_fraction: float):
    """Label above-threshold regions of every map at once (8-connectivity within a map).

    Returns (labels (k, ny, nx), cell of each label (n_labels,), bins per label).
    """
    finite = np.isfinite(maps)
    peak = np.where(finite, maps, -np.inf).max(axis=(-2, -1), keepdims=True)
    above = finite & (peak > 0) & (maps >= threshold_fraction * peak)
    structure = np.zeros((3, 3, 3), dtype=bool)
    structure[1] = _STRUCTURE_8  # no connectivity across the cell axis
    labels, n_labels = ndimage.label(above, structure=structure)
    size = np.bincount(labels.ravel(), minlength=n_labels + 1)[1:]
    cell_of = np.zeros(n_labels, dtype=np.int64)
    cells = np.broadcast_to(np.arange(maps.shape[0])[:, None, None], maps.shape)
    cell_of[labels[above] - 1] = cells[above]
    return labels, cell_of, size


def place_fields(map_2d, threshold_fraction: float = 0.2, min_bins: int = 4) -> list[np.ndarray]:
    """Place fields of one rate map, as boolean (ny, nx) masks, largest first.

    A field is an 8-connected region where ``rate >= threshold_fraction * peak`` (peak
    of this map) with at least ``min_bins`` bins; masked (NaN) bins are never in a field.
    No fields when the peak is not positive. The threshold is relative to the peak, not
    to the baseline: a cell with a high floor can have one field covering most bins.
    """
    map_2d = np.asarray(map_2d, dtype=float)
    if map_2d.ndim != 2:
        raise ValueError("place_fields takes one 2-D map")
    labels, _, size = _field_labels(map_2d[None], threshold_fraction)
    keep = [lab + 1 for lab in np.argsort(-size, kind="stable") if size[lab] >= min_bins]
    return [labels[0] == lab for lab in keep]


def field_statistics(
    maps, spec: RateMapSpec = RateMapSpec(), threshold_fraction: float = 0.2, min_bins: int = 4
) -> pd.DataFrame:
    """One row per cell: cell, n_fields, total_field_area_m2, largest_field_area_m2,
    peak_rate, mean_rate (unweighted over unmasked bins); same field rule as
    ``place_fields``, computed for all cells in one labelling pass."""
    maps = np.asarray(maps, dtype=float)
    k = maps.shape[0]
    _, cell_of, size = _field_labels(maps, threshold_fraction)
    kept = size >= min_bins
    n_fields = np.bincount(cell_of[kept], minlength=k)
    total = np.bincount(cell_of[kept], weights=size[kept], minlength=k)
    largest = np.zeros(k)
    np.maximum.at(largest, cell_of[kept], size[kept].astype(float))
    finite = np.isfinite(maps)
    count = finite.sum(axis=(1, 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        peak = np.where(count > 0, np.where(finite, maps, -np.inf).max(axis=(1, 2)), np.nan)
        mean = np.where(finite, maps, 0.0).sum(axis=(1, 2)) / count
    return pd.DataFrame(
        {
            "cell": np.arange(k),
            "n_fields": n_fields.astype(np.int64),
            "total_field_area_m2": total * spec.bin_area_m2,
            "largest_field_area_m2": largest * spec.bin_area_m2,
            "peak_rate": peak,
            "mean_rate": mean,
        }
    )


# ------------------------------------------------------------------- heading tuning


def heading_selectivity(heading, activations) -> np.ndarray:
    """Mean resultant length of each cell's mean activation per heading, (k,).

    Headings are the integers 0..7, angles ``h * pi / 4``, weighted by the cell's mean
    activation at that heading: ``|sum_h w_h e^{i theta_h}| / sum_h w_h``. 0 for equal
    means at all headings, 1 for activation at one heading only; headings with no
    observations are left out; all-zero weights give NaN.
    """
    heading = np.asarray(heading).astype(np.int64)
    a = _as_activations(activations, len(heading))
    if heading.size and (heading.min() < 0 or heading.max() >= N_HEADINGS):
        raise ValueError(f"heading must be integers 0..{N_HEADINGS - 1}")
    counts = np.bincount(heading, minlength=N_HEADINGS)
    sums = _binned_sums(heading, a, N_HEADINGS)  # (8, k)
    seen = counts > 0
    w = sums[seen] / counts[seen][:, None]
    phasor = np.exp(1j * HEADING_STEP * np.arange(N_HEADINGS))[seen]
    total = w.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, np.abs(phasor @ w) / total, np.nan)


# ------------------------------------------------------------------------- shuffles


def _shuffle_permutations(order, n_shuffles: int, rng, mode: str):
    """Yield index arrays ``perm``: shuffled activation of observation i is row perm[i].

    "circular": in exploration order, each observation takes the activation of the
    observation ``s`` steps later (wrapping), ``s`` uniform in [ceil(0.1 n), n - ceil(0.1 n)],
    which keeps the activations' temporal autocorrelation but breaks their tie to position.
    "permutation": a uniform random permutation (destroys autocorrelation too, so its null
    is too narrow for a smooth trajectory).
    """
    if mode not in _SHUFFLE_MODES:
        raise ValueError(f"mode must be one of {_SHUFFLE_MODES}, got {mode!r}")
    order = np.asarray(order)
    n = len(order)
    seq = np.argsort(order, kind="stable")  # seq[j] = observation at sequence position j
    lo = int(np.ceil(_MIN_SHIFT_FRACTION * n))
    if mode == "circular" and n - lo < lo:
        raise ValueError(f"too few observations ({n}) for a circular shuffle")
    for _ in range(n_shuffles):
        if mode == "circular":
            s = int(rng.integers(lo, n - lo + 1))
            perm = np.empty(n, dtype=np.int64)
            perm[seq] = np.roll(seq, -s)
        else:
            perm = rng.permutation(n)
        yield perm


def shuffled_information(
    x,
    y,
    activations,
    order=None,
    spec: RateMapSpec = RateMapSpec(),
    n_shuffles: int = 100,
    rng=None,
    mode: str = "circular",
    convention: str = "skaggs",
) -> np.ndarray:
    """Null distribution of spatial information (of `convention`), (n_shuffles, k).

    Positions (hence occupancy) stay; the activation rows are shifted circularly along
    the exploration order given by ``order`` (e.g. obs_id; None = row order) or permuted,
    and all k maps are recomputed per shuffle. The shuffle moves the bin assignment of
    the rows rather than copying the activations, so each shuffle costs one sparse
    product, one smoothing and one SI pass over all cells.
    """
    rng = np.random.default_rng(rng)
    b = _bin_index(x, y, spec)
    a = _as_activations(activations, len(b))
    if order is None:
        order = np.arange(len(b))
    if len(order) != len(b):
        raise ValueError("order must have one entry per observation")
    occupancy, valid = _occupancy(b, spec)
    null = np.empty((n_shuffles, a.shape[1]))
    shuffled_bin = np.empty_like(b)
    for i, perm in enumerate(_shuffle_permutations(order, n_shuffles, rng, mode)):
        # Row perm[i] now sits at observation i's position: it falls in i's bin.
        shuffled_bin[perm] = b
        sums = _binned_sums(shuffled_bin, a, spec.n_bins**2)
        null[i] = spatial_information(_maps_from_sums(sums, occupancy, valid, spec), occupancy, convention)
    return null


def information_significance(observed, null) -> dict:
    """Shuffle test of spatial information per cell.

    Returns ``p_values`` (k,) = (1 + #null >= observed) / (1 + n) with n the finite null
    values of that cell, ``null_95th`` (k,) each cell's own 95th percentile, ``null_mean``
    (k,) the mean of its finite null values (the information that sampling alone gives a
    cell with that activation, the bias to subtract), ``significant`` (k,) bool observed >
    null_95th, and ``fraction_significant`` over cells with a finite observed value. NaN
    observed -> NaN p, not significant; no finite null value -> NaN percentile and mean.
    """
    observed = np.asarray(observed, dtype=float)
    null = np.asarray(null, dtype=float)
    if null.ndim != 2 or null.shape[1] != observed.shape[0]:
        raise ValueError("null must be (n_shuffles, k) for observed (k,)")
    finite_null = np.isfinite(null)
    n = finite_null.sum(axis=0)
    exceed = (finite_null & (null >= observed)).sum(axis=0)
    ok = np.isfinite(observed) & (n > 0)
    with np.errstate(invalid="ignore"):
        p = np.where(ok, (1 + exceed) / (1 + n), np.nan)
    q95, mean = np.full(observed.shape, np.nan), np.full(observed.shape, np.nan)
    if np.any(n > 0):
        with np.errstate(invalid="ignore"):
            q95[n > 0] = np.nanpercentile(null[:, n > 0], 95, axis=0)
            mean[n > 0] = np.nanmean(null[:, n > 0], axis=0)
    significant = ok & (observed > np.where(ok, q95, np.inf))
    frac = float(significant[ok].mean()) if ok.any() else float("nan")
    return {
        "p_values": p,
        "null_95th": q95,
        "null_mean": mean,
        "significant": significant,
        "fraction_significant": frac,
    }


# ------------------------------------------------------------------------- summary


def cell_statistics(
    x,
    y,
    heading,
    order,
    activations,
    spec: RateMapSpec = RateMapSpec(),
    n_shuffles: int = 100,
    rng=None,
    threshold_fraction: float = 0.2,
    min_bins: int = 4,
    shuffle_mode: str = "circular",
    convention: str = "skaggs",
) -> pd.DataFrame:
    """One row per cell with every statistic of this module.

    Columns: cell, spatial_information, si_p_value, si_significant (observed SI above
    the cell's own 95th null percentile), si_shuffle_mean (the mean of its shuffles' SI:
    what sampling alone gives, so spatial_information minus it is the bias-corrected
    information), sparsity, selectivity, coherence (on the
    unsmoothed map), n_fields, total_field_area_m2, largest_field_area_m2 (fields of the
    smoothed map), largest_field_fraction (of the visited area: the unmasked bins),
    stability (`split_half_stability`), peak_x_m, peak_y_m (the smoothed map's peak bin
    centre), heading_selectivity, mean_activation (over all observations).
    """
    rng = np.random.default_rng(rng)
    a = _as_activations(activations, len(np.asarray(x)))
    maps, occupancy = rate_maps(x, y, a, spec)
    raw_maps, _ = rate_maps(x, y, a, dataclasses.replace(spec, smoothing_sigma_bins=0.0))
    si = spatial_information(maps, occupancy, convention)
    null = shuffled_information(x, y, a, order, spec, n_shuffles, rng, mode=shuffle_mode, convention=convention)
    sig = information_significance(si, null)
    fields = field_statistics(maps, spec, threshold_fraction, min_bins)
    visited_m2 = np.isfinite(maps).sum(axis=(1, 2)) * spec.bin_area_m2
    peaks = peak_positions(maps, spec)
    return pd.DataFrame(
        {
            "cell": np.arange(a.shape[1]),
            "spatial_information": si,
            "si_p_value": sig["p_values"],
            "si_significant": sig["significant"],
            "si_shuffle_mean": sig["null_mean"],
            "sparsity": sparsity(maps, occupancy),
            "selectivity": selectivity(maps, occupancy),
            "coherence": coherence(raw_maps, convention),
            "n_fields": fields["n_fields"].to_numpy(),
            "total_field_area_m2": fields["total_field_area_m2"].to_numpy(),
            "largest_field_area_m2": fields["largest_field_area_m2"].to_numpy(),
            "largest_field_fraction": fields["largest_field_area_m2"].to_numpy()
            / np.where(visited_m2 > 0, visited_m2, np.nan),
            "stability": split_half_stability(x, y, order, a, spec),
            "peak_x_m": peaks[:, 0],
            "peak_y_m": peaks[:, 1],
            "heading_selectivity": heading_selectivity(heading, a),
            "mean_activation": a.mean(axis=0),
        }
    )


def ensemble_summary(cells: pd.DataFrame) -> dict:
    """The ensemble in a few numbers (medians over cells; fractions of cells), from
    `cell_statistics`' table."""
    return {
        "n_cells": len(cells),
        "fraction_si_significant": float(cells["si_significant"].mean()),
        "median_spatial_information": float(cells["spatial_information"].median()),
        "median_sparsity": float(cells["sparsity"].median()),
        "median_selectivity": float(cells["selectivity"].median()),
        "median_coherence": float(cells["coherence"].median()),
        "mean_n_fields": float(cells["n_fields"].mean()),
        "fraction_multi_field": float((cells["n_fields"] > 1).mean()),
        "median_field_area_m2": float(cells["total_field_area_m2"].median()),
        "median_heading_selectivity": float(cells["heading_selectivity"].median()),
    }
