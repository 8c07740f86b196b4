"""The claim rules on table fixtures: every rule has a case that holds and one that fails
(the wall rule's are in test_claims_walls.py), and cases it cannot judge say so."""

from __future__ import annotations

import itertools

import pandas as pd
import pytest
import yaml

from conftest import REPO
from vpce.analysis.claims import RULES, check_claims

KS = (10, 20, 100, 500)
GROUPINGS = ("Close-Same", "Close-Different", "Distant-Same", "Distant-Different")


def quality_table(**columns) -> pd.DataFrame:
    """One arena, both methods, four k; `columns[metric][method]` lists the values by k."""
    rows = []
    for method in ("multimodal", "cnn"):
        for i, k in enumerate(KS):
            row = {
                "arena": "open",
                "method": method,
                "k": k,
                "silhouette": 0.1,
                "davies_bouldin": 2.0,
                "calinski_harabasz": 100.0,
            }
            row.update({metric: values[method][i] for metric, values in columns.items()})
            rows.append(row)
    return pd.DataFrame(rows)


def spatial_table(similarity) -> pd.DataFrame:
    """Table 2 reference rows: `similarity(method, k, grouping)` is the cosine and Pearson
    mean; the Euclidean mean is 1 minus it (more similar, smaller distance)."""
    rows = []
    for method, k, grouping in itertools.product(("multimodal", "cnn"), KS, GROUPINGS):
        value = similarity(method, k, grouping)
        for metric in ("cosine", "pearson", "euclidean"):
            rows.append(
                {
                    "arena": "open",
                    "method": method,
                    "k": k,
                    "grouping": grouping,
                    "metric": metric,
                    "pairs": "reference",
                    "mean": 1 - value if metric == "euclidean" else value,
                    "n": 200,
                }
            )
    return pd.DataFrame(rows)


def verdicts(check: dict, quality=None, spatial=None) -> list:
    published = {"alpha": 0.05, "claims": [{"id": "c", "text": "claim", "check": check}]}
    quality = quality if quality is not None else quality_table()
    spatial = spatial if spatial is not None else spatial_table(lambda m, k, g: 0.5)
    table = check_claims(published, quality, spatial, pd.DataFrame())
    return table["reproduced"].tolist()


def by_method(multimodal, cnn):
    return {"multimodal": list(multimodal), "cnn": list(cnn)}


def test_every_shipped_claim_names_a_known_rule():
    published = yaml.safe_load((REPO / "resources/paper/published.yaml").read_text())
    assert {claim["check"]["rule"] for claim in published["claims"]} <= set(RULES)


def test_an_unknown_rule_is_an_error():
    with pytest.raises(ValueError, match="unknown check rule 'nope'"):
        verdicts({"rule": "nope"})


@pytest.mark.parametrize("cnn, expected", [((0.05, 0.05, 0.05, 0.05), True), ((0.05, 0.3, 0.05, 0.05), False)])
def test_method_better_at_every_k(cnn, expected):
    quality = quality_table(silhouette=by_method((0.2, 0.2, 0.2, 0.2), cnn))
    check = {"rule": "method_better_at_every_k", "metric": "silhouette", "better": "higher", "winner": "multimodal"}
    assert verdicts(check, quality) == [expected]


def test_method_better_needs_both_methods():
    quality = quality_table()
    quality = quality[quality["method"] == "multimodal"]
    check = {"rule": "method_better_at_every_k", "metric": "silhouette", "better": "higher", "winner": "multimodal"}
    assert verdicts(check, quality) == [None]


@pytest.mark.parametrize("cnn, expected", [((0.1, 0.2, 0.3, 0.4), True), ((0.1, 0.5, 0.3, 0.4), False)])
def test_extreme_at_largest_k(cnn, expected):
    quality = quality_table(silhouette=by_method((0.1, 0.2, 0.3, 0.4), cnn))
    assert verdicts({"rule": "extreme_at_largest_k", "metric": "silhouette", "extreme": "max"}, quality) == [expected]


@pytest.mark.parametrize("cnn, expected", [((400, 300, 200, 100), True), ((400, 300, 300, 100), False)])
def test_monotone_in_k_is_strict(cnn, expected):
    quality = quality_table(calinski_harabasz=by_method((40, 30, 20, 10), cnn))
    check = {"rule": "monotone_in_k", "metric": "calinski_harabasz", "direction": "decreasing"}
    assert verdicts(check, quality) == [expected]


def test_grouping_is_best_holds_and_fails():
    check = {"rule": "grouping_is_best", "grouping": "Close-Same"}
    best = {"Close-Same": 0.9, "Close-Different": 0.6, "Distant-Same": 0.5, "Distant-Different": 0.2}
    assert verdicts(check, spatial=spatial_table(lambda m, k, g: best[g])) == [True]
    # One model where Distant-Same beats Close-Same in every metric (Euclidean included).
    swapped = spatial_table(lambda m, k, g: 0.95 if (m, k, g) == ("cnn", 100, "Distant-Same") else best[g])
    assert verdicts(check, spatial=swapped) == [False]


def test_grouping_is_best_without_references_is_not_judged():
    spatial = spatial_table(lambda m, k, g: 0.5)
    spatial["mean"] = float("nan")
    assert verdicts({"rule": "grouping_is_best", "grouping": "Close-Same"}, spatial=spatial) == [None]


def test_gap_larger_for_method():
    check = {
        "rule": "gap_larger_for_method",
        "method": "cnn",
        "other": "multimodal",
        "metric": "cosine",
        "high": "Close-Same",
        "low": "Distant-Different",
        "ks": [10, 20],
    }

    def gaps(cnn_gap, multimodal_gap):
        def similarity(method, k, grouping):
            gap = cnn_gap if method == "cnn" else multimodal_gap
            return {"Close-Same": 0.5 + gap, "Distant-Different": 0.5}.get(grouping, 0.5)

        return spatial_table(similarity)

    assert verdicts(check, spatial=gaps(0.4, 0.1)) == [True]
    assert verdicts(check, spatial=gaps(0.1, 0.4)) == [False]
    assert verdicts({**check, "ks": [7]}, spatial=gaps(0.4, 0.1)) == [None]
