"""Tests for vpce.analysis.decoding: known answers from ideal place-cell populations and chance levels."""

import numpy as np
import pandas as pd
import pytest

from vpce.analysis.decoding import (
    DecoderSpec,
    decode,
    decoding_errors,
    evaluate_decoder,
    nearest_heading,
    nearest_match,
    random_centroid_cells,
    recall_key,
    shuffled_positions,
)
from vpce.encoding.place_cells import VisualPlaceCells, cells_from_table, cells_to_table

ARENA_M = 5.0
SIGMA_M = 0.5
# 100 ideal place cells on a 10 x 10 lattice over the 5 m x 5 m arena (0.5 m spacing).
_TICKS = (np.arange(10) + 0.5) * ARENA_M / 10
CENTRES = np.stack(np.meshgrid(_TICKS, _TICKS), axis=-1).reshape(-1, 2)


def gaussian_cells(xy, centres=CENTRES, sigma=SIGMA_M):
    d2 = ((xy[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2)
    return np.exp(-d2 / (2 * sigma**2))


def heading_tuned_cells(xy, heading, kappa=2.0):
    """8 populations, each a copy of the lattice tuned to one heading (von Mises, kappa)."""
    spatial = gaussian_cells(xy)
    preferred = np.arange(8) * np.pi / 4
    tuning = np.exp(kappa * (np.cos(heading[:, None] * np.pi / 4 - preferred[None, :]) - 1))
    return (tuning[:, :, None] * spatial[:, None, :]).reshape(len(xy), -1)


def poses(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(0, ARENA_M, size=(n, 2)), rng.integers(0, 8, size=n)


@pytest.fixture(scope="module")
def ideal():
    """2000 training and 500 test poses with their ideal (spatial-only) activations."""
    train_xy, train_h = poses(2000, seed=1)
    test_xy, test_h = poses(500, seed=2)
    return {
        "train": (gaussian_cells(train_xy), train_xy, train_h),
        "test": (gaussian_cells(test_xy), test_xy, test_h),
    }


def position_errors(decoded, true_xy):
    return np.hypot(decoded["x_hat"] - true_xy[:, 0], decoded["y_hat"] - true_xy[:, 1])


def monte_carlo_chance_median(n_neighbors, n=200_000, seed=7):
    """Median distance from a random arena point to the mean of k other random points."""
    rng = np.random.default_rng(seed)
    point = rng.uniform(0, ARENA_M, size=(n, 2))
    others = rng.uniform(0, ARENA_M, size=(n, n_neighbors, 2)).mean(axis=1)
    return float(np.median(np.hypot(*(point - others).T)))


# --- known answers ---------------------------------------------------------------------


def test_ideal_gaussian_cells_decode_position_within_one_bin(ideal):
    train_vectors, train_xy, train_h = ideal["train"]
    test_vectors, test_xy, _ = ideal["test"]
    decoded = decode(train_vectors, train_xy, train_h, test_vectors, DecoderSpec())
    assert list(decoded.columns) == ["x_hat", "y_hat", "heading_hat"]
    assert decoded["heading_hat"].dtype == np.int64 and len(decoded) == 500
    errors = position_errors(decoded, test_xy)
    assert np.median(errors) < 0.25  # one 0.25 m bin
    assert np.percentile(errors, 95) < 0.5
    # Plain mean of the 5 nearest training positions (found here by hand, in cell space).
    d = ((test_vectors[:3, None, :] - train_vectors[None, :, :]) ** 2).sum(axis=2)
    expected = train_xy[np.argsort(d, axis=1)[:, :5]].mean(axis=1)
    np.testing.assert_allclose(decoded[["x_hat", "y_hat"]].to_numpy()[:3], expected, rtol=1e-12)


@pytest.mark.parametrize("metric", ["euclidean", "cosine"])
def test_heading_tuned_populations_decode_heading(metric):
    train_xy, train_h = poses(2000, seed=3)
    test_xy, test_h = poses(500, seed=4)
    train_vectors = heading_tuned_cells(train_xy, train_h)
    test_vectors = heading_tuned_cells(test_xy, test_h)
    spec = DecoderSpec(metric=metric)
    result = evaluate_decoder(train_vectors, train_xy, train_h, test_vectors, test_xy, test_h, spec)
    assert result["heading_accuracy"] > 0.9
    assert result["median_error_m"] < 0.4
    # Spatial-only cells carry no heading: accuracy falls to chance (1/8).
    blind = evaluate_decoder(
        gaussian_cells(train_xy), train_xy, train_h, gaussian_cells(test_xy), test_xy, test_h, spec
    )
    assert blind["heading_accuracy"] < 0.25


def test_circular_mean_of_headings_wraps_around():
    # 1-d vectors: the test vector at 0 has neighbours at -1, 0.5 and 1 (n_neighbors=3).
    train = np.array([[-1.0], [0.5], [1.0], [10.0]])
    xy = np.zeros((4, 2))
    cases = {(7, 0, 1): 0, (7, 7, 1): 0, (6, 7, 7): 7, (3, 4, 4): 4, (1, 2, 2): 2}
    for headings, expected in cases.items():
        train_h = np.array([*headings, 5])
        decoded = decode(train, xy, train_h, [[0.0]], DecoderSpec(n_neighbors=3))
        assert decoded["heading_hat"].tolist() == [expected], headings
    # Opposite headings cancel: the circular mean is undefined, the nearest neighbour decides.
    train_h = np.array([4, 0, 0, 5])
    two = DecoderSpec(n_neighbors=2)
    assert decode(train[:2], xy[:2], train_h[:2], [[-0.5]], two)["heading_hat"].tolist() == [4]
    assert decode(train[:2], xy[:2], train_h[:2], [[0.4]], two)["heading_hat"].tolist() == [0]
    four = DecoderSpec(n_neighbors=4)
    assert decode(train, xy, [2, 6, 4, 0], [[0.9]], four)["heading_hat"].tolist() == [4]
    assert decode(train, xy, [2, 6, 4, 0], [[9.0]], four)["heading_hat"].tolist() == [0]


def test_nearest_heading_rounds_the_angle_to_the_closest_of_eight():
    angles = np.array([0.0, 0.3, 0.5, 1.0, np.pi, -0.3, -np.pi / 4 - 0.1, 2 * np.pi - 0.01])
    vectors = 3.0 * np.column_stack([np.cos(angles), np.sin(angles)])
    expected = np.mod(np.rint(angles / (np.pi / 4)), 8).astype(int)
    np.testing.assert_array_equal(nearest_heading(vectors), expected)


def test_distance_weights_return_an_exact_match_unchanged(ideal):
    train_vectors, train_xy, train_h = ideal["train"]
    spec = DecoderSpec(weights="distance")
    decoded = decode(train_vectors, train_xy, train_h, train_vectors[:20], spec)
    np.testing.assert_allclose(decoded[["x_hat", "y_hat"]].to_numpy(), train_xy[:20], atol=1e-12)
    np.testing.assert_array_equal(decoded["heading_hat"], train_h[:20])
    uniform = decode(train_vectors, train_xy, train_h, train_vectors[:20], DecoderSpec())
    assert np.all(position_errors(uniform, train_xy[:20]) > 0)


@pytest.mark.parametrize("metric", ["euclidean", "cosine"])
def test_nearest_match_is_the_closest_training_vector(metric):
    rng = np.random.default_rng(5)
    # Norms vary widely, so euclidean and cosine neighbours differ.
    train = rng.normal(size=(300, 6)) * rng.uniform(0.1, 10, size=(300, 1))
    test = rng.normal(size=(40, 6))
    if metric == "euclidean":
        d = ((test[:, None, :] - train[None, :, :]) ** 2).sum(axis=2)
    else:
        unit = lambda a: a / np.linalg.norm(a, axis=1, keepdims=True)  # noqa: E731
        d = 1 - unit(test) @ unit(train).T
    np.testing.assert_array_equal(nearest_match(train, test, metric), np.argmin(d, axis=1))
    # decode() uses the same metric: mean position of the 4 nearest under that metric.
    xy = rng.uniform(0, ARENA_M, size=(300, 2))
    decoded = decode(train, xy, np.zeros(300, int), test, DecoderSpec(n_neighbors=4, metric=metric))
    expected = xy[np.argsort(d, axis=1)[:, :4]].mean(axis=1)
    np.testing.assert_allclose(decoded[["x_hat", "y_hat"]].to_numpy(), expected, rtol=1e-12)


@pytest.mark.parametrize("weights", ["uniform", "distance"])
def test_decode_gives_scikit_learns_regression_bit_for_bit(weights):
    """decode() searches the neighbours once for the regression and the nearest match; its
    means are those of KNeighborsRegressor.predict, to the last bit (a test vector equal to a
    training vector takes the zero-distance branch of the distance weights)."""
    from sklearn.neighbors import KNeighborsRegressor

    rng = np.random.default_rng(11)
    train = rng.normal(size=(200, 5))
    test = np.vstack([rng.normal(size=(30, 5)), train[:3]])
    xy = rng.uniform(0, ARENA_M, size=(200, 2))
    decoded = decode(train, xy, np.zeros(200, int), test, DecoderSpec(n_neighbors=3, weights=weights))
    expected = KNeighborsRegressor(n_neighbors=3, weights=weights, algorithm="brute").fit(train, xy).predict(test)
    np.testing.assert_array_equal(decoded[["x_hat", "y_hat"]].to_numpy(), expected)


def test_of_equally_near_training_vectors_the_first_is_the_nearest_match():
    """Twins (the same image at two stops) are equally near a query: the nearest match, and
    the heading where the neighbours' mean heading is undefined, are the first twin's."""
    train = np.array([[0.0, 0.0], [5.0, 5.0], [1.0, 1.0], [1.0, 1.0], [5.0, 5.0]])
    queries = np.array([[1.0, 1.0], [5.0, 5.0]])
    np.testing.assert_array_equal(nearest_match(train, queries), [2, 1])
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]])
    # Two neighbours facing opposite ways (headings 2 and 6): the mean heading is undefined.
    decoded = decode(train, xy, [0, 6, 2, 6, 2], queries, DecoderSpec(n_neighbors=2))
    assert decoded["heading_hat"].tolist() == [2, 6]


def test_recall_at_1_is_one_for_training_vectors_and_grows_with_radius(ideal):
    train_vectors, train_xy, train_h = ideal["train"]
    test_vectors, test_xy, test_h = ideal["test"]
    spec = DecoderSpec(recall_radii_m=(0.05, 0.1, 0.3, 0.5, 1.0))
    rows = np.arange(0, 2000, 7)
    same = evaluate_decoder(train_vectors, train_xy, train_h, train_vectors[rows], train_xy[rows], train_h[rows], spec)
    for r in spec.recall_radii_m:
        assert same[recall_key(r)] == 1.0
    result = evaluate_decoder(train_vectors, train_xy, train_h, test_vectors, test_xy, test_h, spec)
    recalls = [result[recall_key(r)] for r in spec.recall_radii_m]
    assert recalls == sorted(recalls) and recalls[0] < 1.0 and recalls[-1] == 1.0
    assert recalls[0] < recalls[2]


def test_decoding_errors_hand_computed():
    true_xy = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [4.0, 4.0]])
    decoded = pd.DataFrame(
        {
            "x_hat": [3.0, 1.0, 2.0, 4.0],
            "y_hat": [4.0, 1.0, 0.5, 3.0],  # errors 5, 0, 0.5, 1
            "heading_hat": [0, 3, 7, 7],
        }
    )
    nearest_xy = true_xy + np.array([[0.3, 0.0], [0.0, 0.31], [0.6, 0.8], [0.0, 0.0]])
    result = decoding_errors(true_xy, [0, 3, 6, 7], decoded, nearest_xy)
    assert list(result) == [
        "median_error_m",
        "p95_error_m",
        "mean_error_m",
        "heading_accuracy",
        "recall_at_1_0.3m",
        "recall_at_1_0.5m",
        "recall_at_1_1.0m",
    ]
    assert result["median_error_m"] == pytest.approx(0.75)
    assert result["mean_error_m"] == pytest.approx(6.5 / 4)
    assert result["p95_error_m"] == pytest.approx(1 + 0.85 * 4)  # linear between 1 and 5
    assert result["heading_accuracy"] == 0.75
    # Match distances 0.3 (on the radius: counts), 0.31, 1.0, 0.
    assert result["recall_at_1_0.3m"] == 0.5
    assert result["recall_at_1_0.5m"] == 0.75
    assert result["recall_at_1_1.0m"] == 1.0
    custom = decoding_errors(true_xy, [0, 3, 6, 7], decoded, nearest_xy, recall_radii_m=[2, 0.25])
    assert custom["recall_at_1_2.0m"] == 1.0 and custom["recall_at_1_0.25m"] == 0.25


def test_recall_keys_are_formatted_from_the_radii():
    assert [recall_key(r) for r in (0.3, 0.5, 1.0, 1, 0.1 + 0.2, 0.125)] == [
        "recall_at_1_0.3m",
        "recall_at_1_0.5m",
        "recall_at_1_1.0m",
        "recall_at_1_1.0m",
        "recall_at_1_0.3m",
        "recall_at_1_0.125m",
    ]


# --- baselines -------------------------------------------------------------------------


@pytest.mark.parametrize("n_neighbors", [1, 5])
def test_shuffled_decoder_is_at_chance(ideal, n_neighbors):
    train_vectors, train_xy, train_h = ideal["train"]
    test_vectors, test_xy, test_h = ideal["test"]
    spec = DecoderSpec(n_neighbors=n_neighbors)
    xy_shuffled, h_shuffled = shuffled_positions(train_xy, train_h, np.random.default_rng(11))
    chance = evaluate_decoder(train_vectors, xy_shuffled, h_shuffled, test_vectors, test_xy, test_h, spec)
    real = evaluate_decoder(train_vectors, train_xy, train_h, test_vectors, test_xy, test_h, spec)
    # With one neighbour the decoded position is one random training position, so the
    # error is the distance between two random points of the arena (median about 2.5 m).
    # With k neighbours it is the distance to the mean of k random points, which lies
    # nearer the centre: that expectation is smaller (about 2.05 m for k = 5).
    expected = monte_carlo_chance_median(n_neighbors)
    assert chance["median_error_m"] == pytest.approx(expected, rel=0.15)
    assert chance["median_error_m"] > 5 * real["median_error_m"]
    assert chance["heading_accuracy"] < 0.25  # chance is 1/8
    # Recall@1 at chance: the probability that a random pair lies within r.
    a, b = np.random.default_rng(8).uniform(0, ARENA_M, size=(2, 200_000, 2))
    pair = np.hypot(*(a - b).T)
    for r in spec.recall_radii_m:
        assert chance[recall_key(r)] == pytest.approx(np.mean(pair <= r), abs=0.04)
    if n_neighbors == 5:
        assert monte_carlo_chance_median(1) > 1.2 * expected  # the two chance levels differ


def test_shuffled_positions_permute_whole_poses():
    xy = np.arange(20.0).reshape(10, 2)
    heading = np.arange(10) % 8
    sxy, sh = shuffled_positions(xy, heading, 3)
    pairs = {(tuple(p), h) for p, h in zip(xy, heading)}
    assert {(tuple(p), h) for p, h in zip(sxy, sh)} == pairs  # poses kept whole
    assert not np.array_equal(sxy, xy)
    again = shuffled_positions(xy, heading, np.random.default_rng(3))
    np.testing.assert_array_equal(again[0], sxy)
    np.testing.assert_array_equal(xy, np.arange(20.0).reshape(10, 2))  # input untouched


def test_random_centroid_cells_use_formation_rows_and_max_member_distance(ideal):
    features = ideal["train"][0][:600]
    cells = random_centroid_cells(features, 40, np.random.default_rng(0), sparsity="kwta")
    assert isinstance(cells, VisualPlaceCells) and cells.sparsity == "kwta"
    centers = cells.cluster_centers_
    # Every centroid is an exact formation row, and the 40 rows are distinct.
    match = np.all(centers[:, None, :] == features[None, :, :], axis=2)
    assert np.all(match.sum(axis=1) >= 1)
    assert len({tuple(row) for row in centers}) == 40
    # Alpha: each formation vector joins its nearest centroid; alpha is the farthest member.
    d = np.linalg.norm(features[:, None, :] - centers[None, :, :], axis=2)
    members = np.argmin(d, axis=1)
    expected = np.array([d[members == i, i].max() for i in range(40)])
    np.testing.assert_allclose(cells.alpha_, expected, rtol=1e-10)
    # Seeded by the generator, and the option survives the cells table.
    again = random_centroid_cells(features, 40, np.random.default_rng(0), sparsity="kwta")
    np.testing.assert_array_equal(again.cluster_centers_, centers)
    restored = cells_from_table(cells_to_table(cells, {}))
    assert restored.centroids == "random-sample"
    assert restored.random_state == cells.random_state


def test_place_cells_on_ideal_features_decode_far_above_chance(ideal):
    """End to end: VPCE cells formed on ideal population-code 'features', then decoded."""
    train_features, train_xy, train_h = ideal["train"]
    test_features, test_xy, test_h = ideal["test"]
    spec = DecoderSpec()

    def score(model):
        return evaluate_decoder(
            model.transform(train_features), train_xy, train_h,
            model.transform(test_features), test_xy, test_h, spec,
        )["median_error_m"]  # fmt: skip

    raw = evaluate_decoder(train_features, train_xy, train_h, test_features, test_xy, test_h, spec)
    kmeans = score(VisualPlaceCells(n_cells=30, random_state=0).fit(train_features))
    assert raw["median_error_m"] < 0.25
    assert kmeans < 0.5
    chance = monte_carlo_chance_median(5)
    assert kmeans < chance / 4
    random_cells = random_centroid_cells(train_features, 30, np.random.default_rng(1))
    assert score(random_cells) < chance / 2  # still informative, but a baseline


# --- validation ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "options, message",
    [
        ({"n_neighbors": 0}, "n_neighbors"),
        ({"n_neighbors": 2.0}, "n_neighbors"),
        ({"metric": "manhattan"}, "metric"),
        ({"weights": "gaussian"}, "weights"),
        ({"recall_radii_m": (0.3, -1.0)}, "recall_radii_m"),
        ({"recall_radii_m": ()}, "recall_radii_m"),
        ({"recall_radii_m": (0.3, 0.30000000001)}, "distinct"),
    ],
)
def test_invalid_spec_is_rejected(options, message):
    with pytest.raises(ValueError, match=message):
        DecoderSpec(**options)


def test_spec_is_frozen_and_hashable():
    spec = DecoderSpec(recall_radii_m=[0.5, 1.0])
    assert spec.recall_radii_m == (0.5, 1.0)
    assert hash(spec) == hash(DecoderSpec(recall_radii_m=(0.5, 1.0)))
    with pytest.raises(AttributeError):
        spec.n_neighbors = 3


def test_decode_rejects_mismatched_inputs():
    train = np.zeros((4, 3))
    xy = np.zeros((4, 2))
    with pytest.raises(ValueError, match="n_neighbors=5 exceeds"):
        decode(train, xy, np.zeros(4, int), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="features"):
        decode(train, xy, np.zeros(4, int), np.zeros((1, 2)), DecoderSpec(n_neighbors=1))
    with pytest.raises(ValueError, match="heading"):
        decode(train, xy, [0, 1, 2, 8], np.zeros((1, 3)), DecoderSpec(n_neighbors=1))
    with pytest.raises(ValueError, match="train_xy"):
        decode(train, xy[:3], np.zeros(4, int), np.zeros((1, 3)), DecoderSpec(n_neighbors=1))
    empty = decode(train, xy, np.zeros(4, int), np.zeros((0, 3)), DecoderSpec(n_neighbors=1))
    assert list(empty.columns) == ["x_hat", "y_hat", "heading_hat"] and len(empty) == 0


# ----------------------------------------------------------------------------- splits


def test_stop_blocks_cut_the_walk_into_consecutive_stops():
    from vpce.analysis.decoding import stop_blocks_split

    stops = np.repeat(np.arange(10), 8)
    split = stop_blocks_split(stops, 3)
    assert split.name == "stop_blocks" and len(split.folds) == 3
    queried = np.concatenate([queries for _, queries in split.folds])
    np.testing.assert_array_equal(np.sort(queried), np.arange(len(stops)))  # every row queried once
    for database, queries in split.folds:
        block = np.unique(stops[queries])
        np.testing.assert_array_equal(block, np.arange(block[0], block[-1] + 1))  # consecutive stops
        assert not set(stops[database]) & set(block)  # no image of a query stop in the database
    with pytest.raises(ValueError, match="blocks"):
        stop_blocks_split(stops, 11)


def test_per_image_split_gives_the_decoders_numbers():
    from vpce.analysis.decoding import evaluate_split, per_image_split

    rng = np.random.default_rng(0)
    xy = rng.uniform(-2, 2, size=(200, 2))
    heading = rng.integers(0, 8, 200)
    vectors = np.column_stack([xy, rng.normal(size=(200, 3))])
    labels = np.where(np.arange(200) % 5 == 0, "evaluation", "formation")
    train, test = labels == "formation", labels == "evaluation"
    pooled = evaluate_split(vectors, xy, heading, per_image_split(labels))
    direct = evaluate_decoder(vectors[train], xy[train], heading[train], vectors[test], xy[test], heading[test])
    assert {key: pooled[key] for key in direct} == direct
    assert pooled["n_queries"] == test.sum() and pooled["n_folds"] == 1


def test_a_twin_in_the_database_is_what_the_held_out_walk_removes():
    """Every evaluation image has an identical formation twin: the per-image split decodes
    it perfectly; queries from another walk (no twins) show the real error."""
    from vpce.analysis.decoding import evaluate_split, held_out_walk_split, per_image_split

    rng = np.random.default_rng(1)
    walk_xy = rng.uniform(-2, 2, size=(100, 2))
    walk = np.column_stack([walk_xy, np.zeros(100)]) + rng.normal(scale=0.5, size=(100, 3))
    xy = np.vstack([walk_xy, walk_xy[:25]])  # 25 evaluation images: twins of formation ones
    vectors = np.vstack([walk, walk[:25]])
    heading = np.zeros(125, dtype=int)
    labels = np.array(["formation"] * 100 + ["evaluation"] * 25)
    leaky = evaluate_split(vectors, xy, heading, per_image_split(labels), DecoderSpec(n_neighbors=1))
    assert leaky["median_error_m"] == 0.0
    other_xy = rng.uniform(-2, 2, size=(40, 2))
    other = np.column_stack([other_xy, np.zeros(40)]) + rng.normal(scale=0.5, size=(40, 3))
    pool_vectors, pool_xy = np.vstack([walk, other]), np.vstack([walk_xy, other_xy])
    held = evaluate_split(
        pool_vectors, pool_xy, np.zeros(140, dtype=int), held_out_walk_split(100, 40), DecoderSpec(n_neighbors=1)
    )
    assert held["median_error_m"] > 0.1 and held["n_queries"] == 40


def test_the_chance_level_is_the_decoder_on_each_folds_permuted_poses_recall_included():
    """`evaluate_split_with_chance` shares each fold's neighbour search between the true and
    the permuted poses: its chance row equals decoding every fold with its database's
    poses permuted (one draw per fold, in fold order), and its Recall@1 reads the permuted
    pose of the nearest match. (Before, the chance level's Recall@1 read the true pose and
    so equalled the decoder's own.)"""
    from vpce.analysis.decoding import evaluate_split, evaluate_split_with_chance, stop_blocks_split

    rng = np.random.default_rng(3)
    xy = rng.uniform(-2, 2, size=(240, 2))
    heading = rng.integers(0, 8, 240)
    vectors = np.column_stack([xy, rng.normal(scale=0.3, size=(240, 2))])
    split = stop_blocks_split(np.repeat(np.arange(60), 4), 3)
    spec = DecoderSpec(n_neighbors=3)
    place_cells, chance = evaluate_split_with_chance(vectors, xy, heading, split, spec, np.random.default_rng(9))
    assert place_cells == evaluate_split(vectors, xy, heading, split, spec)

    draws = np.random.default_rng(9)
    decoded, nearest_xy, true_xy, true_heading = [], [], [], []
    for database, queries in split.folds:
        db_xy, db_heading = shuffled_positions(xy[database], heading[database], draws)
        decoded.append(decode(vectors[database], db_xy, db_heading, vectors[queries], spec))
        nearest_xy.append(db_xy[nearest_match(vectors[database], vectors[queries])])
        true_xy.append(xy[queries])
        true_heading.append(heading[queries])
    expected = decoding_errors(
        np.concatenate(true_xy),
        np.concatenate(true_heading),
        pd.concat(decoded, ignore_index=True),
        np.concatenate(nearest_xy),
        recall_radii_m=spec.recall_radii_m,
    )
    assert {key: chance[key] for key in expected} == expected
    assert chance["n_queries"] == 240 and chance["n_folds"] == 3
    recall = recall_key(spec.recall_radii_m[0])
    assert chance[recall] < place_cells[recall], "position-coding vectors beat permuted poses at Recall@1"


def test_chance_evaluations_are_the_decoder_on_each_permutation_from_one_search():
    from vpce.analysis.decoding import chance_evaluations

    rng = np.random.default_rng(4)
    xy = rng.uniform(-2, 2, size=(150, 2))
    heading = rng.integers(0, 8, 150)
    vectors = np.column_stack([xy, rng.normal(scale=0.3, size=(150, 2))])
    database, queries = np.arange(120), np.arange(120, 150)
    spec = DecoderSpec(n_neighbors=4, weights="distance")
    shared = chance_evaluations(
        vectors[database], xy[database], heading[database], vectors[queries], xy[queries], heading[queries],
        spec, 5, np.random.default_rng(2),
    )  # fmt: skip
    draws = np.random.default_rng(2)
    one_by_one = []
    for _ in range(5):
        db_xy, db_heading = shuffled_positions(xy[database], heading[database], draws)
        query_poses = (xy[queries], heading[queries])
        one_by_one.append(evaluate_decoder(vectors[database], db_xy, db_heading, vectors[queries], *query_poses, spec))
    assert shared == one_by_one and len({row["median_error_m"] for row in shared}) > 1


def test_a_splits_chance_level_comes_from_its_own_stream_whatever_the_other_splits():
    """`decoding_with_baselines` given a stream per split (as `analyse_model` passes them):
    the held-out walk's chance level stays the same when the stop blocks change (from one
    stream drawn in turn, as before, the blocks' permutations moved it)."""
    from vpce.analysis.decoding import decoding_with_baselines, held_out_walk_split, per_image_split, stop_blocks_split
    from vpce.analysis.model import ModelData

    rng = np.random.default_rng(5)
    n, n_held = 240, 60
    xy, held_xy = rng.uniform(-2, 2, (n, 2)), rng.uniform(-2, 2, (n_held, 2))
    features = np.column_stack([xy, rng.normal(scale=0.3, size=(n, 2))])
    held_features = np.column_stack([held_xy, rng.normal(scale=0.3, size=(n_held, 2))])
    poses = pd.DataFrame(
        {
            "obs_id": np.arange(n),
            "stop": np.repeat(np.arange(60), 4),
            "x": xy[:, 0],
            "y": xy[:, 1],
            "heading": rng.integers(0, 8, n),
            "split": np.where(rng.random(n) < 0.8, "formation", "evaluation"),
        }
    )
    cells = VisualPlaceCells(n_cells=8, random_state=0).fit(features[poses["split"] == "formation"])
    data = ModelData(poses=poses, features=features, cells=cells)
    held_out = (held_features, held_xy, rng.integers(0, 8, n_held))

    def held_out_chance(n_blocks, own_streams):
        splits = [per_image_split(poses["split"]), stop_blocks_split(poses["stop"], n_blocks)]
        splits.append(held_out_walk_split(n, n_held))
        shared = np.random.default_rng(0)  # the old scheme: one stream, drawn split after split
        streams = {
            split.name: np.random.default_rng(seed) if own_streams else shared for seed, split in enumerate(splits)
        }
        rows = decoding_with_baselines(data, splits, DecoderSpec(), np.random.default_rng(0), streams, held_out)
        return next(r for r in rows if r["split"] == "held_out_walk" and r["decoder"] == "shuffled_positions")

    assert held_out_chance(3, True) == held_out_chance(5, True)
    assert held_out_chance(3, False) != held_out_chance(5, False)
