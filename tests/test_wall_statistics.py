"""Wall statistics: position-level tests hold their level on null data; the pair-level test does not."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from vpce.analysis.wall_statistics import (
    ALPHA,
    SPREAD_COLUMNS,
    change_values,
    dyads,
    holm,
    implied_cohens_d,
    implied_df,
    implied_df_range,
    paper_design_spread,
    paper_design_test,
    position_model,
    position_permutation,
    printed_interval,
    wall_experiment,
)

# Two rows of three positions a side of a wall along y = 0 (6 + 6 positions: 462 distinct
# labelings, enumerated exactly), 8 headings, as the probe sets are laid out.
NORTH = [(x, y) for y in (0.35, 0.55) for x in (-0.5, 0.0, 0.5)]
SOUTH = [(x, -y) for x, y in NORTH]
POSITIONS = np.array(NORTH + SOUTH)
SIDES = pd.Series([True] * 6 + [False] * 6, index=range(12))
HEADINGS = 8


def _probes() -> pd.DataFrame:
    rows = [
        (i * HEADINGS + h, i, x, y, "north" if SIDES[i] else "south", h)
        for i, (x, y) in enumerate(POSITIONS)
        for h in range(HEADINGS)
    ]
    return pd.DataFrame(rows, columns=["obs_id", "stop", "x", "y", "side", "heading"])


PROBES = _probes()


def _pair_values(patterns: np.ndarray) -> pd.DataFrame:
    """Cosine similarity of every pair of positions at each heading; patterns (12, 8, k)."""
    i, j = np.array(list(itertools.combinations(range(len(POSITIONS)), 2))).T
    a, b = patterns[i], patterns[j]  # (n_pairs, HEADINGS, k)
    cosine = (a * b).sum(2) / np.linalg.norm(a, axis=2) / np.linalg.norm(b, axis=2)
    heading = np.arange(HEADINGS)
    sides = SIDES.to_numpy()
    return pd.DataFrame(
        {
            "obs_id_a": (i[:, None] * HEADINGS + heading).ravel(),
            "obs_id_b": (j[:, None] * HEADINGS + heading).ravel(),
            "heading": np.tile(heading, len(i)),
            "same_side": np.repeat(sides[i] == sides[j], HEADINGS),
            "metric": "cosine",
            "value": cosine.ravel(),
        }
    )


def _random_patterns(rng, proximity: float) -> np.ndarray:
    """Activation-like patterns: each position its own random pattern plus, with `proximity`,
    a smooth field of the position, so nearby positions look alike; no wall anywhere."""
    centres = rng.uniform(-1.0, 1.0, size=(20, 2))
    field = np.exp(-np.sum((POSITIONS[:, None, :] - centres[None]) ** 2, axis=2) / 0.3)
    own = rng.gamma(2.0, 1.0, size=(len(POSITIONS), 20))
    base = proximity * 3 * field + own
    return base[:, None, :] + rng.gamma(1.0, 0.3, size=(len(POSITIONS), HEADINGS, 20))


def _distance_values(rng) -> pd.DataFrame:
    """Pair values where nearness alone makes patterns alike (similarity decays with the
    positions' separation, not linearly), plus what each position adds to all its pairs,
    what each dyad shares across headings, and heading noise; no wall anywhere."""
    own = rng.normal(0, 0.05, size=len(POSITIONS))
    rows = []
    for i, j in itertools.combinations(range(len(POSITIONS)), 2):
        separation = np.linalg.norm(POSITIONS[i] - POSITIONS[j])
        shared = 0.6 * np.exp(-separation / 0.4) + own[i] + own[j] + rng.normal(0, 0.05)
        for h in range(HEADINGS):
            rows.append(
                (
                    i * HEADINGS + h,
                    j * HEADINGS + h,
                    h,
                    bool(SIDES[i] == SIDES[j]),
                    "cosine",
                    shared + rng.normal(0, 0.05),
                )
            )
    return pd.DataFrame(rows, columns=["obs_id_a", "obs_id_b", "heading", "same_side", "metric", "value"])


TESTS = ("pair_student", "position_permutation", "position_permutation_adjusted", "position_model_adjusted")


def _rejection_rates(make_values, repeats: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    rejected = dict.fromkeys(TESTS, 0)
    for _ in range(repeats):
        values = make_values(rng)
        same = values["same_side"].to_numpy()
        rejected["pair_student"] += stats.ttest_ind(values["value"][same], values["value"][~same]).pvalue < 0.05
        dyad_frame = dyads(values, PROBES)
        rejected["position_permutation"] += position_permutation(dyad_frame, SIDES, False)["p_value"] < 0.05
        rejected["position_permutation_adjusted"] += position_permutation(dyad_frame, SIDES, True)["p_value"] < 0.05
        rejected["position_model_adjusted"] += position_model(dyad_frame, True)["p_value"] < 0.05
    return {test: count / repeats for test, count in rejected.items()}


# With 400 null data sets a test at the 5 % level rejects between 2.9 % and 7.4 % of them
# (binomial 99 % interval); outside it, the test does not hold its level.
LEVEL_BAND = (0.029, 0.074)


def test_on_null_data_only_the_position_level_tests_hold_their_level():
    """Each position its own random pattern, sides arbitrary: pairs sharing a position are
    correlated, and the pair-level test (the paper's) rejects far more often than 5 %."""
    rates = _rejection_rates(lambda rng: _pair_values(_random_patterns(rng, 0.0)), repeats=400, seed=1)
    assert rates["pair_student"] > 0.15, rates
    for test in TESTS[1:]:
        assert LEVEL_BAND[0] <= rates[test] <= LEVEL_BAND[1], (test, rates)


def test_when_nearness_alone_makes_patterns_alike_the_adjusted_tests_hold_their_level():
    rates = _rejection_rates(_distance_values, repeats=400, seed=2)
    assert rates["pair_student"] > 0.5 and rates["position_permutation"] > 0.3, rates
    for test in ("position_permutation_adjusted", "position_model_adjusted"):
        assert LEVEL_BAND[0] <= rates[test] <= LEVEL_BAND[1], (test, rates)


def test_a_world_that_looks_alike_by_region_is_not_told_from_a_wall_within_one_condition():
    """The limit of any test within one condition, kept visible: a smooth random appearance
    field (regions of the arena that look alike) can line up with the sides by chance, and
    the separation-adjusted tests then reject more often than 5 %. Only a comparison of
    the same poses before and after a change holds the arena's own appearance fixed."""
    within = _rejection_rates(lambda rng: _pair_values(_random_patterns(rng, 1.0)), repeats=200, seed=4)
    assert within["position_permutation_adjusted"] > LEVEL_BAND[1], within


def test_a_real_wall_effect_is_found():
    rng = np.random.default_rng(3)
    patterns = _random_patterns(rng, proximity=1.0)
    patterns[:6] += 2.0 * rng.gamma(2.0, 1.0, size=20)  # one side shares a view the other lacks
    dyad_frame = dyads(_pair_values(patterns), PROBES)
    assert position_permutation(dyad_frame, SIDES, True)["p_value"] < 0.01
    model = position_model(dyad_frame, True)
    assert model["effect"] > 0 and model["ci95_low"] > 0


def test_exact_permutation_enumerates_every_labeling_and_its_smallest_p():
    frame = pd.DataFrame(
        {
            "position_a": [0, 0, 1, 0, 1, 2],
            "position_b": [1, 2, 2, 3, 3, 3],
            "same_side": [True, False, False, False, False, True],
            "separation_m": [1.0] * 6,
            "value": [1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        }
    )
    result = position_permutation(frame, pd.Series([True, True, False, False]), False)
    assert result["exact"] and result["n_labelings"] == math.comb(4, 2)
    # The observed split and its mirror image give the largest |contrast|: p = 2 / 6, which is
    # also the smallest p any data could give here (the mirror ties with the observed).
    assert result["effect"] == pytest.approx(1.0) and result["p_value"] == pytest.approx(2 / 6)
    assert result["p_min"] == pytest.approx(2 / 6)
    unequal = position_permutation(frame, pd.Series([True, False, False, False]), False)
    assert unequal["n_labelings"] == 4 and unequal["p_min"] == pytest.approx(1 / 4), "no mirror with unequal sides"


def test_positions_all_on_one_side_have_one_labeling_and_no_contrast():
    """No position on the other side: the observed labeling is the only one, and a
    same-side contrast is undefined (NaN), not an error."""
    frame = pd.DataFrame(
        {
            "position_a": [0, 0, 1],
            "position_b": [1, 2, 2],
            "same_side": [True, True, True],
            "separation_m": [1.0, 2.0, 1.0],
            "value": [1.0, 0.5, 0.2],
        }
    )
    for side in (True, False):
        result = position_permutation(frame, pd.Series([side] * 3), False)
        assert result["exact"] and result["n_labelings"] == 1
        assert np.isnan(result["effect"]) and np.isnan(result["p_value"])


def test_too_many_labelings_need_a_seeded_rng_and_then_reproduce():
    sides = pd.Series([True] * 10 + [False] * 10)
    pairs = list(itertools.combinations(range(20), 2))
    frame = pd.DataFrame({"position_a": [a for a, _ in pairs], "position_b": [b for _, b in pairs]})
    frame["same_side"] = sides[frame["position_a"]].to_numpy() == sides[frame["position_b"]].to_numpy()
    frame["separation_m"] = 1.0 + (frame["position_b"] - frame["position_a"]) / 10
    frame["value"] = np.random.default_rng(0).normal(size=len(frame))
    with pytest.raises(ValueError, match="seeded rng"):
        position_permutation(frame, sides, False, max_exact=1000)
    first = position_permutation(frame, sides, False, np.random.default_rng(5), max_exact=1000, n_random=500)
    again = position_permutation(frame, sides, False, np.random.default_rng(5), max_exact=1000, n_random=500)
    assert first == again and not first["exact"] and first["n_labelings"] == 500


def test_the_papers_t_values_imply_about_38_degrees_of_freedom():
    assert implied_df(5.60, 1.99e-6) == pytest.approx(38, abs=1)
    assert implied_df(-6.92, 3.16e-8) == pytest.approx(38, abs=1)
    assert stats.t.sf(3.0, implied_df(3.0, 0.01)) * 2 == pytest.approx(0.01)
    assert implied_cohens_d(5.60, 20, 20) == pytest.approx(5.60 * math.sqrt(0.1))


def test_a_printed_number_stands_for_half_a_unit_of_its_last_digit_either_side():
    assert printed_interval("0.070") == pytest.approx((0.0695, 0.0705))
    assert printed_interval("0.07") == pytest.approx((0.065, 0.075))
    assert printed_interval("1.99e-6") == pytest.approx((1.985e-6, 1.995e-6))
    assert printed_interval("-6.92") == pytest.approx((-6.925, -6.915))
    assert printed_interval("3") == pytest.approx((2.5, 3.5))


def test_the_papers_rounding_bounds_the_df_its_t_and_p_imply():
    """The df range holds the df of the printed values and is as wide as the rounding:
    narrow where t and p have three significant digits, wide where p has one."""
    low, high = implied_df_range("5.60", "1.99e-6")
    assert low < implied_df(5.60, 1.99e-6) < high and high - low < 1
    low, high = implied_df_range("3.97", "0.0003")
    assert low < implied_df(3.97, 0.0003) < high and high - low > 10
    assert implied_df_range("1.87", "0.070")[1] - implied_df_range("1.87", "0.070")[0] < (
        implied_df_range("1.87", "0.07")[1] - implied_df_range("1.87", "0.07")[0]
    ), "the trailing zero says the p is ten times more precise"
    # the ranges workflow/report/paper_df_inference.rst states, rounded to whole df
    for (t, p), stated in {
        ("3.97", "0.0003"): (34, 47),
        ("1.87", "0.070"): (30, 40),
        ("-1.60", "0.119"): (29, 40),
    }.items():
        assert tuple(round(df) for df in implied_df_range(t, p)) == stated


def test_a_df_range_whose_corners_leave_the_search_is_open_at_that_end():
    """Where a corner of the printed box needs a df above the search's 1e5 the range ends at
    inf, where one needs a df below 1 it starts at 0: it still holds every df the printed
    values allow, the point df among them. A t that prints as 0 gives no df."""
    assert np.isnan(implied_df(1.2, 0.229))  # the normal's p at |t| 1.2 is 0.230
    low, high = implied_df_range("1.2", "0.25")
    assert high == math.inf and 0 < low < implied_df(1.2, 0.25)
    low, high = implied_df_range("3", "0.2")
    assert low == 0.0 and implied_df(3.0, 0.2) < high < math.inf
    assert implied_df_range("5", "0.000") == (pytest.approx(implied_df(5.5, 0.0005)), math.inf)
    # every corner beyond the search on one side
    assert implied_df_range("0.5", "0.9") == (0.0, 1.0)
    assert implied_df_range("1.2", "0.200") == (1e5, math.inf)
    with pytest.raises(ValueError, match="'0.0'"):
        implied_df_range("0.0", "0.5")


def test_paper_design_draws_20_a_side_reproducibly():
    values = _pair_values(_random_patterns(np.random.default_rng(0), 0.0))
    first = paper_design_test(values, np.random.default_rng(9))
    assert (first["n_same"], first["n_opposite"], first["df"]) == (20, 20, 38.0)
    assert first == paper_design_test(values, np.random.default_rng(9))


def _side_values(same: np.ndarray, opposite: np.ndarray) -> pd.DataFrame:
    return pd.DataFrame(
        {"same_side": np.r_[np.ones(same.size, bool), np.zeros(opposite.size, bool)], "value": np.r_[same, opposite]}
    )


def test_the_paper_design_spread_repeats_the_draw_on_many_independent_draws():
    """Same and opposite values from one pool: t centres on 0 and, drawn without
    replacement from a finite pool, the test rejects less often than its level; a clear
    separation: every draw rejects. Reproducible; NaN with fewer than 2 values a side."""
    rng = np.random.default_rng(2)
    pool = rng.normal(0.5, 0.1, 60)
    alike = paper_design_spread(_side_values(pool, pool), np.random.default_rng(3))
    assert alike["n_draws"] == 1000 and abs(alike["draws_t_median"]) < 0.2
    assert alike["draws_t_low"] < 0 < alike["draws_t_high"] and alike["draws_share_rejecting"] < ALPHA
    assert alike == paper_design_spread(_side_values(pool, pool), np.random.default_rng(3))
    apart = paper_design_spread(_side_values(pool + 0.3, rng.normal(0.5, 0.1, 72)), np.random.default_rng(3))
    assert apart["draws_share_rejecting"] == 1.0 and apart["draws_t_low"] > 0
    # a spread whose draws were one draw repeated would have no range
    assert alike["draws_t_high"] - alike["draws_t_low"] > 2
    few = paper_design_spread(_side_values(pool[:20], pool[20:35]), np.random.default_rng(3))
    assert few["n_draws"] == 1 and few["draws_t_low"] == few["draws_t_median"] == few["draws_t_high"]
    lone = paper_design_spread(_side_values(pool[:1], pool), np.random.default_rng(3))
    assert lone["n_draws"] == 1000 and all(np.isnan(lone[key]) for key in SPREAD_COLUMNS[1:])


def test_draws_without_variance_reject_and_stay_out_of_the_spreads_percentiles():
    """Constant sides (t +-inf where their means differ) count as rejections; the
    percentiles are over the draws with a finite t, NaN where none has one."""
    rng = np.random.default_rng(6)
    constant = paper_design_spread(_side_values(np.full(30, 0.5), np.full(30, 0.25)), rng)
    assert constant["draws_share_rejecting"] == 1.0 and np.isnan(constant["draws_t_median"])
    # the same side's one other value left out of about 1 draw in 21: those draws have t
    # inf, the others all one finite t, which alone sets the range
    same, opposite = np.r_[np.full(20, 0.5), 0.75], np.full(20, 0.25)
    mixed = paper_design_spread(_side_values(same, opposite), np.random.default_rng(7))
    assert np.isfinite(mixed["draws_t_median"]) and mixed["draws_share_rejecting"] == 1.0
    assert mixed["draws_t_low"] == mixed["draws_t_median"] == mixed["draws_t_high"]


def test_experiments_on_the_same_data_draw_the_same_pairs():
    """The paper-design draw is keyed by what the activations are, not by the experiment's
    name: two experiments on the same cells and arena report the same tests, and other data
    draw other pairs."""
    rng = np.random.default_rng(4)
    activations = _random_patterns(rng, 0.5).reshape(len(POSITIONS) * HEADINGS, -1)
    probes = PROBES.assign(theta=PROBES["heading"] * np.pi / 4)
    observed = {role: {"before": (probes, probes["obs_id"].to_numpy(), activations)} for role in ("paper", "inference")}
    probe_sets = {"paper": "grid", "inference": "grid"}

    def paper_design(name, source):
        _, tests = wall_experiment(name, observed, probe_sets, "before", 1, {"before": source})
        return tests[tests["test"] == "paper_design"].drop(columns="experiment").reset_index(drop=True)

    same = paper_design("walls", "walls/multimodal_k100 in walls")
    pd.testing.assert_frame_equal(same, paper_design("wall_removal", "walls/multimodal_k100 in walls"))
    other = paper_design("walls", "walls/cnn_k100 in walls")
    assert not np.allclose(same["statistic"], other["statistic"]), "another source, another draw"
    assert (same["n_draws"] == 1000).all() and not np.allclose(same["draws_t_median"], other["draws_t_median"])


def test_holm_known_values():
    np.testing.assert_allclose(holm([0.01, 0.04, 0.03, np.nan]), [0.03, 0.06, 0.06, np.nan])
    assert holm([]).size == 0


def test_change_is_after_minus_before_pair_by_pair():
    before = _pair_values(_random_patterns(np.random.default_rng(0), 0.0))
    after = before.assign(value=before["value"] + np.where(before["same_side"], 0.1, -0.1))
    change = change_values(before, after.sample(frac=1.0, random_state=0))
    np.testing.assert_allclose(change["value"], np.where(change["same_side"], 0.1, -0.1))
    with pytest.raises(ValueError, match="same poses"):
        change_values(before, after.iloc[:-1])
