"""Paper versus this run: side-by-side tables and a check of each claim of the paper's text.

The published numbers and the claims live as data in `resources/paper/published.yaml`;
this module only knows the rules a claim can name (`check.rule`) and applies them to the
pipeline's own tables.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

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
                rows.append({"k": entry["k"], "grouping": entry["grouping"], "method": method, "metric": metric, "paper": value})
    paper = pd.DataFrame(rows)
    mine = ours[ours["pairs"] == "reference"].rename(columns={"mean": "this_run", "n": "n_references"})
    merged = mine.merge(paper, on=["method", "k", "grouping", "metric"], how="left")
    return merged[["arena", "method", "k", "grouping", "metric", "paper", "this_run", "n_references"]]


def compare_wall_tests(ours: pd.DataFrame, published: dict) -> pd.DataFrame:
    """The paper's t-tests beside ours (primary condition, Student and Welch)."""
    paper = pd.DataFrame(published["wall_tests"]).rename(columns={"t": "paper_t", "p": "paper_p"})
    mine = ours[ours["primary"]][["experiment", "condition", "metric", "t_student", "p_student", "t_welch", "p_welch", "n_same", "n_opposite"]]
    return paper.merge(mine, on=["experiment", "metric"], how="left")


def check_claims(published: dict, quality: pd.DataFrame, spatial: pd.DataFrame, wall_tests: pd.DataFrame) -> pd.DataFrame:
    """One row per claim (and arena where the claim is about one arena's tables)."""
    alpha = published["alpha"]
    rows = []
    for claim in published["claims"]:
        check = dict(claim["check"])
        rule = check.pop("rule")
        if rule not in RULES:
            raise ValueError(f"claim {claim['id']!r}: unknown check rule {rule!r}; known: {', '.join(RULES)}")
        for scope, reproduced, evidence in RULES[rule](quality, spatial, wall_tests, alpha=alpha, **check):
            rows.append({"claim": claim["id"], "text": claim["text"], "scope": scope, "reproduced": reproduced, "evidence": evidence})
    return pd.DataFrame(rows, columns=["claim", "text", "scope", "reproduced", "evidence"])


def _by_arena(table: pd.DataFrame):
    for arena, group in table.groupby("arena", sort=True):
        yield arena, group


def _method_better_at_every_k(quality, spatial, wall_tests, *, alpha, metric, better, winner):
    for arena, group in _by_arena(quality):
        wide = group.pivot(index="k", columns="method", values=metric)
        if winner not in wide or len(wide.columns) < 2:
            yield arena, None, f"needs both methods; have {list(wide.columns)}"
            continue
        others = wide.drop(columns=winner)
        wins = (wide[winner].to_numpy()[:, None] > others.to_numpy()) if better == "higher" else (
            wide[winner].to_numpy()[:, None] < others.to_numpy()
        )
        evidence = "; ".join(f"k={k}: " + ", ".join(f"{m}={wide.loc[k, m]:.4g}" for m in wide.columns) for k in wide.index)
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


def _primary(wall_tests, experiment):
    rows = wall_tests[(wall_tests["experiment"] == experiment) & wall_tests["primary"]]
    return rows.set_index("metric")


def _significant_difference(quality, spatial, wall_tests, *, alpha, experiment):
    rows = _primary(wall_tests, experiment)
    if rows.empty:
        yield experiment, None, "experiment not in this run"
        return
    cosine, euclidean = rows.loc["cosine"], rows.loc["euclidean"]
    ok = bool(cosine["t_student"] > 0 and cosine["p_student"] < alpha and euclidean["t_student"] < 0 and euclidean["p_student"] < alpha)
    yield experiment, ok, _test_evidence(rows)


def _not_significant(quality, spatial, wall_tests, *, alpha, experiment):
    rows = _primary(wall_tests, experiment)
    if rows.empty:
        yield experiment, None, "experiment not in this run"
        return
    ok = bool(rows.loc["cosine", "p_student"] >= alpha and rows.loc["euclidean", "p_student"] >= alpha)
    yield experiment, ok, _test_evidence(rows)


def _test_evidence(rows) -> str:
    return "; ".join(
        f"{metric}: t={rows.loc[metric, 't_student']:.3f}, p={rows.loc[metric, 'p_student']:.3g}"
        for metric in ("cosine", "euclidean")
    )


RULES = {
    "method_better_at_every_k": _method_better_at_every_k,
    "extreme_at_largest_k": _extreme_at_largest_k,
    "monotone_in_k": _monotone_in_k,
    "grouping_is_best": _grouping_is_best,
    "gap_larger_for_method": _gap_larger_for_method,
    "significant_difference": _significant_difference,
    "not_significant": _not_significant,
}
