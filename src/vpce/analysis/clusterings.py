"""Clusterings beyond k-means, side by side (the paper's Future Work: hierarchical and
motion-continuity clustering), and the claims that one decodes better than another.

One row per model (arena, method, k, clustering) at every k that some clustering other
than k-means was fitted at, from the seed's own tables: Table 1's three indices, Table 2's
reference-to-member cosine per grouping, the place-field statistics, the share of place
cells among the dense cells, and the decoder's median error per split, with the
random-centroid control of the same k beside it (its centroids do not depend on the
clustering, and its streams are keyed by k, so it is the same control for every row of a k).

A claim compares two codes on the same queries (a paired design): each query's position
error under the code and under its baseline (the k-means cells of the same k, or the
random-centroid control). The unit is the query walk's stop, not the image: the 8 images of
a stop share their position, so the per-image differences are averaged per stop, and a
Wilcoxon signed-rank test over the stops gives the p-value, Holm-adjusted over a seed's
claims. Stops along a walk are still neighbours in space, so the test takes them as
independent where they are only nearly so.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vpce.analysis.wall_statistics import ALPHA, holm
from vpce.encoding.clusterings import CLUSTERINGS, KMEANS

KEY = ["arena", "method", "k", "clustering"]
QUALITY = ["silhouette", "davies_bouldin", "calinski_harabasz"]
PLACE_FIELDS = ["median_spatial_information", "fraction_si_significant", "median_field_area_m2"]
GROUPINGS = ["Close-Same", "Close-Different", "Distant-Same", "Distant-Different"]
DECODERS = {"place_cells": "median_error_m", "random_centroids": "random_centroids_median_error_m"}


def compared_ks(quality: pd.DataFrame) -> list[int]:
    """The k at which a clustering other than k-means was fitted."""
    if "clustering" not in quality.columns:
        return []
    return sorted({int(k) for k in quality.loc[quality["clustering"] != KMEANS, "k"]})


def clustering_comparison(
    quality: pd.DataFrame,
    spatial: pd.DataFrame,
    place_fields: pd.DataFrame | None = None,
    place_cells: pd.DataFrame | None = None,
    decoding: pd.DataFrame | None = None,
    dense_variant: str = "dense",
) -> pd.DataFrame:
    """The comparison table (see the module docstring); the analysis tables are optional
    (`analysis.enabled: false` leaves Table 1 and Table 2 only)."""
    ks = compared_ks(quality)
    if not ks:
        raise ValueError("no clustering other than k-means in the Table 1 rows: nothing to compare")

    def at_compared_k(table):
        return table[table["k"].isin(ks)]

    table = at_compared_k(quality)[KEY + QUALITY]
    spatial = at_compared_k(spatial)
    cosine = spatial[(spatial["metric"] == "cosine") & (spatial["pairs"] == "reference")]
    cosine = cosine.pivot_table(index=KEY, columns="grouping", values="mean", sort=False)
    cosine = cosine.reindex(columns=GROUPINGS).add_prefix("cosine_").reset_index()
    cosine["close_same_minus_distant_different"] = cosine["cosine_Close-Same"] - cosine["cosine_Distant-Different"]
    table = table.merge(cosine, on=KEY, how="left")
    if place_fields is not None:
        table = table.merge(at_compared_k(place_fields)[KEY + PLACE_FIELDS], on=KEY, how="left")
    if place_cells is not None:
        dense = at_compared_k(place_cells)
        dense = dense[dense["variant"] == dense_variant][KEY + ["fraction_place_cells"]]
        table = table.merge(dense, on=KEY, how="left")
    if decoding is not None:
        decoding = at_compared_k(decoding.dropna(subset=["k"]))
        for decoder, prefix in DECODERS.items():
            errors = decoding[decoding["decoder"] == decoder].pivot_table(
                index=KEY, columns="split", values="median_error_m", sort=False
            )
            errors = errors.add_prefix(f"{prefix}_").reset_index()
            table = table.merge(errors, on=KEY, how="left")
    order = {name: rank for rank, name in enumerate(CLUSTERINGS)}
    return table.sort_values(
        ["arena", "method", "k", "clustering"], key=lambda c: c.map(order) if c.name == "clustering" else c
    ).reset_index(drop=True)


# A stop's mean difference below this (metres, far below any decoder's resolution) is none.
_SAME_M = 1e-12
BASELINES = {KMEANS: "the k-means cells", "random_centroids": "the random-centroid control"}
VERDICTS = ["better", "worse", "no difference"]
CLAIM_COLUMNS = [
    "arena",
    "method",
    "k",
    "clustering",
    "baseline",
    "split",
    "n_queries",
    "n_stops",
    "n_differing_stops",
    "median_error_m",
    "baseline_median_error_m",
    "hodges_lehmann_m",
    "signed_rank_sum",
    "p_value",
    "p_holm",
    "verdict",
    "claim",
]


def paired_decoding_test(errors, baseline_errors, stops) -> dict:
    """Whether `errors` (metres, one per query) differ from `baseline_errors` of the same
    queries, with the query's stop as the unit (see the module docstring): Wilcoxon's
    two-sided p over the stops whose mean difference is not zero, its signed-rank sum W+ -
    W- (negative: the code's errors are the smaller; the verdict's direction), and the
    Hodges-Lehmann estimate of the per-stop difference. No stop differing: p = 1."""
    from scipy.stats import rankdata, wilcoxon

    errors, baseline_errors = np.asarray(errors, float), np.asarray(baseline_errors, float)
    if errors.shape != baseline_errors.shape or errors.shape != np.shape(stops) or len(errors) == 0:
        raise ValueError("paired_decoding_test needs errors, baseline errors and stops of the same queries")
    per_stop = pd.Series(errors - baseline_errors).groupby(np.asarray(stops)).mean().to_numpy(copy=True)
    per_stop[np.abs(per_stop) < _SAME_M] = 0.0  # differences that cancel within a stop, to rounding
    differing = per_stop[per_stop != 0]
    if len(differing) == 0:
        signed_rank_sum, p_value = 0.0, 1.0
    else:
        signed_rank_sum = float(np.sum(np.sign(differing) * rankdata(np.abs(differing))))
        p_value = float(wilcoxon(differing, alternative="two-sided").pvalue)
    return {
        "n_queries": len(errors),
        "n_stops": len(per_stop),
        "n_differing_stops": len(differing),
        "median_error_m": float(np.median(errors)),
        "baseline_median_error_m": float(np.median(baseline_errors)),
        "hodges_lehmann_m": hodges_lehmann(per_stop),
        "signed_rank_sum": signed_rank_sum,
        "p_value": p_value,
    }


def hodges_lehmann(differences, max_averages: int = 1 << 22) -> float:
    """The median of the Walsh averages (d_i + d_j) / 2 over i <= j, equal to np.median of
    them all, in memory for `max_averages` of them rather than n (n + 1) / 2: up to that
    many they are computed at once; beyond, while more than that lie in the range that holds
    the median, a pass over blocks of rows counts them into 1,024 bins and keeps the
    median's bin (a recording's 50,000 stops would otherwise need 10 GB)."""
    x = np.sort(np.asarray(differences, dtype=np.float64))
    n = len(x)
    if n == 0:
        raise ValueError("hodges_lehmann needs at least one difference")
    total = n * (n + 1) // 2
    if total <= max_averages:  # the usual case: all of them at once
        return float(np.median(((x[:, None] + x[None, :]) / 2)[np.triu_indices(n)]))
    middle = [_walsh_order_statistic(x, rank, max_averages) for rank in sorted({(total - 1) // 2, total // 2})]
    return float(np.median(middle))


def _walsh_order_statistic(x: np.ndarray, rank: int, max_averages: int, n_bins: int = 1024) -> float:
    """The `rank`-th smallest (from 0) Walsh average of sorted `x`."""
    n = len(x)
    rows_per_block = max(1, max_averages // n)
    upper_triangle = np.arange(n)

    def averages_within(low: float, high: float):
        """Each block's Walsh averages v with low <= v < high."""
        for start in range(0, n, rows_per_block):
            rows = np.arange(start, min(start + rows_per_block, n))
            block = ((x[rows, None] + x[None, :]) / 2)[upper_triangle[None, :] >= rows[:, None]]
            yield block[(block >= low) & (block < high)]

    low, high, below = -np.inf, np.inf, 0  # the range that holds the rank; averages below it
    previous = None
    while True:
        inside = [(len(v), v.min(), v.max()) for v in averages_within(low, high) if len(v)]
        count = sum(c for c, _, _ in inside)
        smallest, largest = min(m for _, m, _ in inside), max(m for _, _, m in inside)
        if smallest == largest:
            return float(smallest)
        # Binning cannot part values a float apart: then the range is held as it is.
        if count <= max_averages or count == previous:
            values = np.concatenate(list(averages_within(low, high)))
            return float(np.partition(values, rank - below)[rank - below])
        previous = count
        edges = np.linspace(smallest, largest, n_bins + 1)
        counts = np.zeros(n_bins, dtype=np.int64)
        for values in averages_within(low, high):
            bins = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, n_bins - 1)
            counts += np.bincount(bins, minlength=n_bins)
        cumulative = below + np.cumsum(counts)
        chosen = int(np.searchsorted(cumulative, rank, side="right"))
        below = int(cumulative[chosen - 1]) if chosen else below
        low = edges[chosen]
        high = edges[chosen + 1] if chosen < n_bins - 1 else np.nextafter(largest, np.inf)


def clustering_claims(tests: pd.DataFrame, alpha: float = ALPHA) -> pd.DataFrame:
    """The claims table of a seed's paired tests (rows of `paired_decoding_test` with
    arena, method, k, clustering, baseline and split): Holm over every row, a verdict
    (`better`, `worse` or `no difference` at `alpha`, its direction the signed-rank sum's)
    and the claim in words, which name the fit: one per seed."""
    if tests.empty:
        return pd.DataFrame(columns=CLAIM_COLUMNS)
    table = tests.copy()
    table["p_holm"] = holm(table["p_value"])
    significant = table["p_holm"] < alpha
    table["verdict"] = np.where(significant, np.where(table["signed_rank_sum"] < 0, "better", "worse"), "no difference")
    words = dict(zip(VERDICTS, ["better than", "worse than", "not distinguishably from"], strict=True))
    table["claim"] = [
        f"this seed's {row.clustering} cells ({row.arena}, {row.method}, k = {row.k}) decode the {row.split} "
        f"split {words[row.verdict]} {BASELINES[row.baseline]}: median error {row.median_error_m:.3f} against "
        f"{row.baseline_median_error_m:.3f} m, Wilcoxon over the {row.n_differing_stops} of {row.n_stops} stops "
        f"that differ, Holm p = {row.p_holm:.3g}"
        for row in table.itertuples()
    ]
    return table[CLAIM_COLUMNS].reset_index(drop=True)
