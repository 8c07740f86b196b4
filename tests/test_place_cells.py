"""Tests for vpce.encoding.place_cells: eqs. 3-5 of the paper and the cases the paper leaves open."""

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from sklearn.cluster import KMeans, kmeans_plusplus
from sklearn.metrics import calinski_harabasz_score, davies_bouldin_score, silhouette_score
from sklearn.metrics.pairwise import _euclidean_distances
from sklearn.utils.estimator_checks import parametrize_with_checks
from sklearn.utils.extmath import row_norms

from vpce.encoding import kmeans_seeding
from vpce.encoding.kmeans_seeding import kmeans_plusplus_rows
from vpce.encoding.place_cells import (
    VisualPlaceCells,
    _k_winners_take_all,
    _squared_distances,
    active_fraction,
    cells_from_table,
    cells_to_table,
    clustering_quality,
    population_sparsity,
)

BLOB_CENTRES = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])


def blobs(n_per_blob=15, centres=BLOB_CENTRES, offset=0.0, dtype=np.float64, seed=0):
    rng = np.random.default_rng(seed)
    points = [c + rng.normal(scale=1.0, size=(n_per_blob, centres.shape[1])) for c in centres]
    return (np.concatenate(points) + offset).astype(dtype)


def hand_alpha(X, centers, labels, reduce):
    return np.array([reduce(np.linalg.norm(X[labels == i] - centers[i], axis=1)) for i in range(len(centers))])


def hand_raw(Q, centers, alpha):
    d2 = ((Q[:, None, :] - centers[None, :, :]) ** 2).sum(axis=2)
    return np.exp(-d2 / (2.0 * alpha**2))


@pytest.mark.filterwarnings("error")
def test_activation_matches_paper_formulas_on_toy_blobs():
    X = blobs()
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(X)
    centers = model.cluster_centers_
    # The three well-separated blobs each become one cell.
    assert sorted(np.bincount(model.labels_).tolist()) == [15, 15, 15]
    np.testing.assert_array_equal(model.counts_, np.bincount(model.labels_, minlength=3))
    alpha = hand_alpha(X, centers, model.labels_, np.max)
    np.testing.assert_allclose(model.alpha_, alpha, rtol=1e-12)

    queries = np.vstack([X[:7], [[5.0, 5.0], [-3.0, 2.0]], centers[1:2]])
    raw = model.raw_activation(queries)
    np.testing.assert_allclose(raw, hand_raw(queries, centers, alpha), rtol=1e-12)
    assert raw[-1, 1] == 1.0  # a point on a centroid fires that cell fully

    normalized = model.transform(queries)
    expected = (raw - raw.min(axis=1, keepdims=True)) / np.ptp(raw, axis=1, keepdims=True)
    np.testing.assert_allclose(normalized, expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(normalized.max(axis=1), 1.0)
    np.testing.assert_array_equal(normalized.min(axis=1), 0.0)

    unnormalized = VisualPlaceCells(n_cells=3, normalize="none", random_state=0).fit(X)
    np.testing.assert_array_equal(unnormalized.transform(queries), raw)


def test_alpha_mean_is_mean_member_distance():
    X = blobs()
    model = VisualPlaceCells(n_cells=3, alpha="mean", random_state=0).fit(X)
    expected = hand_alpha(X, model.cluster_centers_, model.labels_, np.mean)
    np.testing.assert_allclose(model.alpha_, expected, rtol=1e-12)
    assert np.all(model.alpha_ < VisualPlaceCells(n_cells=3, random_state=0).fit(X).alpha_)


@pytest.mark.filterwarnings("error")
def test_singleton_and_coincident_cells_fire_only_on_their_centroid():
    cloud = blobs(n_per_blob=12, centres=BLOB_CENTRES[:1])
    X = np.vstack([cloud, [[100.0, 100.0]], np.repeat([[-100.0, 50.0]], 3, axis=0)])
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(X)
    singleton, coincident = model.labels_[12], model.labels_[13]
    assert model.counts_[singleton] == 1 and model.counts_[coincident] == 3
    assert model.alpha_[singleton] == 0.0 and model.alpha_[coincident] == 0.0

    queries = np.array([[100.0, 100.0], [100.0, 100.0 + 1e-9], [-100.0, 50.0], [0.0, 0.0]])
    raw = model.raw_activation(queries)
    assert np.isfinite(raw).all()
    np.testing.assert_array_equal(raw[:, singleton], [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(raw[:, coincident], [0.0, 0.0, 1.0, 0.0])
    normalized = model.transform(queries)
    assert np.isfinite(normalized).all()
    np.testing.assert_array_equal(normalized[:, singleton], [1.0, 0.0, 0.0, 0.0])


@pytest.mark.filterwarnings("error")
def test_tiny_cell_width_saturates_without_overflow_warning():
    X = np.array([[0.0, 0.0], [1e-155, 0.0], [10.0, 10.0], [11.0, 10.0]])
    model = VisualPlaceCells(n_cells=2, random_state=0).fit(X)
    tiny = model.labels_[0]
    assert 0.0 < model.alpha_[tiny] < 1e-150
    raw = model.raw_activation([[10.0, 10.0], [0.0, 0.0]])
    np.testing.assert_array_equal(raw[:, tiny], [0.0, 1.0])


@pytest.mark.filterwarnings("error")
def test_flat_rows_are_ones_when_cells_fire_and_zeros_when_none_does():
    X = blobs()
    single = VisualPlaceCells(n_cells=1, random_state=0).fit(X)
    np.testing.assert_array_equal(single.transform(X[:5]), np.ones((5, 1)))

    # Mirror-symmetric cells of equal width: points on the mirror line tie exactly.
    mirror = np.array([[-10.0, 0.0], [-12.0, 0.0], [10.0, 0.0], [12.0, 0.0]])
    model = VisualPlaceCells(n_cells=2, random_state=0).fit(mirror)
    raw = model.raw_activation([[0.0, 0.0], [0.0, 1.0]])
    assert raw[0, 0] == raw[0, 1] > 0
    np.testing.assert_array_equal(model.transform([[0.0, 0.0], [0.0, 1.0]]), np.ones((2, 2)))

    # Every cell degenerate (alpha = 0) and the observation on none of them: nothing fires.
    points = np.repeat([[0.0, 0.0], [5.0, 5.0]], 3, axis=0)
    degenerate = VisualPlaceCells(n_cells=2, random_state=0).fit(points)
    np.testing.assert_array_equal(degenerate.alpha_, 0.0)
    np.testing.assert_array_equal(degenerate.transform([[1.0, 1.0]]), [[0.0, 0.0]])
    on_cell = degenerate.transform([[5.0, 5.0]])[0]
    np.testing.assert_array_equal(on_cell, (degenerate.cluster_centers_[:, 0] == 5.0).astype(float))


@pytest.mark.filterwarnings("error")
def test_far_observation_keeps_its_pattern_when_raw_activations_underflow():
    X = blobs()
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(X)
    far = np.array([[300.0, 200.0]])
    assert np.all(model.raw_activation(far) == 0.0)
    pattern = model.transform(far)[0]
    assert np.isfinite(pattern).all() and pattern.max() == 1.0 and pattern.min() == 0.0
    exponent = ((far - model.cluster_centers_) ** 2).sum(axis=1) / (2 * model.alpha_**2)
    assert np.argmax(pattern) == np.argmin(exponent)


def test_more_cells_than_samples_is_a_clear_error():
    with pytest.raises(ValueError, match=r"n_cells=5 .*n_samples=3"):
        VisualPlaceCells(n_cells=5).fit(np.zeros((3, 2)))


@pytest.mark.parametrize(
    "params, message",
    [
        ({"n_cells": 0}, "n_cells"),
        ({"alpha": "median"}, "alpha"),
        ({"normalize": "l2"}, "normalize"),
        ({"centroids": "random"}, "centroids"),
        ({"sparsity": "topk"}, "sparsity"),
        ({"sparsity_threshold": 1.5}, "sparsity_threshold"),
        ({"sparsity_threshold": -0.1}, "sparsity_threshold"),
        ({"sparsity_threshold": "0.5"}, "sparsity_threshold"),
        ({"sparsity_threshold": float("nan")}, "sparsity_threshold"),
        ({"sparsity_k": 0}, "sparsity_k"),
        ({"sparsity_k": 2.0}, "sparsity_k"),
        ({"sparsity": "kwta", "sparsity_k": 3}, r"sparsity_k=3 must be <= n_cells=2"),
    ],
)
def test_invalid_options_are_rejected(params, message):
    with pytest.raises(ValueError, match=message):
        VisualPlaceCells(**{"n_cells": 2, **params}).fit(blobs())


def test_wrong_feature_width_at_transform_names_both_widths():
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(blobs())
    with pytest.raises(ValueError, match="X has 3 features, but VisualPlaceCells is expecting 2"):
        model.transform(np.zeros((4, 3)))


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_large_offset_does_not_cancel(dtype):
    centres = np.random.default_rng(1).normal(scale=10.0, size=(3, 16))
    X = blobs(centres=centres, offset=1e4, dtype=dtype)
    X = np.vstack([X, np.full((1, 16), 2e4, dtype=dtype)])  # a singleton cell far out
    model = VisualPlaceCells(n_cells=4, random_state=0).fit(X)
    assert model.cluster_centers_.dtype == dtype
    raw = model.raw_activation(model.cluster_centers_)
    np.testing.assert_array_equal(np.diag(raw), 1.0)

    X64 = X.astype(np.float64)
    centers = model.cluster_centers_.astype(np.float64)
    squared = _squared_distances(X64, centers)
    exact = ((X64[:, None, :] - centers[None, :, :]) ** 2).sum(axis=2)
    assert np.all(squared >= 0.0)
    np.testing.assert_array_equal(squared[exact == 0], 0.0)
    np.testing.assert_allclose(squared, exact, rtol=2e-8)  # 1e-7 without centring


def test_same_random_state_gives_identical_cells():
    X = blobs(n_per_blob=40, seed=3)
    first = VisualPlaceCells(n_cells=6, random_state=7).fit(X)
    second = VisualPlaceCells(n_cells=6, random_state=7).fit(X)
    np.testing.assert_array_equal(first.cluster_centers_, second.cluster_centers_)
    np.testing.assert_array_equal(first.alpha_, second.alpha_)


def appearance_like(n_samples, n_features, seed, n_duplicates=0):
    """float32 features in clusters of uneven spread, the last rows exact repeats of earlier
    ones (a robot that sees the same view twice)."""
    rng = np.random.default_rng(seed)
    centres = 4.0 * rng.standard_normal((12, n_features))
    members = rng.integers(len(centres), size=n_samples - n_duplicates)
    spread = rng.uniform(0.2, 2.0, size=len(centres))[members, None]
    X = (centres[members] + spread * rng.standard_normal((len(members), n_features)) + 3.0).astype(np.float32)
    return np.concatenate([X, X[rng.integers(len(X), size=n_duplicates)]])


# (samples, features, k, seed): one chunk; several chunks of scikit-learn's float64 copies
# (1,500 rows of 700 features are 3); k = n; exact repeats of rows
SEEDING_CASES = [(300, 50, 40, 0), (1500, 700, 30, 3), (40, 6, 40, 2), (400, 16, 120, 11)]


@pytest.mark.parametrize(("n_samples", "n_features", "k", "seed"), SEEDING_CASES)
def test_kmeans_plusplus_rows_are_the_rows_scikit_learn_picks(n_samples, n_features, k, seed):
    X = appearance_like(n_samples, n_features, seed, n_duplicates=n_samples // 10)
    centred = X - X.mean(axis=0)
    _, expected = kmeans_plusplus(centred, k, random_state=seed)
    np.testing.assert_array_equal(kmeans_plusplus_rows(centred, k, np.random.RandomState(seed)), expected)


@pytest.mark.parametrize("n_rows", [1, 8])
def test_seeding_distances_are_scikit_learns_bit_for_bit(n_rows):
    """The distances a seeding step compares, not only the rows it picks: a last-bit
    difference would change a pick only rarely. One row (the first centre) and eight (a
    step's candidates), on data scikit-learn splits into three chunks."""
    X = appearance_like(1500, 700, seed=4)
    X -= X.mean(axis=0)
    rows = np.random.default_rng(1).choice(len(X), size=n_rows, replace=False)
    data64 = X.astype(np.float64)
    ours = kmeans_seeding._squared_distances(data64, row_norms(data64, squared=True), rows)
    theirs = _euclidean_distances(X[rows], X, Y_norm_squared=row_norms(X, squared=True), squared=True)
    assert ours.dtype == theirs.dtype == np.float32
    np.testing.assert_array_equal(ours, theirs)


def test_kmeans_plusplus_rows_refuses_what_scikit_learn_would_seed_otherwise():
    with pytest.raises(ValueError, match="float32"):
        kmeans_plusplus_rows(np.zeros((5, 2)), 2, np.random.RandomState(0))
    with pytest.raises(ValueError, match="C order"):
        kmeans_plusplus_rows(np.zeros((5, 2), dtype=np.float32, order="F"), 2, np.random.RandomState(0))


def test_a_random_state_instance_is_drawn_from_as_kmeans_draws_from_it():
    X = appearance_like(300, 20, seed=6)
    ours, theirs = np.random.RandomState(3), np.random.RandomState(3)
    cells = VisualPlaceCells(n_cells=12, random_state=ours).fit(X)
    kmeans = KMeans(n_clusters=12, n_init=1, random_state=theirs, algorithm="lloyd").fit(X)
    np.testing.assert_array_equal(cells.cluster_centers_, kmeans.cluster_centers_)
    assert ours.uniform() == theirs.uniform(), "the same draws were taken from both"


@pytest.mark.parametrize("copy_budget", ["default", "too small"])
@pytest.mark.parametrize("n_init", [1, 2])
@pytest.mark.parametrize("order", ["C", "F"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_kmeans_cells_are_scikit_learns_kmeans_bit_for_bit(dtype, order, n_init, copy_budget, monkeypatch):
    """The seeding found here (float32, one init, a float64 copy within its budget) or
    scikit-learn's own (otherwise) gives scikit-learn's k-means exactly: centres, labels,
    inertia, iterations."""
    if copy_budget == "too small":
        monkeypatch.setattr(kmeans_seeding, "MAX_COPY_BYTES", 1500 * 700 * 8 - 1)
    calls = []
    seeding = kmeans_seeding.kmeans_plusplus_rows
    monkeypatch.setattr(kmeans_seeding, "kmeans_plusplus_rows", lambda *args: calls.append(1) or seeding(*args))
    X = np.asarray(appearance_like(1500, 700, seed=5).astype(dtype), order=order)
    cells = VisualPlaceCells(n_cells=30, n_init=n_init, random_state=9).fit(X)
    assert len(calls) == (dtype == np.float32 and n_init == 1 and copy_budget == "default")
    kmeans = KMeans(n_clusters=30, n_init=n_init, random_state=9, algorithm="lloyd", max_iter=300, tol=1e-4).fit(X)
    assert cells.cluster_centers_.dtype == dtype
    np.testing.assert_array_equal(cells.cluster_centers_, kmeans.cluster_centers_)
    np.testing.assert_array_equal(cells.labels_, kmeans.labels_)
    assert (cells.inertia_, cells.n_iter_) == (kmeans.inertia_, kmeans.n_iter_)


def test_clustering_quality_matches_sklearn_and_is_nan_when_undefined():
    X = blobs(n_per_blob=30)
    labels = VisualPlaceCells(n_cells=3, random_state=0).fit(X).labels_
    quality = clustering_quality(X, labels)
    assert quality == pytest.approx(
        {
            "silhouette": silhouette_score(X, labels),
            "davies_bouldin": davies_bouldin_score(X, labels),
            "calinski_harabasz": calinski_harabasz_score(X, labels),
        },
        rel=1e-12,
    )
    sampled = clustering_quality(X, labels, sample_size=40, random_state=1)
    assert sampled["silhouette"] == pytest.approx(
        silhouette_score(X, labels, sample_size=40, random_state=1), rel=1e-12
    )
    for undefined in (np.zeros(len(X), dtype=int), np.arange(len(X))):
        assert all(np.isnan(v) for v in clustering_quality(X, undefined).values())


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_cells_table_round_trip(tmp_path, dtype):
    X = blobs(n_per_blob=20, dtype=dtype)
    model = VisualPlaceCells(n_cells=5, random_state=0).fit(X)
    metadata = {"features": "cnn", "arena": "open"}
    table = cells_to_table(model, metadata)

    assert table.schema.field("centroid").type == pa.list_(pa.float32(), 2)
    assert table.schema.field("cell").type == pa.int64()
    assert table.schema.field("count").type == pa.int64()
    assert table.schema.field("alpha").type == pa.float64()
    document = json.loads(table.schema.metadata[b"vpce"])
    assert document == {**metadata, "params": model.get_params(), "n_features_in": 2}
    assert table.schema.metadata == cells_to_table(model, dict(reversed(metadata.items()))).schema.metadata

    pq.write_table(table, tmp_path / "cells.parquet")
    restored = cells_from_table(pq.read_table(tmp_path / "cells.parquet"))
    assert not hasattr(restored, "labels_")
    assert restored.get_params() == model.get_params()
    np.testing.assert_array_equal(restored.alpha_, model.alpha_)
    np.testing.assert_array_equal(restored.counts_, model.counts_)
    queries = blobs(n_per_blob=5, seed=9, dtype=dtype)
    tolerance = 0 if dtype == np.float32 else 1e-5
    np.testing.assert_allclose(
        restored.raw_activation(queries),
        model.raw_activation(queries),
        rtol=tolerance,
        atol=tolerance,
    )
    np.testing.assert_allclose(restored.transform(queries), model.transform(queries), rtol=tolerance, atol=tolerance)


def test_cells_table_rejects_reserved_metadata_keys():
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(blobs())
    with pytest.raises(ValueError, match="params"):
        cells_to_table(model, {"params": {}})


def _expected_failed_checks(estimator):
    if estimator.centroids == "random-sample":
        # Random-sample centroids run no Lloyd iteration, so n_iter_ is 0 by design.
        return {"check_transformer_n_iter": "random-sample centroids run no iterations"}
    if estimator.clustering in ("agglomerative", "motion"):
        # Ward's clustering merges, it does not iterate: n_iter_ is 0 by design.
        return {"check_transformer_n_iter": "agglomerative clustering runs no iterations"}
    return {}


@parametrize_with_checks(
    [
        VisualPlaceCells(n_cells=3),
        VisualPlaceCells(n_cells=3, centroids="random-sample", sparsity="kwta", sparsity_k=2),
        VisualPlaceCells(n_cells=3, sparsity="threshold", sparsity_threshold=0.3),
        VisualPlaceCells(n_cells=3, alpha="mean", normalize="none"),
        VisualPlaceCells(n_cells=3, clustering="agglomerative"),
        VisualPlaceCells(n_cells=3, clustering="gmm"),
        VisualPlaceCells(n_cells=3, clustering="motion", sparsity="kwta", sparsity_k=2),
    ],
    expected_failed_checks=_expected_failed_checks,
)
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)


# --- sparsity mechanisms (paper section 6) -----------------------------------------------


def many_cells(n_cells=12, **options):
    # One broad cloud, so that every cell responds measurably to every sample.
    X = blobs(n_per_blob=90, centres=BLOB_CENTRES[:1], seed=4)
    return VisualPlaceCells(n_cells=n_cells, random_state=0, **options).fit(X), X


def test_sparsity_none_is_the_default_and_changes_nothing():
    dense, X = many_cells()
    assert dense.get_params()["sparsity"] == "none"
    explicit, _ = many_cells(sparsity="none", sparsity_threshold=0.9, sparsity_k=1)
    np.testing.assert_array_equal(explicit.transform(X), dense.transform(X))


@pytest.mark.parametrize("normalize", ["minmax", "none"])
def test_threshold_zeros_exactly_the_activations_below_it(normalize):
    dense, X = many_cells(normalize=normalize)
    a = dense.transform(X)
    threshold = float(np.sort(a.ravel())[a.size // 2])  # an entry; half fall below it
    model, _ = many_cells(normalize=normalize, sparsity="threshold", sparsity_threshold=threshold)
    sparse = model.transform(X)
    np.testing.assert_array_equal(sparse, np.where(a < threshold, 0.0, a))
    assert 0.3 < np.mean(sparse == 0) < 0.7
    # A value equal to the threshold survives; threshold 0 keeps everything.
    assert np.any(sparse == threshold)
    model.set_params(sparsity_threshold=0.0)
    np.testing.assert_array_equal(model.transform(X), a)


@pytest.mark.parametrize("k", [1, 3, 9])
def test_kwta_keeps_exactly_the_k_largest_activations(k):
    dense, X = many_cells()
    a = dense.transform(X)
    model, _ = many_cells(sparsity="kwta", sparsity_k=k)
    sparse = model.transform(X)
    assert np.all(np.count_nonzero(a, axis=1) >= k)  # so "exactly k non-zero" is testable
    np.testing.assert_array_equal(np.count_nonzero(sparse, axis=1), k)
    kept = sparse > 0
    np.testing.assert_array_equal(sparse[kept], a[kept])  # winners keep their values
    # Every winner is at least as active as every loser in its row.
    lowest_winner = np.where(kept, a, np.inf).min(axis=1)
    highest_loser = np.where(kept, -np.inf, a).max(axis=1)
    assert np.all(lowest_winner >= highest_loser)
    np.testing.assert_array_equal(np.sort(sparse, axis=1)[:, -k:], np.sort(a, axis=1)[:, -k:])


def test_kwta_with_as_many_winners_as_cells_is_the_dense_code():
    """What the README says of the default `kwta_10` variant at k = 10: every cell wins."""
    dense, X = many_cells(n_cells=10)
    model, _ = many_cells(n_cells=10, sparsity="kwta", sparsity_k=10)
    np.testing.assert_array_equal(model.transform(X), dense.transform(X))


def test_kwta_breaks_ties_by_lower_cell_index():
    ties = np.array(
        [
            [0.5, 1.0, 0.5, 0.5, 1.0],
            [1.0, 1.0, 1.0, 1.0, 1.0],
            [0.0, 0.0, 0.2, 0.0, 0.0],
        ]
    )
    np.testing.assert_array_equal(
        _k_winners_take_all(ties, 3),
        [[0.5, 1.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.2, 0.0, 0.0]],
    )
    # Through transform: mirror-symmetric cells tie exactly on the mirror line.
    mirror = np.array([[-10.0, 0.0], [-12.0, 0.0], [10.0, 0.0], [12.0, 0.0]])
    model = VisualPlaceCells(n_cells=2, random_state=0, sparsity="kwta", sparsity_k=1)
    np.testing.assert_array_equal(model.fit(mirror).transform([[0.0, 0.0]]), [[1.0, 0.0]])


def test_population_sparsity_known_values():
    k = 8
    uniform = np.full((1, k), 0.3)
    one_hot = np.eye(k)
    two_equal = np.array([[1.0, 1.0] + [0.0] * (k - 2)])
    zero = np.zeros((1, k))
    rows = np.vstack([uniform, one_hot, two_equal, zero, [[1, 2, 3, 4, 0, 0, 0, 0]]])
    s = population_sparsity(rows)
    assert s.shape == (rows.shape[0],)
    np.testing.assert_allclose(s[0], 1.0, rtol=1e-15)
    np.testing.assert_allclose(s[1 : k + 1], 1.0 / k, rtol=1e-15)
    np.testing.assert_allclose(s[k + 1], 2.0 / k, rtol=1e-15)
    assert np.isnan(s[k + 2])  # no cell fires: undefined, NaN by definition
    np.testing.assert_allclose(s[k + 3], (10 / 8) ** 2 / (30 / 8), rtol=1e-15)

    f = active_fraction(rows)
    np.testing.assert_array_equal(f, [1.0] + [1 / k] * k + [2 / k, 0.0, 0.5])

    with pytest.raises(ValueError, match="non-negative"):
        population_sparsity([[0.5, -0.1]])
    with pytest.raises(ValueError, match="2-d"):
        active_fraction([0.5, 0.1])


def test_sparsity_mechanisms_make_patterns_sparser():
    dense, X = many_cells()
    kwta, _ = many_cells(sparsity="kwta", sparsity_k=2)
    s_dense = population_sparsity(dense.transform(X))
    s_kwta = population_sparsity(kwta.transform(X))
    assert np.all(s_kwta <= 2 / 12 + 1e-12) and np.all(s_kwta < s_dense)
    np.testing.assert_array_equal(active_fraction(kwta.transform(X)), 2 / 12)


# --- random-sample centroids (decoding baseline) -----------------------------------------


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_random_sample_centroids_are_formation_rows_with_kmeans_style_widths(dtype):
    X = blobs(n_per_blob=30, seed=5, dtype=dtype)
    model = VisualPlaceCells(n_cells=7, centroids="random-sample", random_state=3).fit(X)
    idx = model.sample_indices_
    assert len(np.unique(idx)) == 7
    assert model.cluster_centers_.dtype == dtype
    np.testing.assert_array_equal(model.cluster_centers_, X[idx])
    assert model.n_iter_ == 0
    # Members: every sample goes to its nearest centroid.
    X64 = X.astype(np.float64)
    d = np.linalg.norm(X64[:, None, :] - X64[idx][None, :, :], axis=2)
    np.testing.assert_array_equal(model.labels_, np.argmin(d, axis=1))
    np.testing.assert_array_equal(model.labels_[idx], np.arange(7))
    np.testing.assert_array_equal(model.counts_, np.bincount(model.labels_, minlength=7))
    # alpha = max member distance (eq. 3), exactly as for k-means cells.
    expected = hand_alpha(X64, X64[idx], model.labels_, np.max)
    np.testing.assert_allclose(model.alpha_, expected, rtol=1e-6 if dtype == np.float32 else 1e-12)
    np.testing.assert_allclose(model.inertia_, (d.min(axis=1) ** 2).sum(), rtol=1e-6)
    # Not k-means: the centroids differ from the k-means ones, and a seed reproduces them.
    kmeans = VisualPlaceCells(n_cells=7, random_state=3).fit(X)
    assert not np.allclose(np.sort(kmeans.cluster_centers_, axis=0), np.sort(X[idx], axis=0))
    again = VisualPlaceCells(n_cells=7, centroids="random-sample", random_state=3).fit(X)
    np.testing.assert_array_equal(again.sample_indices_, idx)
    other = VisualPlaceCells(n_cells=7, centroids="random-sample", random_state=4).fit(X)
    assert not np.array_equal(other.sample_indices_, idx)


def test_random_sample_with_duplicate_rows_leaves_a_cell_empty():
    X = np.array([[0.0, 0.0], [0.0, 0.0], [5.0, 5.0]])
    model = VisualPlaceCells(n_cells=3, centroids="random-sample", random_state=0).fit(X)
    # Both copies of the origin go to the lower-indexed of the two identical centroids.
    assert sorted(model.counts_.tolist()) == [0, 1, 2]
    np.testing.assert_array_equal(model.alpha_, 0.0)


def test_new_options_round_trip_through_the_cells_table(tmp_path):
    X = blobs(n_per_blob=20)
    options = {
        "centroids": "random-sample",
        "sparsity": "kwta",
        "sparsity_k": 2,
        "sparsity_threshold": 0.25,
    }
    model = VisualPlaceCells(n_cells=5, random_state=1, **options).fit(X)
    pq.write_table(cells_to_table(model, {"kind": "cells"}), tmp_path / "cells.parquet")
    restored = cells_from_table(pq.read_table(tmp_path / "cells.parquet"))
    assert restored.get_params() == model.get_params()
    for name, value in options.items():
        assert getattr(restored, name) == value
    queries = blobs(n_per_blob=5, seed=9)
    np.testing.assert_allclose(restored.transform(queries), model.transform(queries), atol=1e-5)
    np.testing.assert_array_equal(np.count_nonzero(restored.transform(queries), axis=1), 2)
    threshold = model.set_params(sparsity="threshold")
    restored = cells_from_table(cells_to_table(threshold, {}))
    assert restored.sparsity == "threshold" and restored.sparsity_threshold == 0.25


def test_tables_written_before_the_new_options_still_load():
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(blobs())
    table = cells_to_table(model, {})
    document = json.loads(table.schema.metadata[b"vpce"])
    for name in ("centroids", "clustering", "sparsity", "sparsity_threshold", "sparsity_k"):
        del document["params"][name]
    old = table.replace_schema_metadata({b"vpce": json.dumps(document)})
    restored = cells_from_table(old)
    assert restored.get_params() == model.get_params()


@pytest.mark.parametrize(
    "options", [{"sparsity": "threshold", "sparsity_threshold": 0.4}, {"sparsity": "kwta", "sparsity_k": 2}]
)
def test_apply_sparsity_equals_transform_with_the_option(options):
    rng = np.random.default_rng(5)
    X = rng.normal(size=(60, 4))
    dense = VisualPlaceCells(n_cells=5, random_state=0).fit(X)
    sparse = VisualPlaceCells(n_cells=5, random_state=0, **options).fit(X)
    dense_activations = dense.transform(X)
    np.testing.assert_array_equal(sparse.apply_sparsity(dense_activations), sparse.transform(X))
    np.testing.assert_array_equal(dense_activations, dense.transform(X))  # input left untouched


def test_coincident_members_get_alpha_zero_not_a_rounding_width():
    """Identical float32 rows leave k-means' float32 centroid a rounding error away: that is
    not a width. The cell gets alpha = 0 and fires 1 exactly on its members, whatever the rounding."""
    rng = np.random.default_rng(0)
    base = rng.normal(0, 300, size=(3, 50)).astype(np.float32)
    X = np.vstack(
        [
            np.repeat(base[:1], 7, 0),
            np.repeat(base[1:2], 5, 0),
            base[2:] + rng.normal(0, 1, (20, 50)).astype(np.float32),
        ]
    )
    from sklearn.cluster import KMeans

    raw = KMeans(3, n_init=1, random_state=0).fit(X)
    spread = [np.abs(X[raw.labels_ == i] - raw.cluster_centers_[i]).max() for i in range(3)]
    assert sorted(spread)[:2] > [0, 0], "precondition: k-means' centroids of the duplicates are rounded"
    model = VisualPlaceCells(n_cells=3, random_state=0).fit(X)
    duplicate_cells = [model.labels_[0], model.labels_[7]]
    assert (model.alpha_[duplicate_cells] == 0).all()
    assert (model.alpha_ > 0).sum() == 1
    raw_activation = model.raw_activation(X[[0, 7]])
    assert raw_activation[0, duplicate_cells[0]] == 1.0 and raw_activation[1, duplicate_cells[1]] == 1.0
    assert model.transform(X[[0, 7]])[[0, 1], duplicate_cells].tolist() == [1.0, 1.0]


def test_a_real_small_width_is_kept():
    X = np.array([[1000.0, 0.0], [1000.0, 0.1], [0.0, 1000.0], [0.0, 1000.1]], dtype=np.float32)
    model = VisualPlaceCells(n_cells=2, random_state=0).fit(X)
    np.testing.assert_allclose(sorted(model.alpha_), [0.05, 0.05], rtol=1e-3)


# --- clusterings beyond k-means (paper section 6) -------------------------------------------


@pytest.mark.parametrize("clustering", ["kmeans", "agglomerative", "gmm", "motion"])
def test_every_clustering_recovers_well_separated_blobs(clustering):
    from sklearn.metrics import adjusted_rand_score

    X = blobs(n_per_blob=20)
    truth = np.repeat(np.arange(3), 20)
    # Blob by blob is also the walk's order, so motion continuity does not stand in the way.
    model = VisualPlaceCells(n_cells=3, clustering=clustering, random_state=0).fit(X, stop=np.arange(len(X)))
    assert adjusted_rand_score(truth, model.labels_) == 1.0
    np.testing.assert_allclose(np.sort(model.counts_), [20, 20, 20])
    order = np.argsort(model.cluster_centers_[:, 0] + 10 * model.cluster_centers_[:, 1])
    np.testing.assert_allclose(model.cluster_centers_[order], BLOB_CENTRES, atol=0.6)
    strongest = model.transform(X).argmax(axis=1)
    assert adjusted_rand_score(truth, strongest) == 1.0


def revisiting_walk():
    """Stops 0-9 in place A, 10-19 in place B, 20-29 back in A: two images a stop."""
    rng = np.random.default_rng(3)
    places = np.repeat([[0.0, 0.0], [10.0, 0.0], [0.0, 0.0]], 20, axis=0)
    return places + rng.normal(scale=0.5, size=places.shape), np.repeat(np.arange(30), 2)


def test_motion_continuity_keeps_each_cell_one_stretch_of_the_walk():
    X, stop = revisiting_walk()
    appearance = VisualPlaceCells(n_cells=2, clustering="agglomerative").fit(X)
    assert appearance.labels_[0] == appearance.labels_[-1]  # both visits of A: one cell
    for n_cells in (2, 3, 5):
        motion = VisualPlaceCells(n_cells=n_cells, clustering="motion").fit(X, stop=stop)
        for cell in range(n_cells):
            stops = np.unique(stop[motion.labels_ == cell])
            assert np.array_equal(stops, np.arange(stops.min(), stops.max() + 1)), (n_cells, cell, stops)
    three = VisualPlaceCells(n_cells=3, clustering="motion").fit(X, stop=stop)
    assert len({three.labels_[0], three.labels_[20], three.labels_[-1]}) == 3  # A, B, A again


def test_motion_graph_links_a_stop_and_its_neighbours_only():
    from vpce.encoding.place_cells import motion_graph

    graph = motion_graph(np.array([5, 5, 7, 9, 9])).toarray()  # stop numbers with gaps
    expected = np.array(
        [
            [1, 1, 1, 0, 0],
            [1, 1, 1, 0, 0],
            [1, 1, 1, 1, 1],
            [0, 0, 1, 1, 1],
            [0, 0, 1, 1, 1],
        ]
    )
    np.testing.assert_array_equal(graph, expected)


def test_gmm_cells_fire_with_their_own_per_feature_widths():
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.normal(scale=3.0, size=400), rng.normal(scale=0.3, size=400)])
    model = VisualPlaceCells(n_cells=1, clustering="gmm", random_state=0, normalize="none").fit(X)
    np.testing.assert_allclose(model.variances_[0], X.var(axis=0), rtol=1e-3)
    centre = model.cluster_centers_[0]
    along_wide, along_narrow = centre + [3.0, 0.0], centre + [0.0, 3.0]
    raw = model.raw_activation(np.array([centre, along_wide, along_narrow]))[:, 0]
    assert raw[0] == pytest.approx(1.0)
    assert raw[1] == pytest.approx(np.exp(-0.5 * 9.0 / model.variances_[0, 0]), rel=1e-9)
    assert raw[2] == pytest.approx(np.exp(-0.5 * 9.0 / model.variances_[0, 1]), rel=1e-9)
    assert model.alpha_[0] == pytest.approx(np.sqrt(model.variances_[0].mean()))


def test_gmm_cells_fit_float32_features_with_a_nearly_constant_feature():
    """In float32, scikit-learn's diagonal variance of a feature near 300 with spread 1e-4
    cancels below zero and the fit fails; the estimator fits in float64 and keeps the
    features' dtype for its centroids."""
    rng = np.random.default_rng(0)
    X = np.hstack([rng.normal(size=(200, 3)), np.full((200, 2), 300.0)]).astype(np.float32)
    X[:, 3] += rng.normal(scale=1e-4, size=200).astype(np.float32)
    model = VisualPlaceCells(n_cells=4, clustering="gmm", random_state=0).fit(X)
    assert model.cluster_centers_.dtype == np.float32
    assert np.isfinite(model.transform(X)).all() and (model.variances_ > 0).all()


def test_a_gmm_cells_table_keeps_the_widths():
    X = blobs()
    model = VisualPlaceCells(n_cells=3, clustering="gmm", random_state=0).fit(X)
    table = cells_to_table(model, {})
    assert "variance" in table.column_names
    restored = cells_from_table(table)
    np.testing.assert_allclose(restored.transform(X), model.transform(X), atol=1e-5)
    with pytest.raises(ValueError, match="variance"):
        cells_from_table(table.drop_columns(["variance"]))
    assert "variance" not in cells_to_table(VisualPlaceCells(n_cells=3, random_state=0).fit(X), {}).column_names


def test_random_sample_centroids_need_kmeans_and_clustering_names_are_checked():
    with pytest.raises(ValueError, match="random-sample.*clustering='kmeans'"):
        VisualPlaceCells(n_cells=2, centroids="random-sample", clustering="gmm").fit(blobs())
    with pytest.raises(ValueError, match="clustering must be one of"):
        VisualPlaceCells(n_cells=2, clustering="spectral").fit(blobs())


def test_agglomerative_cells_are_wards_clusters_not_kmeans_ones():
    from sklearn.cluster import AgglomerativeClustering, KMeans
    from sklearn.metrics import adjusted_rand_score

    X = np.random.default_rng(4).normal(size=(80, 3))  # no blobs: the two methods part ways
    ward = AgglomerativeClustering(n_clusters=6, linkage="ward").fit_predict(X)
    kmeans = KMeans(n_clusters=6, n_init=1, random_state=0).fit_predict(X)
    assert adjusted_rand_score(ward, kmeans) < 0.9  # the test can tell them apart
    model = VisualPlaceCells(n_cells=6, clustering="agglomerative").fit(X)
    assert adjusted_rand_score(ward, model.labels_) == 1.0
    means = np.array([X[model.labels_ == cell].mean(axis=0) for cell in range(6)])
    np.testing.assert_allclose(model.cluster_centers_, means, rtol=1e-12)


def test_agglomerative_cells_are_deterministic_and_alpha_is_the_largest_member_distance():
    X = blobs()
    first = VisualPlaceCells(n_cells=3, clustering="agglomerative", random_state=1).fit(X)
    second = VisualPlaceCells(n_cells=3, clustering="agglomerative", random_state=2).fit(X)
    np.testing.assert_array_equal(first.cluster_centers_, second.cluster_centers_)
    expected = hand_alpha(X, first.cluster_centers_, first.labels_, np.max)
    np.testing.assert_allclose(first.alpha_, expected, rtol=1e-12)


def test_the_dense_codes_active_fraction_is_all_cells_but_the_least_active():
    """What the README says of `sparsity.csv`'s `active_fraction`: min-max normalisation
    sets each observation's least active cell to 0, so the dense code has at most (k - 1) / k
    (less where another cell ties with the least active one)."""
    from vpce.encoding.place_cells import active_fraction

    dense, X = many_cells(n_cells=12)
    fractions = active_fraction(dense.transform(X))
    assert (fractions <= 11 / 12).all() and np.median(fractions) == 11 / 12


def test_the_k_means_threads_move_the_cells_by_rounding_only():
    """`cells.threads` is part of a fit's arithmetic (scikit-learn's OpenMP sums of the
    centres go by thread), and Snakemake caps a job's threads at `--cores`: 1 and 2 threads
    give the same members and centres within 8 float32 epsilons times the largest centre
    value (README, Reproducibility), not necessarily the same bits."""
    from threadpoolctl import threadpool_info, threadpool_limits

    rng = np.random.default_rng(0)
    centres = 3.0 * rng.normal(size=(30, 256))
    X = (rng.normal(size=(3000, 256)) + centres[rng.integers(30, size=3000)]).astype(np.float32)
    fits = {}
    for threads in (1, 2):
        with threadpool_limits(threads):
            openmp = {pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "openmp"}
            assert openmp == {threads}, openmp  # the fit runs on the threads it is said to
            fits[threads] = VisualPlaceCells(n_cells=100, random_state=3).fit(X)
    one, two = fits[1], fits[2]
    np.testing.assert_array_equal(one.labels_, two.labels_)
    np.testing.assert_array_equal(one.counts_, two.counts_)
    scale = np.abs(one.cluster_centers_).max()
    np.testing.assert_allclose(
        one.cluster_centers_, two.cluster_centers_, rtol=0, atol=8 * np.finfo(np.float32).eps * scale
    )
    np.testing.assert_allclose(one.alpha_, two.alpha_, rtol=1e-5)
