"""How many place cells an arena needs: the k at which decoding reaches a share of the
arena's width, per size, and the power law that relates it to the free area.

Conventions. A size is one arena of the study (`vpce.world.scaling`); its decoding error
is the median error of the decoder's split (the held-out walk where there is one), in
metres and as a share of the arena's width (edge to edge). `k_needed` is the smallest k at
which the error falls to `fraction` of the width: the first k of the grid at or below it,
interpolated linearly in log k from the k before it, so a grid point is not mistaken for
the answer. It is censored where the grid does not bracket it: `below_grid` (the smallest k
already reaches it: k_needed is at most that k, reported as that k) and `above_grid` (no k
reaches it: NaN). The relation is k_needed = c * area^b, fitted by least squares in log-log
over the sizes with an uncensored k_needed; b = 1 means the cells needed grow in
proportion to the area (a constant place-field density), b = 0 that size does not matter.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats

from vpce.analysis.replicates import stack_seeds, summarise

SIZE_KEY = ["arena", "method", "k"]
DECODERS = ("place_cells", "random_centroids")
CENSORING = ("none", "below_grid", "above_grid", "no_data")
FIT_KEY = ["method", "decoder", "error_fraction"]


def size_table(decoding: pd.DataFrame, place_fields: pd.DataFrame, sizes: pd.DataFrame, split: str) -> pd.DataFrame:
    """One row per (arena, method, k): the size (`sizes`: arena, circumradius_m, width_m,
    free_area_m2, iterations, n_stops, reached_share), each decoder's median error on
    `split` in metres and as a share of the width, and the place-field summary."""
    rows = decoding[(decoding["split"] == split) & decoding["decoder"].isin(DECODERS)]
    if rows.empty:
        raise ValueError(f"no place-cell decoding rows on split {split!r}")
    errors = rows.pivot_table(index=SIZE_KEY, columns="decoder", values="median_error_m", sort=False)
    errors = errors.reindex(columns=list(DECODERS)).add_suffix("_median_error_m").reset_index()
    table = sizes.merge(errors, on="arena", how="right", validate="one_to_many")
    for decoder in DECODERS:
        table[f"{decoder}_error_share"] = table[f"{decoder}_median_error_m"] / table["width_m"]
    fields = place_fields.drop(columns=[c for c in ("clustering",) if c in place_fields.columns])
    table = table.merge(fields, on=SIZE_KEY, how="left", validate="one_to_one")
    table.insert(table.columns.get_loc("k") + 1, "split", split)
    return table.sort_values(["method", "circumradius_m", "k"], kind="stable").reset_index(drop=True)


def k_needed(ks, error_shares, fraction: float) -> tuple[float, str]:
    """(k at which the error share falls to `fraction`, its censoring): see the module
    docstring. `ks` increase."""
    ks, shares = np.asarray(ks, dtype=float), np.asarray(error_shares, dtype=float)
    if not np.isfinite(shares).all():
        return math.nan, "no_data"
    reached = np.flatnonzero(shares <= fraction)
    if not len(reached):
        return math.nan, "above_grid"
    first = reached[0]
    if first == 0:
        return float(ks[0]), "below_grid"
    if shares[first] == fraction:
        return float(ks[first]), "none"
    lo, hi = first - 1, first
    t = (shares[lo] - fraction) / (shares[lo] - shares[hi])
    return float(np.exp(np.log(ks[lo]) + t * (np.log(ks[hi]) - np.log(ks[lo])))), "none"


def k_needed_table(sizes: pd.DataFrame, fractions) -> pd.DataFrame:
    """Per method, decoder, fraction and arena: the k needed and its censoring."""
    rows = []
    for (method, arena), group in sizes.groupby(["method", "arena"], sort=False):
        group = group.sort_values("k")
        first = group.iloc[0]
        for decoder in DECODERS:
            for fraction in fractions:
                value, censoring = k_needed(group["k"], group[f"{decoder}_error_share"], fraction)
                rows.append(
                    {
                        "method": method,
                        "decoder": decoder,
                        "error_fraction": fraction,
                        "arena": arena,
                        "circumradius_m": first["circumradius_m"],
                        "width_m": first["width_m"],
                        "free_area_m2": first["free_area_m2"],
                        "error_m": fraction * first["width_m"],
                        "k_needed": value,
                        "censoring": censoring,
                    }
                )
    return pd.DataFrame(rows)


def power_law(area, k) -> dict:
    """k = c * area^b by least squares in log-log: b, c, R^2 and the number of sizes (NaN
    below two sizes; R^2 NaN where k does not vary)."""
    area, k = np.asarray(area, dtype=float), np.asarray(k, dtype=float)
    if len(area) < 2 or np.ptp(np.log(area)) == 0:
        return {"exponent": math.nan, "coefficient": math.nan, "r_squared": math.nan, "n_sizes": len(area)}
    fit = stats.linregress(np.log(area), np.log(k))
    r_squared = fit.rvalue**2 if np.ptp(np.log(k)) > 0 else math.nan
    return {
        "exponent": float(fit.slope),
        "coefficient": float(np.exp(fit.intercept)),
        "r_squared": float(r_squared),
        "n_sizes": len(area),
    }


def relation_table(needed: pd.DataFrame) -> pd.DataFrame:
    """Per method, decoder and fraction: the power law over the uncensored sizes, and how
    many sizes were left out, by censoring (the four counts add up to the sizes)."""
    rows = []
    for key, group in needed.groupby(FIT_KEY, sort=False):
        usable = group[group["censoring"] == "none"]
        rows.append(
            {
                **dict(zip(FIT_KEY, key, strict=True)),
                **power_law(usable["free_area_m2"], usable["k_needed"]),
                "n_below_grid": int((group["censoring"] == "below_grid").sum()),
                "n_above_grid": int((group["censoring"] == "above_grid").sum()),
                "n_no_data": int((group["censoring"] == "no_data").sum()),
            }
        )
    return pd.DataFrame(rows)


def relation_across_seeds(relations: list[pd.DataFrame], seeds: list[int]) -> pd.DataFrame:
    """Per method, decoder and fraction (`relations`: each seed's relation table, in `seeds`
    order): the mean exponent and its 95 % t-interval over the seeds that fitted one
    (`vpce.analysis.replicates.summarise`; NaN below two), the fewest and most sizes a
    seed's fit rests on, the median coefficient (each seed's c, k at 1 m2: with the mean
    exponent it is no fitted curve), and a sentence stating the relation."""
    summary = summarise(relations, seeds, FIT_KEY)
    stacked = stack_seeds(relations, seeds)
    stacked["n_sizes_fitted"] = stacked["n_sizes"].where(stacked["exponent"].notna())
    stacked = stacked.groupby(FIT_KEY, sort=False)
    table = summary[[*FIT_KEY, "n_seeds"]].assign(
        n_seeds_fitted=stacked["exponent"].count().to_numpy(),
        n_sizes_min=stacked["n_sizes_fitted"].min().to_numpy(),
        n_sizes_max=stacked["n_sizes_fitted"].max().to_numpy(),
        exponent=summary["exponent"],
        exponent_ci95_low=summary["exponent_ci95_low"],
        exponent_ci95_high=summary["exponent_ci95_high"],
        coefficient_median=stacked["coefficient"].median().to_numpy(),
    )
    table["statement"] = [relation_statement(row) for row in table.to_dict("records")]
    return table


def relation_statement(row: dict) -> str:
    """The claim of one relation row, in words."""
    decoder = row["decoder"].replace("_", " ")
    subject = f"{row['method']} {decoder}: median error at most {row['error_fraction']:g} of the width"
    if not row["n_seeds_fitted"]:
        return f"{subject}: no seed had two sizes with a bracketed k, so no relation is fitted"
    fewest, most = int(row["n_sizes_min"]), int(row["n_sizes_max"])
    sizes = f"{fewest} sizes" if fewest == most else f"{fewest} to {most} sizes"
    if fewest == 2:
        sizes += ", and two sizes fit a line exactly"
    if math.isnan(row["exponent_ci95_low"]):
        return (
            f"{subject} needs k ~ area^{row['exponent']:.2f} (one seed fitted, on {sizes}: no interval; run more seeds)"
        )
    low, high = row["exponent_ci95_low"], row["exponent_ci95_high"]
    if low > 1:
        verdict = "grows faster than the area"
    elif high < 0:
        verdict = "falls as the area grows"
    elif low > 0 and high < 1:
        verdict = "grows, but slower than the area"
    elif low > 0:
        verdict = "grows, consistent with growing in proportion to the area (the interval holds 1, not 0)"
    elif high < 1:
        verdict = "does not grow detectably with the area (the interval holds 0)"
    else:
        verdict = "is not pinned down: the interval holds both 0 and 1"
    return (
        f"{subject} needs k ~ area^{row['exponent']:.2f} (95 % CI {row['exponent_ci95_low']:.2f} to "
        f"{row['exponent_ci95_high']:.2f}, {row['n_seeds_fitted']} seeds, each on {sizes}): the number of cells "
        f"{verdict}"
    )
