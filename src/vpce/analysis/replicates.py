"""Across seeds: every per-seed table as mean and 95 % confidence interval, and how many
seeds each paper claim holds in.

Each seed is an independent replicate of the whole study (exploration, split, reference
draws, k-means, shuffles). The interval is the t-interval of the mean over seeds; with one
seed it is undefined (NaN) and the mean is that seed's value.

Not every number is a measurement to average. A p-value (a column whose name has `p` as
one of its `_`-separated words: `p_value`, `walls_cosine_p`, `walls_cosine_p_position`,
`chance_p`) is given as its median over seeds and the number of seeds where it is at most
the project's level, 0.05, as every verdict here reads a p-value (`<column>_median`,
`<column>_n_at_most_0.05`; empty where no seed has one): a mean p-value, and a t-interval
on it, mean nothing. A seed's own interval or range bound (`ci95_low`, `ci95_high`, a name
ending in them, and the paper-design spread's `draws_t_low`, `draws_t_high`) is given as
its mean over seeds, without an interval of its own. The paper's
numbers (`paper_*`) and text columns are the same in every seed, and are kept as they are
(empty where seeds disagree). A column is text only where it holds a value that is not a
number, so a table with rows gets the same columns whatever its values, and an empty one
(a CSV with its header alone) the p-value and interval columns it would have with rows.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
from pandas.api.types import is_numeric_dtype

from vpce.analysis.wall_statistics import ALPHA

P_VALUE = re.compile(r"(^|_)p(_|$)")
SEED_INTERVAL = re.compile(r"(^|_)ci95_(low|high)$|^draws_t_(low|high)$")


def summarise(frames: list[pd.DataFrame], seeds: list[int], keys: list[str]) -> pd.DataFrame:
    """Per row key: the number of seeds, and each column summarised as the module
    docstring says (a measurement: its mean and 95 % CI)."""
    from scipy import stats  # imported here: the report's other jobs import this module too

    if len(frames) != len(seeds):
        raise ValueError(f"{len(frames)} tables for {len(seeds)} seeds")
    stacked = stack_seeds(frames, seeds)
    missing = [key for key in keys if key not in stacked.columns]
    if missing:
        raise KeyError(f"key columns {missing} not in the table (columns: {list(stacked.columns)})")
    columns = [c for c in stacked.columns if c not in keys and c != "seed"]
    kept = {c for c in columns if c.startswith("paper_") or _is_text(stacked[c])}
    stacked = stacked.astype({c: float for c in columns if c not in kept and not is_numeric_dtype(stacked[c])})
    grouped = stacked.groupby(keys, dropna=False, sort=False)
    summary = grouped.size().rename("n_seeds").reset_index()
    for column in columns:
        if column in kept:
            summary[column] = grouped[column].agg(_agreed).to_numpy()
        elif P_VALUE.search(column):
            summary[f"{column}_median"] = grouped[column].median().to_numpy()
            summary[f"{column}_n_at_most_{ALPHA:g}"] = grouped[column].agg(_at_most_alpha).to_numpy()
        elif SEED_INTERVAL.search(column):
            summary[column] = grouped[column].mean().to_numpy()
        else:
            mean = grouped[column].mean()
            sd = grouped[column].std(ddof=1)
            n = grouped[column].count()
            half = stats.t.ppf(0.975, np.maximum(n - 1, 1)) * sd / np.sqrt(n)
            half[n < 2] = np.nan
            summary[column] = mean.to_numpy()
            summary[f"{column}_ci95_low"] = (mean - half).to_numpy()
            summary[f"{column}_ci95_high"] = (mean + half).to_numpy()
    return summary


def _is_text(values: pd.Series) -> bool:
    """Whether a column holds a value that is not a number (a header-only CSV reads back as
    text: it is not)."""
    if is_numeric_dtype(values):
        return False
    present = values.dropna()
    return bool(pd.to_numeric(present, errors="coerce").isna().any())


def _at_most_alpha(p_values: pd.Series) -> float:
    """The seeds whose p-value is at most ALPHA, or NaN where no seed has one."""
    return float((p_values <= ALPHA).sum()) if p_values.notna().any() else np.nan


def _agreed(values: pd.Series):
    """The one value every seed gives (NaN counts as a value), else NaN."""
    return values.iloc[0] if values.nunique(dropna=False) == 1 else np.nan


def summarise_claims(frames: list[pd.DataFrame], seeds: list[int]) -> pd.DataFrame:
    """Per claim and scope: in how many seeds it was testable and reproduced."""
    stacked = stack_seeds(frames, seeds)
    verdict = stacked["reproduced"].map({True: True, False: False, "True": True, "False": False})
    stacked = stacked.assign(testable=verdict.notna(), held=verdict.fillna(False).astype(bool))
    summary = stacked.groupby(["claim", "text", "scope"], sort=False, dropna=False).agg(
        n_seeds=("seed", "count"), n_testable=("testable", "sum"), n_reproduced=("held", "sum")
    )
    return summary.reset_index()


def summarise_verdicts(frames: list[pd.DataFrame], seeds: list[int], keys: list[str], verdicts: list[str]):
    """Per row key: the seeds it was tested in, and in how many each of `verdicts` (the
    `verdict` column) was reached, as `n_<verdict>` (spaces as underscores)."""
    stacked = stack_seeds(frames, seeds)
    unknown = set(stacked["verdict"]) - set(verdicts)
    if unknown:
        raise ValueError(f"verdicts {sorted(unknown)} are none of {verdicts}")
    counts = {f"n_{verdict.replace(' ', '_')}": stacked["verdict"].eq(verdict) for verdict in verdicts}
    grouped = stacked.assign(**counts).groupby(keys, dropna=False, sort=False)
    summary = grouped.size().rename("n_seeds").reset_index()
    for column in counts:
        summary[column] = grouped[column].sum().to_numpy().astype(int)
    return summary


def summarise_breaking_strengths(frames: list[pd.DataFrame], seeds: list[int], keys: list[str]) -> pd.DataFrame:
    """Per model and perturbation: in how many seeds the code stopped localising better
    than chance at a strength tried (`n_breaking`; `n_never_localised` of them not even
    unperturbed, where `breaks_at` is 0), and the range over seeds of that strength and of
    the strength up to which it localised."""
    stacked = stack_seeds(frames, seeds)
    grouped = stacked.groupby(keys, dropna=False, sort=False)
    summary = grouped.size().rename("n_seeds").reset_index()
    summary["n_breaking"] = grouped["breaks_at"].count().to_numpy()
    summary["n_never_localised"] = (grouped.size() - grouped["localises_up_to"].count()).to_numpy()
    for column in ("breaks_at", "localises_up_to"):
        summary[f"{column}_min"] = grouped[column].min().to_numpy()
        summary[f"{column}_max"] = grouped[column].max().to_numpy()
    return summary


def stack_seeds(frames: list[pd.DataFrame], seeds: list[int]) -> pd.DataFrame:
    """Per-seed tables as one, with a seed column (provenance is reported this way)."""
    return pd.concat([frame.assign(seed=seed) for frame, seed in zip(frames, seeds, strict=True)], ignore_index=True)
