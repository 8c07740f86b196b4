"""The wall claims: judged on their declared endpoint, by direction, Holm-adjusted p and CI."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from vpce.analysis.claims import check_claims, compare_wall_tests, paper_wall_tests, with_paper_effects
from vpce.analysis.wall_statistics import SPREAD_COLUMNS

ENDPOINT = {
    "probe_role": "inference",
    "test": "position_permutation_adjusted",
    "interval": "position_model_adjusted",
    "metrics": ["cosine", "euclidean"],
}


def _published(repo):
    published = yaml.safe_load((repo / "resources/paper/published.yaml").read_text())
    published["claims"] = [c for c in published["claims"] if c["check"]["rule"] == "wall_effect"]
    return published


def _rows(experiment, condition, effects, p_values, half_width=0.01):
    """Endpoint rows of one experiment and condition: {metric: effect}, {metric: p}."""
    rows = []
    for metric, effect in effects.items():
        common = {
            "experiment": experiment,
            "probe_set": "wall1_dense",
            "probe_role": "inference",
            "condition": condition,
            "primary": condition != "change",
            "metric": metric,
        }
        rows.append(
            {
                **common,
                "test": "position_permutation_adjusted",
                "effect": effect,
                "p_value": p_values[metric],
                "ci95_low": np.nan,
                "ci95_high": np.nan,
                "statistic": np.nan,
            }
        )
        rows.append(
            {
                **common,
                "test": "position_model_adjusted",
                "effect": effect,
                "p_value": p_values[metric],
                "ci95_low": effect - half_width,
                "ci95_high": effect + half_width,
                "statistic": np.nan,
            }
        )
    if condition == "change":
        for metric in effects:
            rows.append(
                {
                    "experiment": experiment,
                    "probe_set": "wall1",
                    "probe_role": "paper",
                    "condition": "after",
                    "primary": True,
                    "metric": metric,
                    "test": "pair_student",
                    "effect": 0.1,
                    "p_value": 0.2,
                    "ci95_low": -0.1,
                    "ci95_high": 0.3,
                    "statistic": 1.2,
                }
            )
    return rows


def _table(walls=(0.02, -0.2), addition=(0.03, -0.4), removal=(-0.03, 0.4), p=0.001, half_width=0.01):
    rows = []
    for experiment, condition, (cosine, euclidean) in (
        ("walls", "before", walls),
        ("wall_addition", "change", addition),
        ("wall_removal", "change", removal),
    ):
        rows += _rows(
            experiment, condition, {"cosine": cosine, "euclidean": euclidean}, {"cosine": p, "euclidean": p}, half_width
        )
    return pd.DataFrame(rows)


def _verdicts(repo, table):
    claims = check_claims(_published(repo), pd.DataFrame(), pd.DataFrame(), table)
    return dict(zip(claims["claim"], claims["reproduced"])), claims


def test_every_wall_claim_holds_when_its_endpoint_agrees(repo):
    verdicts, claims = _verdicts(repo, _table())
    assert verdicts == {"walls_separate": True, "wall_addition_separates": True, "wall_removal_reduces": True}
    assert claims["evidence"].str.contains("Holm").all()
    assert "paper's pair-level test" in claims.set_index("claim").loc["wall_removal_reduces", "evidence"]


def test_a_wrong_direction_fails_the_claim(repo):
    verdicts, _ = _verdicts(repo, _table(removal=(0.03, -0.4)))  # the separation grows when the wall goes
    assert verdicts["wall_removal_reduces"] is False and verdicts["wall_addition_separates"] is True


def test_a_ci_that_includes_zero_fails_the_claim(repo):
    verdicts, _ = _verdicts(repo, _table(half_width=0.05))
    assert verdicts["walls_separate"] is False  # cosine 0.02 +- 0.05


def test_holm_correction_is_over_the_six_endpoint_p_values(repo):
    # p = 0.01 for each of 6 endpoints: unadjusted it passes, Holm makes it 0.06.
    verdicts, claims = _verdicts(repo, _table(p=0.01))
    assert not any(verdicts.values())
    assert "(Holm 0.06)" in claims["evidence"].iloc[0]


def test_a_missing_endpoint_is_not_testable(repo):
    table = _table()
    verdicts, claims = _verdicts(repo, table[table["experiment"] != "walls"])
    assert verdicts["walls_separate"] is None or pd.isna(verdicts["walls_separate"])


def test_the_papers_implied_effect_sizes_stand_beside_the_paper_condition(repo):
    published = yaml.safe_load((repo / "resources/paper/published.yaml").read_text())
    paper = paper_wall_tests(published).set_index(["experiment", "metric"])
    assert paper.loc[("walls", "cosine"), "paper_d"] == pytest.approx(5.60 * np.sqrt(0.1))
    tests = pd.DataFrame(
        [
            {
                "experiment": "walls",
                "probe_role": "paper",
                "primary": True,
                "metric": "cosine",
                "condition": "before",
                "test": "paper_design",
                "statistic": 3.0,
                "p_value": 0.005,
                "cohens_d": 0.9,
                "n_same": 20,
                "n_opposite": 20,
                "n_draws": 1000,
                "draws_t_median": 2.1,
                "draws_t_low": 0.4,
                "draws_t_high": 3.9,
                "draws_share_rejecting": 0.56,
            },
            {
                "experiment": "walls",
                "probe_role": "inference",
                "primary": True,
                "metric": "cosine",
                "condition": "before",
                "test": "position_model_adjusted",
                "statistic": 3.0,
                "p_value": 0.005,
                "cohens_d": 0.9,
                "n_same": 56,
                "n_opposite": 64,
            },
        ]
    )
    beside = with_paper_effects(tests, published)
    assert beside["paper_d"].notna().tolist() == [True, False]
    compared = compare_wall_tests(tests, published)
    assert compared.dropna(subset=["test"])["test"].tolist() == ["paper_design"]
    ours = compared.dropna(subset=["test"]).iloc[0]
    assert (ours["n_draws"], ours["draws_t_median"], ours["draws_share_rejecting"]) == (1000, 2.1, 0.56)
    # a table written before the spread existed still compares, its spread empty; a
    # missing core column is an error, not an empty column
    old = compare_wall_tests(tests.drop(columns=SPREAD_COLUMNS), published).dropna(subset=["test"])
    assert old[SPREAD_COLUMNS].isna().all().all() and old["statistic"].tolist() == [3.0]
    with pytest.raises(KeyError, match="cohens_d"):
        compare_wall_tests(tests.drop(columns="cohens_d"), published)


def test_the_shipped_papers_df_ranges_hold_its_point_df(repo):
    """Every wall test of the shipped published values: the df range over its printed
    rounding holds the df of the printed values themselves."""
    published = yaml.safe_load((repo / "resources/paper/published.yaml").read_text())
    paper = paper_wall_tests(published)
    assert len(paper) == 6
    assert (paper["paper_implied_df_low"] <= paper["paper_implied_df"]).all()
    assert (paper["paper_implied_df"] <= paper["paper_implied_df_high"]).all()


@pytest.mark.parametrize("key, value", [("t", 5.6), ("p", 0.07), ("p", "seven")])
def test_published_t_and_p_must_be_quoted_as_printed(repo, key, value):
    """A YAML number has lost its trailing zeros, so it cannot say how precisely the paper
    gives the value: refused, naming the entry (`tests/test_config.py`: before any job)."""
    published = yaml.safe_load((repo / "resources/paper/published.yaml").read_text())
    published["wall_tests"][4][key] = value
    with pytest.raises(ValueError, match=rf"wall_tests\[4\]\.{key}"):
        paper_wall_tests(published)
