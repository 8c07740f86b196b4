"""Wall statistics whose unit is the probe position (paper 4.4-4.5, done so they can be trusted).

The paper compares same-side with opposite-side pair similarities by an independent
two-sample t-test, as if every pair were independent. Pairs that share a probe position
are not: with 3 positions a side and 8 headings, 120 pair values rest on 6 positions,
and the pair-level test rejects far more often than its level on null data. Here:

* A *dyad* is an unordered pair of probe positions; its value is the metric averaged over
  the headings at which both were rendered (NaN values dropped). Its `separation_m` is
  the distance between the two positions.
* `position_permutation`: the side labels are exchanged between whole positions (all
  labelings with the observed side sizes when there are at most `max_exact`, else a
  seeded random sample of them) and the statistic recomputed. Two-sided p is the share of
  labelings whose |statistic| is at least the observed one (the observed labeling
  counts). The statistic is the same-minus-opposite mean difference of dyad values or,
  with `adjust_separation`, the same-side coefficient of a regression on separation, so
  that the wall effect is what remains beyond nearness (same-side positions are closer
  to each other, and nearness alone makes patterns more similar).
* `position_model`: ordinary least squares of dyad values on same_side beside crossed
  position effects (one indicator per position, for both ends of a dyad) and, adjusted,
  separation; a t test and CI of the same-side coefficient. It is the adjusted
  permutation's statistic (Frisch-Waugh-Lovell), read with a parametric reference.
* Before/after: for a change experiment the dyad values are after minus before (the probes
  stand at the same poses in both conditions), and the same tests give the change in the
  same-minus-opposite contrast.
* `paper_design_test`: the paper's t values fit a Student t with about 38 degrees of
  freedom (`implied_df`), i.e. about 20 + 20 values. That test is reproduced on a seeded
  draw of 20 same-side and 20 opposite-side pair values, and effect sizes are compared
  through Cohen's d, which the paper's t implies for 20 + 20 values (`implied_cohens_d`).
  One draw is one sample of a noisy test: `paper_design_spread` repeats it on
  `PAPER_DESIGN_DRAWS` draws of its own stream and gives the median and 95 % range of t
  and the share of draws that reject, which say how far the one draw can be trusted.

Signs: every effect is same-side minus opposite-side, so a wall that separates the codes
gives > 0 for cosine and Pearson and < 0 for Euclidean distance.
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pandas as pd

from vpce.analysis.experiments import cohens_d, same_vs_opposite_tests, side_pairs, side_similarity
from vpce.seeds import stream

# The significance level of the studies' own claims (robustness against chance, clusterings
# against their baselines); the paper's claims take theirs from resources/paper/published.yaml.
ALPHA = 0.05
MAX_EXACT_LABELINGS = 20000
N_RANDOM_LABELINGS = 10000
PAPER_DESIGN_N = 20  # values a side that the paper's t values imply (implied_df: about 38)
PAPER_DESIGN_DRAWS = 1000  # paper-design draws whose spread says what one draw is worth
SPREAD_COLUMNS = ["n_draws", "draws_t_median", "draws_t_low", "draws_t_high", "draws_share_rejecting"]


def dyads(values: pd.DataFrame, probes: pd.DataFrame) -> pd.DataFrame:
    """Per metric and dyad of positions: side flag, separation and the heading-averaged value.

    `values` has obs_id_a, obs_id_b, same_side, metric, value (as `side_similarity`
    writes); `probes` has obs_id, stop (the position), x, y, side.
    """
    position = probes.set_index("obs_id")["stop"]
    frame = values.assign(
        position_a=position.loc[values["obs_id_a"]].to_numpy(),
        position_b=position.loc[values["obs_id_b"]].to_numpy(),
    )
    low = np.minimum(frame["position_a"], frame["position_b"])
    high = np.maximum(frame["position_a"], frame["position_b"])
    frame = frame.assign(position_a=low, position_b=high)
    # One aggregation per column: pandas' named aggregation costs several times more here.
    groups = frame.groupby(["metric", "position_a", "position_b"], sort=True)
    grouped = groups["same_side"].first().to_frame()
    grouped["value"] = groups["value"].mean()
    grouped["n_headings"] = groups["value"].count()
    grouped = grouped.reset_index()
    xy = probes.drop_duplicates("stop").set_index("stop")[["x", "y"]]
    a, b = xy.loc[grouped["position_a"]].to_numpy(), xy.loc[grouped["position_b"]].to_numpy()
    grouped["separation_m"] = np.linalg.norm(a - b, axis=1)
    return grouped


def position_sides(probes: pd.DataFrame) -> pd.Series:
    """Position -> True for the probe set's first side, in position order."""
    first = probes["side"].iloc[0]
    return probes.drop_duplicates("stop").set_index("stop")["side"].sort_index().eq(first)


def _labelings(sides: pd.Series, max_exact: int, n_random: int, rng) -> tuple[np.ndarray, bool]:
    """(m, n_positions) bool labelings with the observed side sizes; row 0 is the observed one."""
    observed = sides.to_numpy(dtype=bool)
    n, n_first = observed.size, int(observed.sum())
    count = math.comb(n, n_first)
    if count <= max_exact:
        chosen = np.array(list(itertools.combinations(range(n), n_first)), dtype=np.intp).reshape(count, n_first)
        rows = np.zeros((len(chosen), n), dtype=bool)
        rows[np.arange(len(chosen))[:, None], chosen] = True
        rows = rows[~(rows == observed).all(axis=1)]
        return np.vstack([observed, rows]), True
    if rng is None:
        raise ValueError(f"{count} labelings exceed max_exact={max_exact}: a seeded rng is needed")
    random = np.array([rng.permutation(observed) for _ in range(n_random - 1)])
    return np.vstack([observed, random]), False


def _position_effects(frame: pd.DataFrame, positions) -> np.ndarray:
    """(n_dyads, n_positions) indicators of both positions of each dyad."""
    index = {position: i for i, position in enumerate(positions)}
    effects = np.zeros((len(frame), len(index)))
    rows = np.arange(len(frame))
    effects[rows, frame["position_a"].map(index).to_numpy()] = 1.0
    effects[rows, frame["position_b"].map(index).to_numpy()] = 1.0
    return effects


def _covariates(frame: pd.DataFrame, positions, adjust_separation: bool) -> np.ndarray:
    """Intercept only for the raw contrast; position effects and separation for the adjusted one."""
    if not adjust_separation:
        return np.ones((len(frame), 1))
    return np.column_stack([_position_effects(frame, positions), frame["separation_m"].to_numpy(dtype=float)])


def _same_side_statistic(same: np.ndarray, y: np.ndarray, covariates: np.ndarray, studentise: bool) -> np.ndarray:
    """Same-side coefficient of y ~ covariates + same for each row of `same` (Frisch-Waugh-Lovell),
    or its classical t statistic."""
    projection = covariates @ np.linalg.pinv(covariates)
    same = same.astype(float)
    same_resid = same - same @ projection
    y_resid = y - projection @ y
    sxx = np.einsum("ij,ij->i", same_resid, same_resid)
    sxy = same_resid @ y_resid
    with np.errstate(invalid="ignore", divide="ignore"):
        beta = np.where(sxx > 1e-12, sxy / sxx, np.nan)
        if not studentise:
            return beta
        dof = len(y) - np.linalg.matrix_rank(covariates) - 1
        residual_variance = (y_resid @ y_resid - sxy * beta) / dof
        return beta / np.sqrt(residual_variance / sxx)


def _finite(frame: pd.DataFrame) -> pd.DataFrame:
    return frame[np.isfinite(frame["value"].to_numpy(dtype=float))]


def position_permutation(
    dyad_frame: pd.DataFrame,
    sides: pd.Series,
    adjust_separation: bool,
    rng=None,
    max_exact: int = MAX_EXACT_LABELINGS,
    n_random: int = N_RANDOM_LABELINGS,
) -> dict:
    """Exchange side labels between whole positions; the effect and its two-sided p.

    `sides` maps every position to a bool (its side). Dyads with a NaN value are dropped.
    `p_min` is the smallest p the test can give: the share of labelings that pair the
    positions as the observed one does (its mirror image at least, with equal sides), which
    tie with it whatever the data. With 3 positions a side it is 2 / 20 = 0.1: such a test
    cannot reject at 0.05.
    """
    frame = _finite(dyad_frame)
    labelings, exact = _labelings(sides, max_exact, n_random, rng)
    index = {position: i for i, position in enumerate(sides.index)}
    same = (
        labelings[:, frame["position_a"].map(index).to_numpy()]
        == labelings[:, frame["position_b"].map(index).to_numpy()]
    )
    y, covariates = frame["value"].to_numpy(dtype=float), _covariates(frame, sides.index, adjust_separation)
    effect = _same_side_statistic(same[:1], y, covariates, studentise=False)[0]
    statistic = _same_side_statistic(same, y, covariates, studentise=adjust_separation)
    observed = statistic[0]
    finite = statistic[np.isfinite(statistic)]
    p = float(np.mean(np.abs(finite) >= abs(observed) * (1 - 1e-9))) if np.isfinite(observed) else np.nan
    ties = (same == same[0]).all(axis=1) & np.isfinite(statistic)
    return {
        "effect": float(effect),
        "p_value": p,
        "p_min": float(ties.sum() / len(finite)) if np.isfinite(observed) else np.nan,
        "n_labelings": int(len(labelings)),
        "exact": exact,
        "n_dyads": int(len(frame)),
        "n_positions": int(len(sides)),
    }


def position_model(dyad_frame: pd.DataFrame, adjust_separation: bool, level: float = 0.95) -> dict:
    """Same-side coefficient beside crossed position effects (and separation): OLS, t test, CI.

    The same regression as the adjusted permutation's statistic, by Frisch-Waugh-Lovell."""
    frame = _finite(dyad_frame)
    positions = np.unique(np.concatenate([frame["position_a"], frame["position_b"]]))
    covariates = _position_effects(frame, positions)
    if adjust_separation:
        covariates = np.column_stack([covariates, frame["separation_m"].to_numpy(dtype=float)])
    y = frame["value"].to_numpy(dtype=float)
    same = frame["same_side"].to_numpy(dtype=bool)[None, :]
    df = len(y) - np.linalg.matrix_rank(covariates) - 1
    result = {
        "effect": np.nan,
        "se": np.nan,
        "statistic": np.nan,
        "df": np.nan,
        "p_value": np.nan,
        "ci95_low": np.nan,
        "ci95_high": np.nan,
        "n_dyads": int(len(frame)),
        "n_positions": int(len(positions)),
    }
    effect = _same_side_statistic(same, y, covariates, studentise=False)[0]
    if df < 1 or not np.isfinite(effect):
        return result
    # scipy.stats here and in `implied_df`: the jobs that read only this module's level and
    # `holm` (the robustness and clusterings tables) skip it and scipy.optimize, 0.8 s here.
    from scipy import stats

    t = _same_side_statistic(same, y, covariates, studentise=True)[0]
    se = effect / t if t != 0 and np.isfinite(t) else np.nan
    half = stats.t.ppf(0.5 + level / 2, df) * se
    return {
        **result,
        "effect": float(effect),
        "se": float(se),
        "statistic": float(t),
        "df": float(df),
        "p_value": float(2 * stats.t.sf(abs(t), df)) if np.isfinite(t) else np.nan,
        "ci95_low": float(effect - half),
        "ci95_high": float(effect + half),
    }


def paper_design_test(pair_values: pd.DataFrame, rng, n_per_side: int = PAPER_DESIGN_N) -> dict:
    """The paper's test as its text allows: Student t on a seeded draw of `n_per_side`
    same-side and opposite-side pair values (fewer if fewer exist)."""
    finite = _finite(pair_values)
    drawn = [
        group.iloc[np.sort(rng.choice(len(group), size=min(n_per_side, len(group)), replace=False))]
        for _, group in finite.groupby("same_side", sort=True)
    ]
    student = pair_tests(pd.concat(drawn) if drawn else finite)[0]
    return {key: value for key, value in student.items() if key != "test"}


def paper_design_spread(
    pair_values: pd.DataFrame, rng, n_draws: int = PAPER_DESIGN_DRAWS, n_per_side: int = PAPER_DESIGN_N
) -> dict:
    """The paper-design test over `n_draws` seeded draws of `n_per_side` same-side and
    opposite-side pair values each (fewer if fewer exist; every draw without replacement,
    the draws independent): the median and the 2.5 and 97.5 percentiles of Student t,
    and the share of draws whose two-sided p (either sign) is at most ALPHA. Where neither
    side has more values than a draw takes, every draw is all of them: one draw
    (`n_draws` 1). A draw with no variance on both sides has t +-inf and p 0 where the
    means differ (a rejection) and t NaN where they do not (no rejection); the percentiles
    are over the finite t alone (NaN where no draw has one). All NaN where a side has
    fewer than 2 values."""
    from scipy.stats import ttest_ind

    finite = _finite(pair_values)
    flags = finite["same_side"].to_numpy(dtype=bool)
    values = finite["value"].to_numpy(dtype=np.float64)
    same, opposite = values[flags], values[~flags]
    if max(same.size, opposite.size) <= n_per_side:
        n_draws = 1
    spread = {"n_draws": n_draws}
    if min(same.size, opposite.size) < 2:
        return spread | dict.fromkeys(SPREAD_COLUMNS[1:], np.nan)

    def draws(side: np.ndarray) -> np.ndarray:
        order = np.argsort(rng.random((n_draws, side.size)), axis=1)
        return side[order[:, : min(n_per_side, side.size)]]

    # a draw whose sides are constant has the t the docstring gives: no division warning
    # for it, nor scipy's warning that its variance is lost to cancellation
    with np.errstate(divide="ignore", invalid="ignore"), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Precision loss occurred", category=RuntimeWarning)
        t, p = ttest_ind(draws(same), draws(opposite), axis=1)
    finite_t = t[np.isfinite(t)]
    low, median, high = np.percentile(finite_t, [2.5, 50, 97.5]) if finite_t.size else (np.nan,) * 3
    return spread | {
        "draws_t_median": float(median),
        "draws_t_low": float(low),
        "draws_t_high": float(high),
        "draws_share_rejecting": float(np.mean(p <= ALPHA)),
    }


def implied_df(t: float, p: float) -> float:
    """Degrees of freedom at which a two-sided Student t test of |t| gives p; NaN where
    that df lies outside 1 to 1e5 (`implied_df_range` says on which side)."""
    df = _df_or_side(t, p)
    return df if np.isfinite(df) else np.nan


def _df_or_side(t: float, p: float) -> float:
    """`implied_df`, or -inf where p needs a df below 1 and inf where it needs one above
    1e5 (p falls as the df grows, at any t other than 0)."""
    if p <= 0:
        return math.inf
    if p >= 1:
        return -math.inf
    from scipy import optimize, stats

    def gap(log_df):
        return math.log(2 * stats.t.sf(abs(t), math.exp(log_df))) - math.log(p)

    low, high = math.log(1.0), math.log(1e5)
    if gap(high) > 0:
        return math.inf
    if gap(low) < 0:
        return -math.inf
    return float(math.exp(optimize.brentq(gap, low, high, xtol=1e-10)))


def printed_interval(text: str) -> tuple[float, float]:
    """The values a number printed as `text` stands for: half a unit of its last digit
    either side ("0.070": 0.0695 to 0.0705; "1.99e-6": 1.985e-6 to 1.995e-6)."""
    mantissa, _, exponent = str(text).strip().lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    half = 0.5 * 10.0 ** (int(exponent or 0) - decimals)
    value = float(text)
    return value - half, value + half


def implied_df_range(t_text: str, p_text: str) -> tuple[float, float]:
    """The lowest and highest `implied_df` of any t and p that print as `t_text` and
    `p_text`: at the corners of their `printed_interval`s, since the df falls as |t| grows
    and rises as p falls. A corner whose df lies below the search's 1 stands for 0 to 1,
    one above its 1e5 for 1e5 to inf, so the range always holds every df the printed
    values allow. A t that prints as 0 is refused: at |t| = 0 every df gives p = 1."""
    t_low, t_high = printed_interval(t_text)
    if t_low <= 0 <= t_high:
        raise ValueError(f"t {t_text!r} prints values of both signs or 0: no df follows from it")
    beyond = {-math.inf: (0.0, 1.0), math.inf: (1e5, math.inf)}
    corners = [_df_or_side(t, p) for t in (t_low, t_high) for p in printed_interval(p_text)]
    bounds = [beyond.get(df, (df, df)) for df in corners]
    return min(low for low, _ in bounds), max(high for _, high in bounds)


def implied_cohens_d(t: float, n_same: int, n_opposite: int) -> float:
    """Cohen's d that a two-sample Student t implies: t sqrt(1/n1 + 1/n2)."""
    return float(t * math.sqrt(1 / n_same + 1 / n_opposite))


def holm(p_values) -> np.ndarray:
    """Holm step-down adjusted p-values (NaN stays NaN and is not counted)."""
    p = np.asarray(p_values, dtype=float)
    adjusted = np.full_like(p, np.nan)
    finite = np.flatnonzero(np.isfinite(p))
    order = finite[np.argsort(p[finite], kind="stable")]
    m = len(order)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted


# ----------------------------------------------------------------- one experiment's table

TEST_COLUMNS = [
    "probe_set",
    "condition",
    "metric",
    "test",
    "n_same",
    "n_opposite",
    "n_positions",
    "effect",
    "ci95_low",
    "ci95_high",
    "statistic",
    "df",
    "p_value",
    "cohens_d",
    "n_labelings",
    "p_min",
    *SPREAD_COLUMNS,
]

# The columns of an experiment's tests table, and of tables/wall_tests.csv before the paper's.
EXPERIMENT_TEST_COLUMNS = ["experiment", "probe_set", "probe_role", "condition", "primary"] + [
    c for c in TEST_COLUMNS if c not in ("probe_set", "condition")
]


def pair_tests(values: pd.DataFrame) -> list[dict]:
    """The paper's test on every pair (Student) and Welch's, of one metric, as rows."""
    wide = same_vs_opposite_tests(values).iloc[0]
    return [
        {
            "test": f"pair_{test}",
            "n_same": int(wide["n_same"]),
            "n_opposite": int(wide["n_opposite"]),
            "effect": wide["mean_same"] - wide["mean_opposite"],
            "ci95_low": wide[f"ci95_low_{test}"],
            "ci95_high": wide[f"ci95_high_{test}"],
            "statistic": wide[f"t_{test}"],
            "df": wide[f"df_{test}"],
            "p_value": wide[f"p_{test}"],
            "cohens_d": wide["cohens_d"],
        }
        for test in ("student", "welch")
    ]


def position_tests(dyad_frame: pd.DataFrame, sides: pd.Series, rng) -> list[dict]:
    """Position-level tests of one metric: the permutation of the raw contrast, and the
    separation-adjusted permutation and model."""
    finite = _finite(dyad_frame)
    flag = finite["same_side"].to_numpy(dtype=bool)
    counts = {
        "n_same": int(flag.sum()),
        "n_opposite": int((~flag).sum()),
        "n_positions": int(len(sides)),
        "cohens_d": cohens_d(finite["value"].to_numpy()[flag], finite["value"].to_numpy()[~flag]),
    }
    rows = []
    for test, adjust in (("position_permutation", False), ("position_permutation_adjusted", True)):
        result = position_permutation(dyad_frame, sides, adjust, rng)
        rows.append(
            {
                **counts,
                "test": test,
                "effect": result["effect"],
                "p_value": result["p_value"],
                "n_labelings": result["n_labelings"],
                "p_min": result["p_min"],
            }
        )
    model = position_model(dyad_frame, adjust_separation=True)
    rows.append(
        {
            **counts,
            "test": "position_model_adjusted",
            **{k: model[k] for k in ("effect", "ci95_low", "ci95_high", "statistic", "df", "p_value")},
        }
    )
    return rows


def change_values(before: pd.DataFrame, after: pd.DataFrame) -> pd.DataFrame:
    """Pair values after minus before, pair by pair (the probes stand at the same poses)."""
    keys = ["obs_id_a", "obs_id_b", "heading", "same_side", "metric"]
    merged = before[keys + ["value"]].merge(
        after[keys + ["value"]],
        on=keys,
        suffixes=("_before", "_after"),
        how="outer",
        validate="one_to_one",
        indicator=True,
    )
    if (merged["_merge"] != "both").any():
        raise ValueError("before and after probe pairs differ: the probe sets must be the same poses")
    return merged.assign(value=merged["value_after"] - merged["value_before"])[keys + ["value"]]


def condition_tests(
    values: pd.DataFrame, probes: pd.DataFrame, paper_rng=None, permutation_rng=None, spread_rng=None
) -> pd.DataFrame:
    """Every test of one probe set in one condition (or change), one row per metric and test.

    `paper_rng` adds the paper-design test (a seeded 20 + 20 draw) and `spread_rng` its
    spread over many draws, in the same row; `permutation_rng` draws labelings where there
    are too many to enumerate.
    """
    sides = position_sides(probes)
    dyad_frame = dyads(values, probes)
    rows = []
    for metric in pd.unique(values["metric"]):
        metric_values = values[values["metric"] == metric]
        tests = pair_tests(metric_values)
        if paper_rng is not None:
            paper = {"test": "paper_design", **paper_design_test(metric_values, paper_rng)}
            if spread_rng is not None:
                paper |= paper_design_spread(metric_values, spread_rng)
            tests.append(paper)
        tests += position_tests(dyad_frame[dyad_frame["metric"] == metric], sides, permutation_rng)
        rows += [{"metric": metric, "n_positions": int(len(sides)), **test} for test in tests]
    frame = pd.DataFrame(rows)
    return frame.reindex(columns=[c for c in TEST_COLUMNS if c not in ("probe_set", "condition")])


PROBE_ROLES = ("paper", "inference")  # the paper's probe set; the denser set for inference


def wall_experiment(name: str, observed: dict, probe_sets: dict, primary: str, seed: int, sources: dict):
    """Pair similarities and every wall test of one experiment, per probe set and condition.

    `observed` maps a probe role (`PROBE_ROLES`) to {condition: (probes, obs_ids,
    activations)} for the conditions `before` and, in a change experiment, `after`;
    `probe_sets` maps a role to its probe set's name. The paper's probe set gets the
    pair-level tests and the paper-design test; the inference set the same and the
    position-level tests. A change experiment adds the condition `change`: after minus
    before, pair by pair. `primary` is the condition the paper reports.

    `sources` names what each condition's activations are (the cells and the arena the
    probes are rendered in). The random draws are keyed by it, not by the experiment, so
    two experiments on the same data (the walled arena before its wall is removed, and the
    walled arena itself) draw the same pairs and report the same tests.
    """
    values, tests = [], []
    for role in PROBE_ROLES:
        by_condition = {
            condition: (probes, side_similarity(side_pairs(probes), obs_ids, activations))
            for condition, (probes, obs_ids, activations) in observed[role].items()
        }
        if len(by_condition) == 2:
            by_condition["change"] = (
                by_condition["before"][0],
                change_values(by_condition["before"][1], by_condition["after"][1]),
            )
        probe_set = probe_sets[role]
        for condition, (probes, condition_values) in by_condition.items():
            source = f"{sources['before']} -> {sources['after']}" if condition == "change" else sources[condition]
            table = condition_tests(
                condition_values,
                probes,
                paper_rng=stream(seed, "paper_design", source) if role == "paper" else None,
                permutation_rng=stream(seed, "permutation", source, probe_set),
                spread_rng=stream(seed, "paper_design_spread", source) if role == "paper" else None,
            )
            tests.append(table.assign(probe_set=probe_set, probe_role=role, condition=condition))
            if condition != "change":
                values.append(condition_values.assign(probe_set=probe_set, condition=condition))
    tests = pd.concat(tests, ignore_index=True)
    tests.insert(0, "experiment", name)
    tests["primary"] = tests["condition"] == primary
    values = pd.concat(values, ignore_index=True)
    front = ["probe_set", "condition"]
    return values[front + [c for c in values.columns if c not in front]], tests[EXPERIMENT_TEST_COLUMNS]
