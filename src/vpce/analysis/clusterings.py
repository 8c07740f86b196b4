"""Clusterings beyond k-means, side by side (the paper's Future Work: hierarchical and
motion-continuity clustering).

One row per model (arena, method, k, clustering) at every k that some clustering other
than k-means was fitted at, from the seed's own tables: Table 1's three indices, Table 2's
reference-to-member cosine per grouping, the place-field statistics, the share of place
cells among the dense cells, and the decoder's median error per split, with the
random-centroid control of the same k beside it (its centroids do not depend on the
clustering, and its streams are keyed by k, so it is the same control for every row of a k).
"""

from __future__ import annotations

import pandas as pd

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
