"""Experiments on activation patterns: similarity, spatial-encoding groups, wall tests."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy.stats import ttest_ind

from vpce.analysis.experiments import (
    GROUPINGS,
    METRICS,
    GroupingSpec,
    draw_groups,
    group_matrices,
    same_vs_opposite_tests,
    side_matrices,
    side_pairs,
    side_similarity,
    similarity,
    spatial_encoding,
)


def lattice_poses(spacing=0.3, extent=6.0, origin=(0.0, 0.0), start_id=0):
    ticks = np.arange(0.0, extent + 1e-9, spacing)
    xs, ys, hs = np.meshgrid(ticks + origin[0], ticks + origin[1], np.arange(8), indexing="ij")
    frame = pd.DataFrame({"x": xs.ravel(), "y": ys.ravel(), "heading": hs.ravel().astype(np.int64)})
    frame["theta"] = frame["heading"] * np.pi / 4
    frame.insert(0, "obs_id", np.arange(len(frame), dtype=np.int64) + start_id)
    return frame


def place_tuned_activations(poses, n_cells=60, seed=0, sigma_m=1.0, sigma_deg=50.0):
    """Gaussian tuning to (x, y, heading): a smooth code with a known spatial structure."""
    rng = np.random.default_rng(seed)
    cx = rng.uniform(poses.x.min(), poses.x.max(), n_cells)
    cy = rng.uniform(poses.y.min(), poses.y.max(), n_cells)
    ch = rng.uniform(0, 360, n_cells)
    d2 = (poses.x.to_numpy()[:, None] - cx) ** 2 + (poses.y.to_numpy()[:, None] - cy) ** 2
    dh = np.abs(np.degrees(poses.theta.to_numpy())[:, None] - ch) % 360
    dh = np.minimum(dh, 360 - dh)
    return np.exp(-d2 / (2 * sigma_m**2) - dh**2 / (2 * sigma_deg**2))


@pytest.fixture(scope="module")
def grid():
    return lattice_poses()


@pytest.fixture(scope="module")
def grid_groups(grid):
    return draw_groups(grid, GroupingSpec(), np.random.default_rng(7))


# ------------------------------------------------------------------------------ similarity


def test_similarity_matches_hand_computation():
    A = np.array([[1.0, 0.0, 1.0], [1.0, 2.0, 3.0]])
    B = np.array([[0.0, 1.0, 1.0], [2.0, 4.0, 6.0], [3.0, 2.0, 1.0]])
    out = similarity(A, B)
    assert set(out) == set(METRICS)
    for metric in METRICS:
        assert out[metric].shape == (2, 3)
    # cosine: (1*0 + 0*1 + 1*1) / (sqrt2 sqrt2) = 0.5; [1,2,3] vs [2,4,6] = 1; vs [3,2,1] = 10/14
    assert out["cosine"][0, 0] == pytest.approx(0.5)
    assert out["cosine"][1, 1] == pytest.approx(1.0)
    assert out["cosine"][1, 2] == pytest.approx(10 / 14)
    # pearson: [1,2,3] vs [3,2,1] = -1; [1,0,1] vs [0,1,1]: centred (1/3,-2/3,1/3), (-2/3,1/3,1/3)
    assert out["pearson"][1, 2] == pytest.approx(-1.0)
    assert out["pearson"][1, 1] == pytest.approx(1.0)
    assert out["pearson"][0, 0] == pytest.approx((-2 / 9 - 2 / 9 + 1 / 9) / (6 / 9))
    # euclidean: [1,0,1]-[0,1,1] -> sqrt2; [1,2,3]-[3,2,1] -> sqrt8
    assert out["euclidean"][0, 0] == pytest.approx(np.sqrt(2))
    assert out["euclidean"][1, 2] == pytest.approx(np.sqrt(8))
    assert out["euclidean"][1, 1] == pytest.approx(np.sqrt(1 + 4 + 9))


def test_similarity_constant_patterns_give_nan_without_warnings():
    A = np.array([[0.5, 0.5, 0.5], [0.0, 0.0, 0.0], [0.1, 0.9, 0.4]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = similarity(A, A)
    # pearson undefined for both constant rows, defined for the varying one with itself
    assert np.isnan(out["pearson"][0]).all() and np.isnan(out["pearson"][:, 1]).all()
    assert out["pearson"][2, 2] == pytest.approx(1.0)
    # cosine undefined only for the all-zero pattern; a constant non-zero one is fine
    assert np.isnan(out["cosine"][1]).all() and np.isnan(out["cosine"][:, 1]).all()
    assert out["cosine"][0, 0] == pytest.approx(1.0)
    assert np.isfinite(out["euclidean"]).all()
    assert out["euclidean"][0, 1] == pytest.approx(np.sqrt(3 * 0.25))


def test_similarity_rejects_mismatched_cells():
    with pytest.raises(ValueError, match="cells"):
        similarity(np.ones((2, 3)), np.ones((2, 4)))


# -------------------------------------------------------------------------- draw_groups


def test_groups_respect_thresholds(grid, grid_groups):
    spec = GroupingSpec()
    groups, summary = grid_groups
    assert set(groups.columns) == {"reference", "grouping", "member", "distance_m", "heading_difference_deg"}
    assert summary["n_references_drawn"] == 200
    assert summary["n_references_used"] + summary["n_references_skipped"] == 200
    assert summary["n_references_used"] > 150  # only lattice corners lack Close-Same candidates
    assert groups["reference"].nunique() == summary["n_references_used"]

    # recompute distance and heading difference from the poses, independently of the output
    pose = grid.set_index("obs_id")
    ref, mem = pose.loc[groups["reference"]], pose.loc[groups["member"]]
    dist = np.hypot(ref.x.to_numpy() - mem.x.to_numpy(), ref.y.to_numpy() - mem.y.to_numpy())
    steps = np.abs(ref.heading.to_numpy() - mem.heading.to_numpy()) % 8
    dhead = 45.0 * np.minimum(steps, 8 - steps)
    np.testing.assert_allclose(groups["distance_m"], dist, atol=1e-9)
    np.testing.assert_allclose(groups["heading_difference_deg"], dhead, atol=1e-9)

    g = groups["grouping"].to_numpy()
    close, distant = dist <= spec.close_max_m, dist >= spec.distant_min_m
    same, different = dhead <= spec.same_max_deg, dhead >= spec.different_min_deg
    expected = {
        "Close-Same": close & same,
        "Close-Different": close & different,
        "Distant-Same": distant & same,
        "Distant-Different": distant & different,
    }
    for grouping, ok in expected.items():
        assert (g == grouping).any()
        assert ok[g == grouping].all(), grouping
    assert (groups["member"] != groups["reference"]).all()
    # the reference's own stop: its other headings can be Close-Different (README), never Close-Same
    at_its_stop = groups["distance_m"] == 0
    assert set(groups.loc[at_its_stop, "grouping"]) == {"Close-Different"}
    assert not groups.duplicated(["reference", "grouping", "member"]).any()
    sizes = groups.groupby(["reference", "grouping"]).size()
    assert (sizes == spec.group_size).all()
    assert len(sizes) == 4 * summary["n_references_used"]


def test_scarce_close_candidates_are_skipped_and_counted():
    # two 3x3 blocks 0.3 m apart within, 5 m apart between: a corner position has only 3
    # same-heading neighbours within 0.5 m (2 at 0.3 m, 1 at 0.42 m), so Close-Same fails
    poses = pd.concat(
        [lattice_poses(extent=0.6), lattice_poses(extent=0.6, origin=(5.0, 0.0), start_id=72)], ignore_index=True
    )
    spec = GroupingSpec(n_references=1000)
    groups, summary = draw_groups(poses, spec, np.random.default_rng(0))
    assert summary["n_references_drawn"] == len(poses) == 144
    assert summary["fewer_poses_than_requested"] is True
    corners = 2 * 4 * 8
    assert summary["n_references_skipped"] == corners
    assert summary["n_references_used"] == 144 - corners
    assert summary["skipped_by_grouping"] == {
        "Close-Same": corners,
        "Close-Different": 0,
        "Distant-Same": 0,
        "Distant-Different": 0,
    }
    # never padded: every used reference has exactly group_size members in every group
    sizes = groups.groupby(["reference", "grouping"]).size()
    assert (sizes == spec.group_size).all() and len(sizes) == 4 * (144 - corners)
    pose = poses.set_index("obs_id")
    used = pose.loc[groups["reference"].unique()]
    is_corner = np.isin(np.round(used.x.to_numpy() % 5.0, 6), [0.0, 0.6]) & np.isin(used.y.round(6), [0.0, 0.6])
    assert len(used) == 2 * 5 * 8  # the five edge and centre positions of each block, 8 headings
    assert not is_corner.any()


def test_groups_are_deterministic(grid):
    spec = GroupingSpec(n_references=50)
    a, sa = draw_groups(grid, spec, np.random.default_rng(3))
    b, sb = draw_groups(grid, spec, np.random.default_rng(3))
    c, _ = draw_groups(grid, spec, np.random.default_rng(4))
    pd.testing.assert_frame_equal(a, b)
    assert sa == sb
    assert not a[["reference", "member"]].equals(c[["reference", "member"]])


def test_spec_rejects_overlapping_thresholds():
    with pytest.raises(ValueError):
        GroupingSpec(close_max_m=2.0, distant_min_m=1.0)
    with pytest.raises(ValueError):
        GroupingSpec(same_max_deg=90.0, different_min_deg=45.0)


# --------------------------------------------------------------------- spatial_encoding


def test_spatial_encoding_orders_groupings_on_place_tuned_code(grid, grid_groups):
    groups, summary = grid_groups
    activations = place_tuned_activations(grid)
    table = spatial_encoding(groups, grid["obs_id"].to_numpy(), activations)
    assert list(table.columns[:6]) == ["grouping", "metric", "pairs", "mean", "sd", "n"]
    assert len(table) == len(GROUPINGS) * len(METRICS) * 2
    assert (table["n"] == summary["n_references_used"]).all()
    ref = table[table["pairs"] == "reference"].set_index(["grouping", "metric"])["mean"]
    others = [g for g in GROUPINGS if g != "Close-Same"]
    for g in others:
        assert ref[("Close-Same", "cosine")] > ref[(g, "cosine")]
        assert ref[("Close-Same", "pearson")] > ref[(g, "pearson")]
        assert ref[("Close-Same", "euclidean")] < ref[(g, "euclidean")]
    assert ref[("Distant-Different", "cosine")] < ref[("Close-Different", "cosine")]


def test_spatial_encoding_reference_and_within_by_hand():
    obs_ids = np.array([10, 11, 12, 20, 21, 22, 99])
    activations = np.array(
        [
            [0.0, 0.0],
            [3.0, 4.0],
            [0.0, 1.0],  # reference 10, members 11, 12
            [1.0, 1.0],
            [1.0, 2.0],
            [1.0, 3.0],  # reference 20, members 21, 22
            [5.0, 5.0],
        ]  # unused
    )
    rows = []
    for g in GROUPINGS:
        rows += [(10, g, 11), (10, g, 12), (20, g, 21), (20, g, 22)]
    groups = pd.DataFrame(rows, columns=["reference", "grouping", "member"])
    table = spatial_encoding(groups, obs_ids, activations).set_index(["grouping", "metric", "pairs"])
    # euclidean, reference 10: (5 + 1) / 2 = 3; reference 20: (1 + 2) / 2 = 1.5
    r = table.loc[("Close-Same", "euclidean", "reference")]
    assert r["mean"] == pytest.approx(2.25) and r["sd"] == pytest.approx(np.std([3, 1.5], ddof=1))
    assert r["n"] == 2
    # within: |11 - 12| = sqrt(9 + 9); |21 - 22| = 1
    w = table.loc[("Distant-Different", "euclidean", "within")]
    assert w["mean"] == pytest.approx((np.sqrt(18) + 1) / 2)
    assert w["sd"] == pytest.approx(np.std([np.sqrt(18), 1.0], ddof=1))
    # cosine to the all-zero reference 10 is undefined and dropped: only reference 20 is kept
    c = table.loc[("Close-Same", "cosine", "reference")]
    expected = np.mean([3 / np.sqrt(2 * 5), 4 / np.sqrt(2 * 10)])
    assert c["n"] == 1 and c["mean"] == pytest.approx(expected) and np.isnan(c["sd"])
    # within cosine: members 11, 12 -> 4/5; members 21, 22 -> 7 / sqrt(5 * 10)
    cw = table.loc[("Close-Same", "cosine", "within")]
    assert cw["n"] == 2 and cw["mean"] == pytest.approx((0.8 + 7 / np.sqrt(50)) / 2)


def test_spatial_encoding_rejects_unknown_obs_id():
    groups = pd.DataFrame({"reference": [1], "grouping": ["Close-Same"], "member": [5]})
    with pytest.raises(KeyError, match="5"):
        spatial_encoding(groups, np.array([1, 2]), np.ones((2, 3)))


def test_group_matrices_are_member_by_member(grid, grid_groups):
    groups, _ = grid_groups
    activations = place_tuned_activations(grid, n_cells=10)
    reference = groups["reference"].iloc[0]
    mats = group_matrices(groups, reference, grid["obs_id"].to_numpy(), activations)
    assert list(mats) == list(GROUPINGS)
    members = groups[(groups.reference == reference) & (groups.grouping == "Distant-Same")]["member"]
    direct = similarity(activations[members.to_numpy()], activations[members.to_numpy()])
    for metric in METRICS:
        assert mats["Distant-Same"][metric].shape == (5, 5)
        np.testing.assert_allclose(mats["Distant-Same"][metric], direct[metric])


# ---------------------------------------------------------------------------------- walls


def wall_probes(per_side=3):
    rows = []
    for stop in range(2 * per_side):
        side = "north" if stop < per_side else "south"
        for heading in range(8):
            rows.append((len(rows), stop, 0.4 * stop, 1.0 if side == "north" else -1.0, heading, side))
    return pd.DataFrame(rows, columns=["obs_id", "stop", "x", "y", "heading", "side"])


def test_side_pairs_counts_and_structure():
    probes = wall_probes()
    pairs = side_pairs(probes)
    assert list(pairs.columns) == ["obs_id_a", "obs_id_b", "heading", "same_side"]
    assert pairs["same_side"].sum() == 48 and (~pairs["same_side"]).sum() == 72
    per_heading = pairs.groupby(["heading", "same_side"]).size().unstack()
    assert (per_heading[True] == 6).all() and (per_heading[False] == 9).all()
    info = probes.set_index("obs_id")
    a, b = info.loc[pairs["obs_id_a"]], info.loc[pairs["obs_id_b"]]
    assert (a.heading.to_numpy() == pairs.heading.to_numpy()).all()
    assert (b.heading.to_numpy() == pairs.heading.to_numpy()).all()
    assert (a.stop.to_numpy() != b.stop.to_numpy()).all()
    assert ((a.side.to_numpy() == b.side.to_numpy()) == pairs.same_side.to_numpy()).all()
    unordered = {frozenset(p) for p in zip(pairs.obs_id_a, pairs.obs_id_b)}
    assert len(unordered) == len(pairs)


def test_side_pairs_requires_two_sides():
    probes = wall_probes().assign(side="north")
    with pytest.raises(ValueError, match="two sides"):
        side_pairs(probes)


def side_coded_activations(probes, noise, seed, n_cells=20):
    rng = np.random.default_rng(seed)
    patterns = {s: rng.uniform(0, 1, n_cells) for s in probes["side"].unique()}
    base = np.stack([patterns[s] for s in probes["side"]])
    return np.clip(base + rng.normal(0, noise, base.shape), 0, 1)


def test_side_similarity_values_match_similarity():
    probes = wall_probes()
    activations = side_coded_activations(probes, 0.05, 1)
    pairs = side_pairs(probes)
    values = side_similarity(pairs, probes["obs_id"].to_numpy(), activations)
    assert list(values.columns) == ["obs_id_a", "obs_id_b", "heading", "same_side", "metric", "value"]
    assert len(values) == 3 * len(pairs)
    row = values[values.metric == "pearson"].iloc[17]
    direct = similarity(activations[row.obs_id_a], activations[row.obs_id_b])["pearson"][0, 0]
    assert row.value == pytest.approx(direct)


def test_side_coded_patterns_are_significant_with_paper_signs():
    probes = wall_probes()
    activations = side_coded_activations(probes, noise=0.05, seed=2)
    values = side_similarity(side_pairs(probes), probes["obs_id"].to_numpy(), activations)
    tests = same_vs_opposite_tests(values).set_index("metric")
    assert list(tests.index) == list(METRICS)
    assert (tests["n_same"] == 48).all() and (tests["n_opposite"] == 72).all()
    for metric in ("cosine", "pearson"):
        assert tests.loc[metric, "t_student"] > 0 and tests.loc[metric, "p_student"] < 0.01
        assert tests.loc[metric, "t_welch"] > 0 and tests.loc[metric, "p_welch"] < 0.01
        assert tests.loc[metric, "cohens_d"] > 0
    assert tests.loc["euclidean", "t_student"] < 0 and tests.loc["euclidean", "p_student"] < 0.01
    assert tests.loc["euclidean", "t_welch"] < 0 and tests.loc["euclidean", "p_welch"] < 0.01
    assert tests.loc["euclidean", "cohens_d"] < 0


def test_null_data_is_significant_at_about_the_nominal_rate():
    hits_student = hits_welch = 0
    n_seeds = 200
    for seed in range(n_seeds):
        rng = np.random.default_rng(seed)
        values = pd.DataFrame(
            {
                "same_side": rng.permutation(np.r_[np.ones(20, bool), np.zeros(30, bool)]),
                "metric": "cosine",
                "value": rng.normal(size=50),
            }
        )
        result = same_vs_opposite_tests(values).iloc[0]
        hits_student += result["p_student"] < 0.05
        hits_welch += result["p_welch"] < 0.05
    assert 0.01 <= hits_student / n_seeds <= 0.12
    assert 0.01 <= hits_welch / n_seeds <= 0.12


def test_tests_agree_with_scipy_and_cohens_d_by_hand():
    same, opposite = np.array([1.0, 2.0, 3.0, np.nan]), np.array([2.0, 4.0, 6.0, 3.0])
    values = pd.DataFrame(
        {"same_side": [True] * 4 + [False] * 4, "metric": "euclidean", "value": np.r_[same, opposite]}
    )
    row = same_vs_opposite_tests(values).iloc[0]
    clean = same[~np.isnan(same)]
    assert row["n_same"] == 3 and row["n_opposite"] == 4
    student, welch = ttest_ind(clean, opposite), ttest_ind(clean, opposite, equal_var=False)
    assert row["t_student"] == pytest.approx(student.statistic) and row["p_student"] == pytest.approx(student.pvalue)
    assert row["t_welch"] == pytest.approx(welch.statistic) and row["p_welch"] == pytest.approx(welch.pvalue)
    assert row["t_student"] != pytest.approx(row["t_welch"])  # unequal n and variances: they differ
    # means 2 and 3.75; sums of squares 2 and 8.75; pooled sd sqrt(10.75 / 5)
    assert row["mean_same"] == pytest.approx(2.0) and row["mean_opposite"] == pytest.approx(3.75)
    assert row["sd_same"] == pytest.approx(1.0)
    assert row["cohens_d"] == pytest.approx((2.0 - 3.75) / np.sqrt(10.75 / 5))


def test_cohens_d_is_nan_not_inf_when_pooled_sd_is_zero():
    for same, opposite in (([1.0, 1.0, 1.0], [1.0, 1.0]), ([1.0, 1.0], [2.0, 2.0])):
        values = pd.DataFrame(
            {"same_side": [True] * len(same) + [False] * len(opposite), "metric": "cosine", "value": same + opposite}
        )
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            row = same_vs_opposite_tests(values).iloc[0]
        assert np.isnan(row["cohens_d"])


def test_side_matrices_order_and_values():
    probes = wall_probes().sample(frac=1.0, random_state=0)  # scrambled rows, same sides
    probes = pd.concat([probes[probes.side == "north"], probes[probes.side == "south"]])
    activations = side_coded_activations(probes, 0.05, 3)
    rows, mats = side_matrices(probes, probes["obs_id"].to_numpy(), activations, heading=2)
    assert list(rows["side"]) == ["north"] * 3 + ["south"] * 3
    assert list(rows["stop"]) == [0, 1, 2, 3, 4, 5] and (rows["heading"] == 2).all()
    lookup = dict(zip(probes["obs_id"], range(len(probes))))
    A = activations[[lookup[i] for i in rows["obs_id"]]]
    for metric in METRICS:
        assert mats[metric].shape == (6, 6)
        np.testing.assert_allclose(mats[metric], similarity(A, A)[metric])
    # same-side quadrants are more similar than opposite-side ones
    cos = mats["cosine"]
    assert cos[:3, :3].mean() > cos[:3, 3:].mean() and cos[3:, 3:].mean() > cos[3:, :3].mean()
