"""Remapping across a wall change: the same probe poses rendered before and after."""

from __future__ import annotations

import numpy as np
import pandas as pd

from vpce.analysis.experiments import similarity

# The columns of one experiment's rows (tables/remapping.csv adds `experiment` first).
REMAPPING_COLUMNS = [
    "side",
    "pv_correlation_mean",
    "pv_correlation_sd",
    "n_poses",
    "rate_remapping_mean",
    "rate_remapping_median",
    "n_cells",
]


def remapping(
    before_probes: pd.DataFrame, before: np.ndarray, after_probes: pd.DataFrame, after: np.ndarray
) -> pd.DataFrame:
    """Population-vector correlation per probe pose, and per-cell rate remapping, before vs after.

    The same poses are rendered before and after; the PV correlation is the Pearson
    correlation of one pose's two activation patterns. Rate remapping of a cell is
    |mean_after - mean_before| / (mean_after + mean_before) over the poses of a side (0: no
    change, 1: silent in one condition).
    """
    keys = ["stop", "heading"]
    if (
        not before_probes[keys + ["side"]]
        .reset_index(drop=True)
        .equals(after_probes[keys + ["side"]].reset_index(drop=True))
    ):
        raise ValueError("before and after probes are not the same poses in the same order")
    pv = np.diag(similarity(before, after)["pearson"])
    rows = []
    for side in ["all", *dict.fromkeys(before_probes["side"])]:
        mask = np.ones(len(pv), bool) if side == "all" else (before_probes["side"] == side).to_numpy()
        mean_before, mean_after = before[mask].mean(axis=0), after[mask].mean(axis=0)
        total = mean_before + mean_after
        rate = np.abs(mean_after - mean_before)[total > 0] / total[total > 0]
        values = pv[mask][np.isfinite(pv[mask])]
        rows.append(
            {
                "side": side,
                "pv_correlation_mean": float(values.mean()) if len(values) else np.nan,
                "pv_correlation_sd": float(values.std(ddof=1)) if len(values) > 1 else np.nan,
                "n_poses": int(len(values)),
                "rate_remapping_mean": float(rate.mean()) if len(rate) else np.nan,
                "rate_remapping_median": float(np.median(rate)) if len(rate) else np.nan,
                "n_cells": int(len(rate)),
            }
        )
    return pd.DataFrame(rows, columns=REMAPPING_COLUMNS)
