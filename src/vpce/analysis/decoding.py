"""Decoding pose from activation patterns: how much position and heading do they carry?

A k-nearest-neighbour decoder is trained on the formation split (vectors with known poses)
and applied to the evaluation split. Poses are ``(x, y)`` in metres and a heading index
``h`` in ``0 .. 7`` (``theta = h * pi / 4``).

* Position: the plain (uniform) mean of the ``n_neighbors`` nearest training positions
  (``DecoderSpec.weights="distance"`` switches to scikit-learn's inverse-distance weights).
* Heading: the circular mean of the neighbours' heading angles, i.e. the direction of the
  (weighted) mean unit vector, rounded to the nearest of the 8 headings. Where that mean
  vector is (numerically) zero, e.g. two neighbours facing opposite ways, the circular
  mean is undefined and the heading of the single nearest neighbour is used instead.
* Recall@1 (place-recognition convention): the fraction of test observations whose single
  nearest training match lies within ``r`` metres of the true position.

Baselines: :func:`shuffled_positions` (chance level: poses permuted against the vectors),
:func:`random_centroid_cells` (place cells on randomly drawn formation samples instead of
k-means centroids) and raw features (call :func:`decode` on the feature vectors).

Neighbours are found by brute force with scikit-learn, on the vectors as given (no
scaling). The functions are pure: nothing is read or written. scikit-learn is imported
by the functions that use it: the jobs that only read this module's constants and tables
(the analysis tables, remapping) do not pay its 1 to 2 s import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from vpce.world.headings import HEADING_STEP, N_HEADINGS

_METRICS = ("euclidean", "cosine")
_WEIGHTS = ("uniform", "distance")
# Below this length (of a mean of unit vectors, so at most 1) the circular mean is undefined.
_RESULTANT_TOL = 1e-9


@dataclass(frozen=True)
class DecoderSpec:
    """Hyper-parameters of the kNN decoder and of its evaluation.

    n_neighbors : neighbours averaged for position and heading (>= 1).
    metric : ``"euclidean"`` or ``"cosine"`` distance between vectors.
    recall_radii_m : radii (metres, > 0, distinct) at which Recall@1 is reported.
    weights : ``"uniform"`` (plain mean, the default) or ``"distance"`` (inverse-distance
        weighted mean, as in :class:`sklearn.neighbors.KNeighborsRegressor`).
    """

    n_neighbors: int = 5
    metric: str = "euclidean"
    recall_radii_m: tuple[float, ...] = (0.3, 0.5, 1.0)
    weights: str = "uniform"

    def __post_init__(self):
        k = self.n_neighbors
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"n_neighbors must be an int >= 1, got {k!r}.")
        if self.metric not in _METRICS:
            raise ValueError(f"metric must be one of {_METRICS}, got {self.metric!r}.")
        if self.weights not in _WEIGHTS:
            raise ValueError(f"weights must be one of {_WEIGHTS}, got {self.weights!r}.")
        # A tuple, so that the frozen spec stays hashable when given a list.
        object.__setattr__(self, "recall_radii_m", _check_radii(self.recall_radii_m))


def recall_key(radius_m: float) -> str:
    """Name of the Recall@1 entry for a radius: 0.3 -> ``"recall_at_1_0.3m"``, 1 -> ``..._1.0m``."""
    return f"recall_at_1_{round(float(radius_m), 6)!r}m"


def _check_radii(radii):
    radii = tuple(radii)
    if not radii or not all(
        isinstance(r, (int, float, np.integer, np.floating)) and not isinstance(r, bool) and math.isfinite(r) and r > 0
        for r in radii
    ):
        raise ValueError(f"recall_radii_m must be positive finite numbers, got {radii!r}.")
    if len({recall_key(r) for r in radii}) != len(radii):
        raise ValueError(f"recall_radii_m must be distinct, got {radii!r}.")
    return radii


def _as_matrix(name, values, n_rows=None):
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 2:
        raise ValueError(f"{name} must be 2-d, got shape {array.shape}.")
    if n_rows is not None and array.shape[0] != n_rows:
        raise ValueError(f"{name} has {array.shape[0]} rows, expected {n_rows}.")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite.")
    return array


def _as_xy(name, values, n_rows):
    xy = _as_matrix(name, values, n_rows)
    if xy.shape[1] != 2:
        raise ValueError(f"{name} must have 2 columns (x, y), got {xy.shape[1]}.")
    return xy


def _as_headings(name, values, n_rows):
    headings = np.asarray(values)
    if headings.shape != (n_rows,):
        raise ValueError(f"{name} must have shape ({n_rows},), got {headings.shape}.")
    if not np.issubdtype(headings.dtype, np.integer):
        rounded = np.rint(headings.astype(np.float64))
        if not np.array_equal(rounded, headings):
            raise ValueError(f"{name} must hold integer heading indices 0 .. 7.")
        headings = rounded
    headings = headings.astype(np.int64)
    if ((headings < 0) | (headings >= N_HEADINGS)).any():
        raise ValueError(f"{name} must hold heading indices 0 .. {N_HEADINGS - 1}.")
    return headings


def heading_unit_vectors(heading):
    """``(cos theta, sin theta)`` of heading indices, shape (n, 2)."""
    theta = np.asarray(heading, dtype=np.float64) * HEADING_STEP
    return np.column_stack([np.cos(theta), np.sin(theta)])


def nearest_heading(mean_vectors):
    """Heading index (0 .. 7) whose direction is closest to each 2-d vector, shape (n,).

    The nearest heading is the one with the largest projection on the vector; an exact
    tie (the vector half-way between two headings) goes to the lower index. Undefined for
    a zero vector (returns 0); :func:`decode` handles that case separately.
    """
    projections = np.asarray(mean_vectors, dtype=np.float64) @ heading_unit_vectors(np.arange(N_HEADINGS)).T
    return np.argmax(projections, axis=1).astype(np.int64)


def decode(train_vectors, train_xy, train_heading, test_vectors, spec=DecoderSpec()):
    """kNN estimate of each test observation's pose from the training observations.

    Returns a DataFrame with one row per test vector and columns ``x_hat``, ``y_hat``
    (float64, metres) and ``heading_hat`` (int64, 0 .. 7); see the module docstring for
    the rules.
    """
    return _decode_with_nearest(train_vectors, train_xy, train_heading, test_vectors, spec)[0]


def _decode_with_nearest(train_vectors, train_xy, train_heading, test_vectors, spec):
    """:func:`decode`'s frame and each test vector's single nearest training row, from one
    neighbour search (the search is the decoder's cost: 7,364-d raw features against
    thousands of images)."""
    X_train = _as_matrix("train_vectors", train_vectors)
    xy, heading = _training_poses(train_xy, train_heading, X_train.shape[0])
    distances, neighbours = _search(X_train, test_vectors, spec)
    return _decoded(distances, neighbours, xy, heading, spec)


def _training_poses(train_xy, train_heading, n_train: int) -> tuple[np.ndarray, np.ndarray]:
    return _as_xy("train_xy", train_xy, n_train), _as_headings("train_heading", train_heading, n_train)


def _search(X_train: np.ndarray, test_vectors, spec) -> tuple[np.ndarray, np.ndarray]:
    """The checked neighbour search of the test vectors among the training vectors: all a
    decoding needs besides the training poses, so decoders that differ only in the poses
    (the shuffled-position chance level) share it."""
    X_test = _as_matrix("test_vectors", test_vectors)
    if X_test.shape[1] != X_train.shape[1]:
        raise ValueError(f"test_vectors have {X_test.shape[1]} features, train_vectors {X_train.shape[1]}.")
    if spec.n_neighbors > X_train.shape[0]:
        raise ValueError(f"n_neighbors={spec.n_neighbors} exceeds the {X_train.shape[0]} training observations.")
    if X_test.shape[0] == 0:
        return np.empty((0, spec.n_neighbors)), np.empty((0, spec.n_neighbors), dtype=np.int64)
    return _neighbours(X_train, X_test, spec.n_neighbors, spec.metric)


def _decoded(distances, neighbours, xy, heading, spec):
    """The decoded frame and each test vector's nearest training row, from its neighbours
    (`_search`) and the checked training poses (`_training_poses`)."""
    if len(neighbours) == 0:
        return _decoded_frame(np.empty((0, 2)), np.empty(0, dtype=np.int64)), np.empty(0, dtype=np.int64)
    # One regression of (x, y, cos theta, sin theta): the predicted mean of the unit
    # heading vectors is the circular mean's resultant.
    targets = np.column_stack([xy, heading_unit_vectors(heading)])
    predicted = _neighbour_mean(targets, distances, neighbours, spec.weights)
    nearest = _nearest_of(distances, neighbours)
    resultant = predicted[:, 2:]
    heading_hat = nearest_heading(resultant)
    undefined = np.hypot(resultant[:, 0], resultant[:, 1]) < _RESULTANT_TOL
    heading_hat[undefined] = heading[nearest[undefined]]
    return _decoded_frame(predicted[:, :2], heading_hat), nearest


def _neighbours(X_train, X_test, n_neighbors: int, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """Distances and training rows (n_test, n_neighbors) of each test vector's nearest
    neighbours, by brute force (scikit-learn)."""
    from sklearn.neighbors import NearestNeighbors

    index = NearestNeighbors(n_neighbors=n_neighbors, metric=metric, algorithm="brute").fit(X_train)
    return index.kneighbors(X_test)


def _neighbour_mean(targets, distances, neighbours, weights: str) -> np.ndarray:
    """The neighbours' mean targets, with the arithmetic of scikit-learn's
    `KNeighborsRegressor.predict`: a plain mean, or weights 1 / distance where a test vector
    has no training vector at distance 0 (else only those count, equally)."""
    if weights == "uniform":
        return np.mean(targets[neighbours], axis=1)
    with np.errstate(divide="ignore"):
        inverse = 1.0 / distances
    at_zero = np.isinf(inverse)
    rows_at_zero = np.any(at_zero, axis=1)
    inverse[rows_at_zero] = at_zero[rows_at_zero]
    denominator = np.sum(inverse, axis=1)
    predicted = np.empty((len(neighbours), targets.shape[1]), dtype=np.float64)
    for column in range(targets.shape[1]):
        predicted[:, column] = np.sum(targets[neighbours, column] * inverse, axis=1) / denominator
    return predicted


def _nearest_of(distances, neighbours) -> np.ndarray:
    """Each row's nearest neighbour; among equally near ones the lowest training row (what a
    one-neighbour search returns)."""
    candidates = np.where(distances == distances.min(axis=1, keepdims=True), neighbours, np.iinfo(np.int64).max)
    return candidates.min(axis=1).astype(np.int64)


def _decoded_frame(xy, heading):
    return pd.DataFrame(
        {
            "x_hat": np.asarray(xy[:, 0], dtype=np.float64),
            "y_hat": np.asarray(xy[:, 1], dtype=np.float64),
            "heading_hat": np.asarray(heading, dtype=np.int64),
        }
    )


def nearest_match(train_vectors, test_vectors, metric="euclidean"):
    """Index into the training set of each test vector's single nearest neighbour, (n_test,)."""
    if metric not in _METRICS:
        raise ValueError(f"metric must be one of {_METRICS}, got {metric!r}.")
    X_train = _as_matrix("train_vectors", train_vectors)
    X_test = _as_matrix("test_vectors", test_vectors)
    if X_test.shape[0] == 0:
        return np.empty(0, dtype=np.int64)
    return _nearest_of(*_neighbours(X_train, X_test, 1, metric))


def decoding_errors(true_xy, true_heading, decoded, nearest_xy, *, recall_radii_m=DecoderSpec.recall_radii_m):
    """Summary of how well poses were decoded.

    ``decoded`` is the output of :func:`decode`; ``nearest_xy`` the true positions of each
    test observation's single nearest training match (``train_xy[nearest_match(...)]``).
    Returns floats: ``median_error_m``, ``p95_error_m`` (linear-interpolated 95th
    percentile), ``mean_error_m`` of the Euclidean position error; ``heading_accuracy``
    (fraction of decoded headings exactly right among the 8); and for each radius ``r``
    ``recall_at_1_<r>m`` (see :func:`recall_key`): the fraction of test observations whose
    nearest match lies within ``r`` metres (``<=``) of the true position.
    """
    radii = _check_radii(recall_radii_m)
    true_xy = _as_xy("true_xy", true_xy, None)
    n = true_xy.shape[0]
    if n == 0:
        raise ValueError("decoding_errors needs at least one test observation.")
    true_heading = _as_headings("true_heading", true_heading, n)
    missing = {"x_hat", "y_hat", "heading_hat"} - set(decoded.columns)
    if missing:
        raise ValueError(f"decoded lacks the columns {sorted(missing)}.")
    if len(decoded) != n:
        raise ValueError(f"decoded has {len(decoded)} rows, expected {n}.")
    decoded_xy = _as_xy("decoded x_hat/y_hat", decoded[["x_hat", "y_hat"]].to_numpy(), n)
    decoded_heading = _as_headings("decoded heading_hat", decoded["heading_hat"].to_numpy(), n)
    nearest_xy = _as_xy("nearest_xy", nearest_xy, n)

    error = np.hypot(*(decoded_xy - true_xy).T)
    match_distance = np.hypot(*(nearest_xy - true_xy).T)
    result = {
        "median_error_m": float(np.median(error)),
        "p95_error_m": float(np.percentile(error, 95)),
        "mean_error_m": float(np.mean(error)),
        "heading_accuracy": float(np.mean(decoded_heading == true_heading)),
    }
    for r in radii:
        result[recall_key(r)] = float(np.mean(match_distance <= r))
    return result


def evaluate_decoder(train_vectors, train_xy, train_heading, test_vectors, test_xy, test_heading, spec=DecoderSpec()):
    """:func:`decode`, :func:`nearest_match` and :func:`decoding_errors` in one call, from one
    neighbour search."""
    decoded, nearest = _decode_with_nearest(train_vectors, train_xy, train_heading, test_vectors, spec)
    nearest_xy = np.asarray(train_xy, dtype=np.float64)[nearest]
    return decoding_errors(test_xy, test_heading, decoded, nearest_xy, recall_radii_m=spec.recall_radii_m)


def chance_evaluations(
    train_vectors, train_xy, train_heading, test_vectors, test_xy, test_heading, spec, n_shuffles: int, rng
) -> list[dict]:
    """:func:`evaluate_decoder` with the training poses permuted against the vectors
    (:func:`shuffled_positions`, `n_shuffles` permutations drawn from `rng` in turn), from one
    neighbour search: the neighbours depend on the vectors alone."""
    X_train = _as_matrix("train_vectors", train_vectors)
    xy, heading = _training_poses(train_xy, train_heading, X_train.shape[0])
    distances, neighbours = _search(X_train, test_vectors, spec)
    evaluations = []
    for _ in range(n_shuffles):
        shuffled_xy, shuffled_heading = shuffled_positions(xy, heading, rng)
        decoded, nearest = _decoded(distances, neighbours, shuffled_xy, shuffled_heading, spec)
        radii = spec.recall_radii_m
        evaluations.append(decoding_errors(test_xy, test_heading, decoded, shuffled_xy[nearest], recall_radii_m=radii))
    return evaluations


def shuffled_positions(train_xy, train_heading, rng):
    """Chance-level training poses: one random permutation applied to positions and headings.

    Each pose stays whole (its x, y and heading move together) but no longer belongs to its
    vector; pass the result to :func:`decode` in place of the true training poses.
    ``rng`` is a :class:`numpy.random.Generator` or a seed. Returns ``(xy, heading)``.
    """
    xy = np.asarray(train_xy)
    heading = np.asarray(train_heading)
    if xy.ndim != 2 or heading.shape != (xy.shape[0],):
        raise ValueError(f"train_xy {xy.shape} and train_heading {heading.shape} do not match.")
    order = np.random.default_rng(rng).permutation(xy.shape[0])
    return xy[order].copy(), heading[order].copy()


def random_centroid_cells(formation_features, n_cells, rng, **cell_options):
    """Fitted place cells whose centroids are ``n_cells`` formation samples drawn at random.

    No k-means: ``VisualPlaceCells(centroids="random-sample")`` assigns every formation
    vector to its nearest drawn centroid and sets alpha from those members as the real
    estimator does. ``rng`` (a Generator or a seed) supplies an integer ``random_state``, so
    the cells round-trip through ``cells_to_table``. ``cell_options`` go to the estimator
    (e.g. ``alpha``, ``normalize``, ``sparsity``).
    """
    from vpce.encoding.place_cells import VisualPlaceCells

    seed = int(np.random.default_rng(rng).integers(2**31 - 1))
    model = VisualPlaceCells(n_cells=n_cells, centroids="random-sample", random_state=seed, **cell_options)
    return model.fit(formation_features)


def random_centroid_control(cells, formation_features, rng):
    """The decoder's control for `cells`: as many cells, with its alpha rule and
    normalisation, on centroids drawn at random from the formation features."""
    options = {key: value for key, value in cells.get_params().items() if key in ("alpha", "normalize")}
    return random_centroid_cells(formation_features, cells.n_cells, rng, **options)


SPLITS = ("per_image", "held_out_walk", "stop_blocks")


@dataclass(frozen=True)
class Split:
    """Which rows of a pool of observations are the database and which the queries, fold by
    fold; the errors of all folds' queries are pooled.

    ``per_image``: the paper's split (formation database, evaluation queries); an
    evaluation image has up to 7 formation images of the same stop, and in a walk that
    revisits poses an identical twin. ``held_out_walk``: the database is the whole fitted
    walk, the queries an independent walk of the same arena. ``stop_blocks``: one walk cut
    into blocks of consecutive stops; each block in turn queries the others.
    """

    name: str
    folds: tuple[tuple[np.ndarray, np.ndarray], ...]


def per_image_split(split_labels) -> Split:
    labels = np.asarray(split_labels)
    return Split("per_image", ((np.flatnonzero(labels == "formation"), np.flatnonzero(labels == "evaluation")),))


def held_out_walk_split(n_fitted: int, n_held_out: int) -> Split:
    """Rows 0 .. n_fitted - 1 are the fitted walk, the next n_held_out the held-out walk."""
    return Split("held_out_walk", ((np.arange(n_fitted), n_fitted + np.arange(n_held_out)),))


def stop_blocks_split(stops, n_blocks: int) -> Split:
    """`n_blocks` blocks of consecutive stops (by visiting order, as equal as possible)."""
    stops = np.asarray(stops)
    order = np.unique(stops)
    if n_blocks < 2 or n_blocks > len(order):
        raise ValueError(f"stop_blocks needs 2 .. {len(order)} blocks (one stop each at least), got {n_blocks}")
    block_of_stop = np.searchsorted(np.linspace(0, len(order), n_blocks + 1)[1:-1], np.arange(len(order)), side="right")
    block = block_of_stop[np.searchsorted(order, stops)]
    return Split(
        "stop_blocks", tuple((np.flatnonzero(block != b), np.flatnonzero(block == b)) for b in range(n_blocks))
    )


def _fold_decodings(vectors, xy, heading, split: Split, spec, shuffle_rng=None):
    """Each fold's (query rows, [(decoded frame, the position of each query's nearest
    database row)]): decoded with the database's poses, then, with `shuffle_rng`, with them
    permuted against its vectors (the chance level), from the same neighbour search."""
    for database, queries in split.folds:
        X_train = _as_matrix("train_vectors", vectors[database])
        poses = [_training_poses(xy[database], heading[database], len(database))]
        if shuffle_rng is not None:
            poses.append(shuffled_positions(*poses[0], shuffle_rng))
        distances, neighbours = _search(X_train, vectors[queries], spec)
        decodings = []
        for database_xy, database_heading in poses:
            decoded, nearest = _decoded(distances, neighbours, database_xy, database_heading, spec)
            decodings.append((decoded, database_xy[nearest]))
        yield queries, decodings


def _split_evaluations(vectors, xy, heading, split: Split, spec, shuffle_rng=None) -> list[dict]:
    folds = list(_fold_decodings(vectors, xy, heading, split, spec, shuffle_rng))
    true_xy = np.concatenate([xy[queries] for queries, _ in folds])
    true_heading = np.concatenate([heading[queries] for queries, _ in folds])
    counts = {"n_queries": int(len(true_xy)), "n_folds": len(split.folds)}
    return [
        decoding_errors(
            true_xy,
            true_heading,
            pd.concat([decodings[decoder][0] for _, decodings in folds], ignore_index=True),
            np.concatenate([decodings[decoder][1] for _, decodings in folds]),
            recall_radii_m=spec.recall_radii_m,
        )
        | counts
        for decoder in range(1 if shuffle_rng is None else 2)
    ]


def evaluate_split(vectors, xy, heading, split: Split, spec=DecoderSpec()) -> dict:
    """Decoding errors over a split's pooled queries."""
    return _split_evaluations(vectors, xy, heading, split, spec)[0]


def evaluate_split_with_chance(vectors, xy, heading, split: Split, spec, shuffle_rng) -> tuple[dict, dict]:
    """:func:`evaluate_split`, and the chance level: each fold's database poses permuted
    against its vectors by `shuffle_rng` (a permutation per fold, in fold order), decoded
    from the same neighbour search, its Recall@1 read at the permuted poses."""
    place_cells, chance = _split_evaluations(vectors, xy, heading, split, spec, shuffle_rng)
    return place_cells, chance


def query_position_errors(vectors, xy, heading, split: Split, spec=DecoderSpec()) -> tuple[np.ndarray, np.ndarray]:
    """Each query's decoded position error (metres) over a split's folds, and its row in
    the pool: what `evaluate_split` summarises, per query, for paired comparisons."""
    rows, errors = [], []
    for queries, [(decoded, _)] in _fold_decodings(vectors, xy, heading, split, spec):
        errors.append(np.hypot(*(decoded[["x_hat", "y_hat"]].to_numpy() - np.asarray(xy[queries], float)).T))
        rows.append(np.asarray(queries))
    return np.concatenate(errors), np.concatenate(rows)


def pool_walks(vectors, xy, heading, held_out=None):
    """The fitted walk's (vectors, xy, heading), then the held-out walk's rows when given:
    the pool a `held_out_walk_split` indexes."""
    if held_out is None:
        return vectors, xy, heading
    held_vectors, held_xy, held_heading = held_out
    return np.vstack([vectors, held_vectors]), np.vstack([xy, held_xy]), np.concatenate([heading, held_heading])


def decoding_with_baselines(
    data, splits: list[Split], spec: DecoderSpec, rng, chance_rngs: dict, held_out=None
) -> list[dict]:
    """Pose decoding from a model's activations (`vpce.analysis.model.ModelData`) beside the
    random-centroid and shuffled-position baselines, for every split.

    The splits index a pool: the model's walk, then the rows of `held_out` (features, xy,
    heading of an independent walk, encoded by the same cells) when given. The
    random-centroid cells are drawn once, from the formation split, by `rng`; a split's
    chance permutations come from its stream in `chance_rngs` (by split name): given a
    stream of its own, no split's chance level depends on which other splits are decoded
    or how many folds they have.
    """
    features, xy, heading = pool_walks(data.features, *data.train_test()[2:], held_out)
    activations = data.activations
    if held_out is not None:
        activations = np.vstack([activations, data.cells.transform(held_out[0])])
    random_cells = random_centroid_control(data.cells, data.features[data.split("formation")], rng)
    random_activations = random_cells.transform(features)
    rows = []
    for split in splits:
        place_cells, chance = evaluate_split_with_chance(activations, xy, heading, split, spec, chance_rngs[split.name])
        random_centroids = evaluate_split(random_activations, xy, heading, split, spec)
        for decoder, errors in (
            ("place_cells", place_cells),
            ("random_centroids", random_centroids),
            ("shuffled_positions", chance),
        ):
            rows.append({"split": split.name, "decoder": decoder, **errors})
    return rows
