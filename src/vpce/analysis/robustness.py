"""How the place code holds up under perturbations of what the robot sees (the paper's
Future Work), measured against the same poses unperturbed, by the same cells (no refit).

Per perturbation and strength, over the query poses:

* ``pv_correlation``: the mean population-vector correlation (Pearson, per pose) of the
  perturbed pattern with the unperturbed one (1 at strength 0);
* ``same_best_cell``: the share of poses whose most active cell stays the same;
* ``median_error_m``, ``heading_accuracy``: the kNN decoder (`vpce.analysis.decoding`) on
  the perturbed patterns, against the database walk's unperturbed patterns and poses,
  scored against where the robot really was;
* ``chance_p``: the share of a chance distribution at or below that median error, the
  chance distribution being the decoder's median error on the unperturbed queries with the
  database's poses shuffled (``n_shuffles`` times; ``(1 + below) / (1 + n_shuffles)``), and
  ``better_than_chance``: ``chance_p <= ALPHA`` (a permutation test at level 0.05; with 19
  shuffles its smallest p is 0.05).

The strength at which a code stops localising better than chance is the smallest one at
which ``better_than_chance`` is false (:func:`breaking_strengths`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vpce.analysis.decoding import chance_evaluations, evaluate_decoder
from vpce.analysis.experiments import similarity
from vpce.analysis.wall_statistics import ALPHA

ROBUSTNESS_COLUMNS = [
    "perturbation",
    "strength",
    "n_poses",
    "n_pv_poses",
    "pv_correlation",
    "same_best_cell",
    "median_error_m",
    "heading_accuracy",
    "chance_median_error_m",
    "chance_p",
    "better_than_chance",
]


def pattern_change(reference: np.ndarray, perturbed: np.ndarray) -> dict:
    """Mean PV correlation per pose and the share of poses that keep their most active cell;
    a pose whose pattern is flat in either condition has no correlation and is left out of
    the mean (`n_pv_poses` counts those in it)."""
    if reference.shape != perturbed.shape:
        raise ValueError(f"reference {reference.shape} and perturbed {perturbed.shape} patterns differ in shape")
    pv = np.diag(similarity(reference, perturbed)["pearson"])
    finite = pv[np.isfinite(pv)]
    return {
        "n_pv_poses": len(finite),
        "pv_correlation": float(finite.mean()) if len(finite) else np.nan,
        "same_best_cell": float(np.mean(reference.argmax(axis=1) == perturbed.argmax(axis=1))),
    }


def chance_errors(database, database_xy, database_heading, queries, query_xy, query_heading, spec, n_shuffles, rng):
    """The decoder's median error with the database's poses shuffled, ``n_shuffles`` times."""
    evaluations = chance_evaluations(
        database, database_xy, database_heading, queries, query_xy, query_heading, spec, n_shuffles, rng
    )
    return np.asarray([evaluation["median_error_m"] for evaluation in evaluations])


def robustness_row(reference, perturbed, database, database_xy, database_heading, xy, heading, spec, chance) -> dict:
    """One perturbation and strength: `perturbed` patterns of poses (`xy`, `heading`, where
    the robot really was), `reference` the same poses unperturbed; `chance` the chance
    distribution of median errors (:func:`chance_errors`)."""
    decoded = evaluate_decoder(database, database_xy, database_heading, perturbed, xy, heading, spec)
    below = int(np.sum(chance <= decoded["median_error_m"]))
    p = (1 + below) / (1 + len(chance))
    return {
        "n_poses": int(len(perturbed)),
        **pattern_change(reference, perturbed),
        "median_error_m": decoded["median_error_m"],
        "heading_accuracy": decoded["heading_accuracy"],
        "chance_median_error_m": float(np.median(chance)),
        "chance_p": float(p),
        "better_than_chance": bool(p <= ALPHA),
    }


def breaking_strengths(table: pd.DataFrame, model_columns: list[str]) -> pd.DataFrame:
    """Per model and perturbation: the smallest strength at which the code no longer
    localises better than chance (empty when it does at every strength tried), the largest
    strength up to which it does at every strength, and a sentence saying so."""
    rows = []
    for key, group in table.groupby([*model_columns, "perturbation"], sort=False):
        group = group.sort_values("strength")
        failing = group.loc[~group["better_than_chance"].astype(bool), "strength"]
        breaks_at = float(failing.iloc[0]) if len(failing) else np.nan
        holding = group.loc[group["strength"] < breaks_at, "strength"] if len(failing) else group["strength"]
        model = dict(zip([*model_columns, "perturbation"], key, strict=True))
        name = model["perturbation"]
        if len(failing) == 0:
            claim = f"{name}: localises better than chance at every strength tried (up to {group['strength'].max():g})"
        elif len(holding) == 0:
            claim = f"{name}: no better than chance even unperturbed"
        else:
            claim = f"{name}: localises better than chance up to strength {holding.max():g}, not at {breaks_at:g}"
        rows.append(
            {
                **model,
                "localises_up_to": float(holding.max()) if len(holding) else np.nan,
                "breaks_at": breaks_at,
                "claim": claim,
            }
        )
    return pd.DataFrame(rows)
