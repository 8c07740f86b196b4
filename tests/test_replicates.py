"""Across-seed summaries: mean and t-interval per row for a measurement (a p-value, a seed's
interval bound, the paper's numbers and text otherwise), claims counted per seed."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from vpce.analysis.replicates import summarise, summarise_breaking_strengths, summarise_claims, summarise_verdicts


def test_mean_and_t_interval_per_key():
    frames = [
        pd.DataFrame({"method": ["a", "b"], "k": [10, 10], "score": [1.0, 5.0]}),
        pd.DataFrame({"method": ["a", "b"], "k": [10, 10], "score": [2.0, 7.0]}),
        pd.DataFrame({"method": ["a", "b"], "k": [10, 10], "score": [3.0, 9.0]}),
    ]
    summary = summarise(frames, [1, 2, 3], ["method", "k"]).set_index("method")
    assert summary.loc["a", "score"] == pytest.approx(2.0)
    half = stats.t.ppf(0.975, 2) * 1.0 / np.sqrt(3)
    assert summary.loc["a", "score_ci95_low"] == pytest.approx(2.0 - half)
    assert summary.loc["b", "score_ci95_high"] == pytest.approx(7.0 + 2 * half)
    assert (summary["n_seeds"] == 3).all()


def test_p_values_intervals_and_the_papers_numbers_are_not_averaged_as_measurements():
    """A p-value gives its median and how many seeds are at most 0.05 (the level every
    verdict reads it at); a seed's own interval bound its mean alone; the paper's numbers and
    text pass through (empty where the seeds disagree); the columns are the same with one
    seed as with three; and a table with its header alone gets the p-value and interval
    columns it would have with rows."""

    def seed(p, low, note, untested=np.nan):
        return pd.DataFrame(
            {
                "test": ["t"],
                "effect": [0.5],
                "ci95_low": [low],
                "draws_t_high": [low + 1],
                "p_value": [p],
                "walls_cosine_p_position": [p],
                "chance_p": [untested],
                "paper_p": [0.07],
                "mechanism": ["kwta"],
                "note": [note],
            }
        )

    frames = [seed(0.01, 0.1, "a"), seed(0.2, 0.3, "a"), seed(0.05, 0.2, "b")]
    summary = summarise(frames, [1, 2, 3], ["test"])
    row = summary.iloc[0]
    assert row["p_value_median"] == pytest.approx(0.05) and row["p_value_n_at_most_0.05"] == 2
    assert row["walls_cosine_p_position_n_at_most_0.05"] == 2 and "walls_cosine_p_position_ci95_low" not in row
    assert "p_value" not in row and "p_value_ci95_low" not in row
    assert np.isnan(row["chance_p_n_at_most_0.05"]), "no seed has a p-value: not 'none significant'"
    assert row["ci95_low"] == pytest.approx(0.2) and "ci95_low_ci95_low" not in row
    assert row["draws_t_high"] == pytest.approx(1.2) and "draws_t_high_ci95_low" not in row
    assert row["paper_p"] == 0.07 and "paper_p_ci95_low" not in row
    assert row["mechanism"] == "kwta" and pd.isna(row["note"])
    assert "effect_ci95_low" in row
    assert list(summarise(frames[:1], [1], ["test"]).columns) == list(summary.columns)
    header_only = pd.read_csv(io.StringIO(",".join(frames[0].columns) + "\n"))  # every column reads as text
    empty = summarise([header_only, header_only], [1, 2], ["test"])
    assert empty.empty and {"p_value_median", "p_value_n_at_most_0.05", "ci95_low", "effect_ci95_low"} <= set(empty)
    assert not {"p_value", "ci95_low_ci95_low"} & set(empty)


def test_one_seed_has_no_interval():
    summary = summarise([pd.DataFrame({"m": ["a"], "x": [0.5]})], [4], ["m"])
    assert summary["x"].iloc[0] == 0.5 and np.isnan(summary["x_ci95_low"].iloc[0])


def test_missing_key_is_named():
    with pytest.raises(KeyError, match="grouping"):
        summarise([pd.DataFrame({"m": ["a"], "x": [1.0]})], [1], ["m", "grouping"])


def test_rows_with_empty_keys_are_kept():
    frames = [pd.DataFrame({"decoder": ["raw"], "k": [np.nan], "error": [e]}) for e in (1.0, 3.0)]
    summary = summarise(frames, [1, 2], ["decoder", "k"])
    assert len(summary) == 1 and summary["error"].iloc[0] == pytest.approx(2.0)


def test_claims_counted_per_seed():
    frames = [
        pd.DataFrame(
            {"claim": ["c1", "c2"], "text": ["t1", "t2"], "scope": ["open", "open"], "reproduced": [True, None]}
        ),
        pd.DataFrame(
            {"claim": ["c1", "c2"], "text": ["t1", "t2"], "scope": ["open", "open"], "reproduced": [False, None]}
        ),
    ]
    summary = summarise_claims(frames, [1, 2]).set_index("claim")
    assert summary.loc["c1", ["n_seeds", "n_testable", "n_reproduced"]].tolist() == [2, 2, 1]
    assert summary.loc["c2", ["n_testable", "n_reproduced"]].tolist() == [0, 0]


def test_verdicts_are_counted_per_row_key_across_seeds():
    def seed(verdicts):
        return pd.DataFrame({"clustering": ["gmm", "motion"], "baseline": "kmeans", "verdict": verdicts})

    frames = [seed(["better", "worse"]), seed(["better", "no difference"]), seed(["no difference", "worse"])]
    summary = summarise_verdicts(frames, [1, 2, 3], ["clustering", "baseline"], ["better", "worse", "no difference"])
    assert summary.to_dict("records") == [
        {"clustering": "gmm", "baseline": "kmeans", "n_seeds": 3, "n_better": 2, "n_worse": 0, "n_no_difference": 1},
        {"clustering": "motion", "baseline": "kmeans", "n_seeds": 3, "n_better": 0, "n_worse": 2, "n_no_difference": 1},
    ]
    with pytest.raises(ValueError, match=r"verdicts \['maybe'\] are none of"):
        summarise_verdicts([seed(["better", "maybe"])], [1], ["clustering"], ["better", "worse", "no difference"])


def test_breaking_strengths_give_their_range_and_the_seeds_that_broke():
    def seed(breaks_at, up_to):
        return pd.DataFrame({"perturbation": ["blur"], "breaks_at": [breaks_at], "localises_up_to": [up_to]})

    frames = [seed(2.0, 1.0), seed(np.nan, 4.0), seed(4.0, 2.0), seed(0.0, np.nan)]
    row = summarise_breaking_strengths(frames, [1, 2, 3, 4], ["perturbation"]).iloc[0]
    assert (row["n_seeds"], row["n_breaking"], row["n_never_localised"]) == (4, 3, 1)
    assert (row["breaks_at_min"], row["breaks_at_max"]) == (0.0, 4.0)
    assert (row["localises_up_to_min"], row["localises_up_to_max"]) == (1.0, 4.0)
