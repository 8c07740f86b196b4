"""Paper versus this run: side-by-side tables and a check of each claim of the paper's text.

The published numbers and the claims live as data in `resources/paper/published.yaml`;
this module only knows the rules a claim can name (`check.rule`) and applies them to the
pipeline's own tables.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vpce.analysis.wall_statistics import (
    PAPER_DESIGN_N,
    SPREAD_COLUMNS,
    holm,
    implied_cohens_d,
    implied_df,
    implied_df_range,
)
from vpce.validation import load_schema, validate_document

HIGHER_IS_SIMILAR = {"cosine": True, "pearson": True, "euclidean": False}


def compare_table1(ours: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Table 1 side by side: one row per arena, method, k and metric."""
    paper = pd.DataFrame(published["table1"]).melt(id_vars=["k", "method"], var_name="metric", value_name="paper")
    mine = ours.melt(
        id_vars=["arena", "method", "k"],
        value_vars=["silhouette", "davies_bouldin", "calinski_harabasz"],
        var_name="metric",
        value_name="this_run",
    )
    merged = mine.merge(paper, on=["method", "k", "metric"], how="left")
    return merged[["arena", "method", "k", "metric", "paper", "this_run"]]


def compare_table2(ours: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Table 2 side by side (reference-to-member averages, which is what the paper reports)."""
    rows = []
    for entry in published["table2"]:
        for method in ("cnn", "multimodal"):
            for metric, value in entry[method].items():
                rows.append(
                    {"k": entry["k"], "grouping": entry["grouping"], "method": method, "metric": metric, "paper": value}
                )
    paper = pd.DataFrame(rows)
    mine = ours[ours["pairs"] == "reference"].rename(columns={"mean": "this_run", "n": "n_references"})
    merged = mine.merge(paper, on=["method", "k", "grouping", "metric"], how="left")
    return merged[["arena", "method", "k", "grouping", "metric", "paper", "this_run", "n_references"]]


def paper_wall_tests(published: dict) -> pd.DataFrame:
    """The paper's t-tests with what they imply: df of the t reference that gives the
    published p, the range of that df over the t and p that print as published (the
    paper's rounding), and Cohen's d for 20 + 20 values (the design the df points to). The
    t and p must be text as printed (`vpce/schemas/published.schema.yaml`)."""
    validate_document(published, load_schema("published"), "published values", ValueError)
    printed = pd.DataFrame(published["wall_tests"])
    paper = printed.assign(t=printed["t"].astype(float), p=printed["p"].astype(float))
    paper = paper.rename(columns={"t": "paper_t", "p": "paper_p"})
    paper["paper_implied_df"] = [implied_df(t, p) for t, p in zip(paper["paper_t"], paper["paper_p"], strict=True)]
    ranges = [implied_df_range(t, p) for t, p in zip(printed["t"], printed["p"], strict=True)]
    paper["paper_implied_df_low"], paper["paper_implied_df_high"] = zip(*ranges, strict=True)
    paper["paper_d"] = [implied_cohens_d(t, PAPER_DESIGN_N, PAPER_DESIGN_N) for t in paper["paper_t"]]
    return paper


def with_paper_effects(tests: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Our wall tests, with the paper's t, p and implied d beside every test of the paper's
    probe set in the condition the paper tests."""
    paper = paper_wall_tests(published)[["experiment", "metric", "paper_t", "paper_p", "paper_d"]]
    merged = tests.merge(paper, on=["experiment", "metric"], how="left")
    beside = (merged["probe_role"] == "paper") & merged["primary"].astype(bool)
    merged.loc[~beside, ["paper_t", "paper_p", "paper_d"]] = np.nan
    return merged


def compare_wall_tests(ours: pd.DataFrame, published: dict) -> pd.DataFrame:
    """The paper's t-tests beside ours on the paper's probe set and condition: the test on
    every pair, and the paper's design (a seeded 20 + 20 draw, and its spread over many
    draws), with effect sizes."""
    paper = paper_wall_tests(published)
    mine = ours[
        (ours["probe_role"] == "paper")
        & ours["primary"].astype(bool)
        & ours["test"].isin(["pair_student", "paper_design"])
    ]
    # a wall tests table written before the spread existed gets its columns empty; a
    # missing core column still raises
    columns = ["experiment", "condition", "metric", "test", "statistic", "p_value", "cohens_d", "n_same", "n_opposite"]
    mine = pd.concat([mine[columns], mine.reindex(columns=SPREAD_COLUMNS)], axis=1)
    return paper.merge(mine, on=["experiment", "metric"], how="left")


def check_claims(
    published: dict, quality: pd.DataFrame, spatial: pd.DataFrame, wall_tests: pd.DataFrame
) -> pd.DataFrame:
    """One row per claim (and arena where the claim is about one arena's tables).

    The wall claims (rule `wall_effect`) form one family: their primary endpoints'
    p-values are Holm-adjusted together before any of them is judged.
    """
    alpha = published["alpha"]
    holm_p = _holm_wall_endpoints(published["claims"], wall_tests)
    rows = []
    for claim in published["claims"]:
        check = dict(claim["check"])
        rule = check.pop("rule")
        if rule not in RULES:
            raise ValueError(f"claim {claim['id']!r}: unknown check rule {rule!r}; known: {', '.join(RULES)}")
        if rule == "wall_effect":
            check["holm_p"] = holm_p[claim["id"]]
        for scope, reproduced, evidence in RULES[rule](quality, spatial, wall_tests, alpha=alpha, **check):
            rows.append(
                {
                    "claim": claim["id"],
                    "text": claim["text"],
                    "scope": scope,
                    "reproduced": reproduced,
                    "evidence": evidence,
                }
            )
    return pd.DataFrame(rows, columns=["claim", "text", "scope", "reproduced", "evidence"])


def _endpoint_rows(
    wall_tests: pd.DataFrame, experiment: str, condition: str, endpoint: dict, test_key: str
) -> pd.DataFrame:
    rows = wall_tests[
        (wall_tests["experiment"] == experiment)
        & (wall_tests["condition"] == condition)
        & (wall_tests["probe_role"] == endpoint["probe_role"])
        & (wall_tests["test"] == endpoint[test_key])
    ]
    return rows.set_index("metric")


def _holm_wall_endpoints(claims: list[dict], wall_tests: pd.DataFrame) -> dict:
    """{claim id: {metric: Holm-adjusted p}} over every metric of every wall claim's endpoint."""
    keys, p_values = [], []
    for claim in claims:
        check = claim["check"]
        if check["rule"] != "wall_effect":
            continue
        rows = _endpoint_rows(wall_tests, check["experiment"], check["condition"], check["endpoint"], "test")
        for metric in check["endpoint"]["metrics"]:
            keys.append((claim["id"], metric))
            p_values.append(rows.loc[metric, "p_value"] if metric in rows.index else np.nan)
    adjusted = holm(p_values) if p_values else []
    out = {claim["id"]: {} for claim in claims}
    for (claim_id, metric), p in zip(keys, adjusted, strict=True):
        out[claim_id][metric] = float(p)
    return out


_EXPECTED_SIGN = {"separates": 1.0, "increase": 1.0, "decrease": -1.0}


def _wall_effect(quality, spatial, wall_tests, *, alpha, experiment, condition, direction, endpoint, holm_p):
    """Direction, Holm-adjusted position-level p < alpha, and a 95 % CI that excludes 0,
    for every metric of the endpoint. Same-minus-opposite effects are > 0 for a separating
    wall in similarities and < 0 in Euclidean distance; `increase`/`decrease` is the
    before-to-after change of that separation."""
    tests = _endpoint_rows(wall_tests, experiment, condition, endpoint, "test")
    intervals = _endpoint_rows(wall_tests, experiment, condition, endpoint, "interval")
    if tests.empty or intervals.empty:
        yield (
            experiment,
            None,
            f"{endpoint['test']} / {endpoint['interval']} of condition {condition!r} not in this run",
        )
        return
    verdicts, notes = [], []
    for metric in endpoint["metrics"]:
        sign = _EXPECTED_SIGN[direction] * (1.0 if HIGHER_IS_SIMILAR[metric] else -1.0)
        effect, low, high = intervals.loc[metric, ["effect", "ci95_low", "ci95_high"]]
        p, p_adjusted = tests.loc[metric, "p_value"], holm_p.get(metric, np.nan)
        excludes_zero = bool(low > 0) if sign > 0 else bool(high < 0)
        verdicts.append(bool(np.sign(effect) == sign and p_adjusted < alpha and excludes_zero))
        notes.append(
            f"{metric}: {condition} effect {effect:.4g} [95% CI {low:.4g}, {high:.4g}], "
            f"{endpoint['test']} p={p:.3g} (Holm {p_adjusted:.3g})"
        )
    if condition == "change":
        after = wall_tests[
            (wall_tests["experiment"] == experiment)
            & (wall_tests["condition"] == "after")
            & (wall_tests["probe_role"] == "paper")
            & (wall_tests["test"] == "pair_student")
        ].set_index("metric")
        notes.append(
            "after, the paper's pair-level test: "
            + ", ".join(
                f"{metric} t={after.loc[metric, 'statistic']:.3f}, p={after.loc[metric, 'p_value']:.3g}"
                for metric in endpoint["metrics"]
                if metric in after.index
            )
        )
    yield experiment, all(verdicts), "; ".join(notes)


def _by_arena(table: pd.DataFrame):
    yield from table.groupby("arena", sort=True)


def _method_better_at_every_k(quality, spatial, wall_tests, *, alpha, metric, better, winner):
    for arena, group in _by_arena(quality):
        wide = group.pivot(index="k", columns="method", values=metric)
        if winner not in wide or len(wide.columns) < 2:
            yield arena, None, f"needs both methods; have {list(wide.columns)}"
            continue
        others = wide.drop(columns=winner)
        wins = (
            (wide[winner].to_numpy()[:, None] > others.to_numpy())
            if better == "higher"
            else (wide[winner].to_numpy()[:, None] < others.to_numpy())
        )
        evidence = "; ".join(
            f"k={k}: " + ", ".join(f"{m}={wide.loc[k, m]:.4g}" for m in wide.columns) for k in wide.index
        )
        yield arena, bool(wins.all()), evidence


def _extreme_at_largest_k(quality, spatial, wall_tests, *, alpha, metric, extreme):
    for arena, group in _by_arena(quality):
        verdicts, notes = [], []
        for method, rows in group.groupby("method"):
            rows = rows.sort_values("k")
            best = rows["k"].iloc[int(np.argmax(rows[metric]) if extreme == "max" else np.argmin(rows[metric]))]
            verdicts.append(best == rows["k"].max())
            notes.append(f"{method}: {extreme} at k={best}")
        yield arena, all(verdicts), "; ".join(notes)


def _monotone_in_k(quality, spatial, wall_tests, *, alpha, metric, direction):
    for arena, group in _by_arena(quality):
        verdicts, notes = [], []
        for method, rows in group.groupby("method"):
            values = rows.sort_values("k")[metric].to_numpy()
            steps = np.diff(values)
            verdicts.append(bool(np.all(steps < 0) if direction == "decreasing" else np.all(steps > 0)))
            notes.append(f"{method}: " + ", ".join(f"{v:.4g}" for v in values))
        yield arena, all(verdicts), "; ".join(notes)


def _grouping_is_best(quality, spatial, wall_tests, *, alpha, grouping):
    reference = spatial[spatial["pairs"] == "reference"]
    for arena, group in _by_arena(reference):
        failures, missing = [], []
        for (method, k, metric), rows in group.groupby(["method", "k", "metric"]):
            rows = rows.dropna(subset=["mean"])
            if grouping not in set(rows["grouping"]) or len(rows) < 2:
                missing.append(f"{method} k={k} {metric}")
                continue
            pick = rows.loc[rows["mean"].idxmax() if HIGHER_IS_SIMILAR[metric] else rows["mean"].idxmin(), "grouping"]
            if pick != grouping:
                failures.append(f"{method} k={k} {metric}: {pick} is most similar")
        if missing and not failures:
            yield arena, None, "no usable references for: " + "; ".join(missing)
            continue
        yield arena, not failures, "; ".join(failures) or f"{grouping} most similar in every method, k and metric"


def _gap_larger_for_method(quality, spatial, wall_tests, *, alpha, method, other, metric, high, low, ks):
    reference = spatial[(spatial["pairs"] == "reference") & (spatial["metric"] == metric)]
    for arena, group in _by_arena(reference):
        present = [k for k in ks if k in set(group["k"])]
        if not present:
            yield arena, None, f"none of k = {ks} in this run"
            continue
        verdicts, notes = [], []
        for k in present:
            means = group[group["k"] == k].set_index(["method", "grouping"])["mean"]
            gap = {m: means.get((m, high), np.nan) - means.get((m, low), np.nan) for m in (method, other)}
            verdicts.append(bool(gap[method] > gap[other]))
            notes.append(f"k={k}: {method} gap {gap[method]:.4f}, {other} gap {gap[other]:.4f}")
        yield arena, all(verdicts), "; ".join(notes)


RULES = {
    "method_better_at_every_k": _method_better_at_every_k,
    "extreme_at_largest_k": _extreme_at_largest_k,
    "monotone_in_k": _monotone_in_k,
    "grouping_is_best": _grouping_is_best,
    "gap_larger_for_method": _gap_larger_for_method,
    "wall_effect": _wall_effect,
}
