"""Visual place cells: k-means centroids that fire as Gaussian RBFs (paper sections 3.1.2-3.2).

Formation (``fit``) clusters appearance features with k-means; each centroid ``c_i`` is a
place cell whose width ``alpha_i`` is the largest member distance to it (eq. 3). Deployment
(``transform``) computes ``A_i(f) = exp(-||f - c_i||^2 / (2 alpha_i^2))`` (eq. 4) and
min-max normalises it across the ensemble for each observation (eq. 5).

The paper leaves two cases undefined; this module defines them as follows.

* ``alpha_i == 0`` (a singleton cluster, or members that all coincide): the RBF is taken
  at its limit as ``alpha -> 0``: 1 where the distance to ``c_i`` is exactly 0, else 0.
  Members that coincide leave a float32 k-means centroid a rounding error away from
  them, so a width below ``ALPHA_ROUNDING_FLOOR`` times the centroid's norm is rounding,
  not a width: it is set to 0 and the centroid to the cluster's first member, so that the
  cell fires 1 exactly at its members and no response is decided by rounding.
* An observation whose activations are all equal (min-max would be 0/0, e.g. always when
  ``n_cells == 1``): every normalised activation is 1 when the common raw value is
  positive (all cells tie for the strongest response), and 0 when no cell fires at all
  (only possible when every cell has ``alpha == 0`` and the observation matches none).

Beyond the paper, options from its future work (section 6) are offered; their defaults
reproduce the paper exactly. ``clustering`` forms the cells by another clustering than
k-means: Ward's agglomerative clustering, a diagonal Gaussian mixture (whose cells fire
with the mixture's own per-feature widths instead of alpha), or Ward's clustering
constrained to the exploration's motion continuity (the ``stop`` fit parameter).
``centroids="random-sample"`` takes the centroids as formation samples drawn at random
instead of running k-means (a baseline: do the k-means centroids matter?).
``sparsity="threshold"`` or ``"kwta"`` suppresses weak responses at the end of
``transform``; :func:`population_sparsity` and :func:`active_fraction` measure how
sparse a pattern is.
"""

import json
import numbers

import numpy as np
import pyarrow as pa
from scipy import sparse
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils import check_random_state, gen_batches
from sklearn.utils.validation import check_is_fitted, validate_data

from vpce.encoding import kmeans_seeding
from vpce.encoding.clusterings import CLUSTERINGS
from vpce.io import METADATA_KEY

_ALPHAS = ("max", "mean")
_NORMALIZERS = ("minmax", "none")
_CENTROIDS = ("kmeans", "random-sample")
_SPARSITIES = ("none", "threshold", "kwta")
# Rows per chunk are chosen so a float64 copy of a chunk stays near 64 MiB, which bounds
# memory for the 100352-d flattened CNN features as well as for the 2048-d default.
_CHUNK_ELEMENTS = 2**23

# 128 float32 epsilons: far above the rounding of a float32 mean, far below the distance
# between two distinct images' features.
ALPHA_ROUNDING_FLOOR = 2.0**-16


def _row_batches(n_rows, n_features):
    return gen_batches(n_rows, max(1, _CHUNK_ELEMENTS // max(1, n_features)))


class VisualPlaceCells(TransformerMixin, BaseEstimator):
    """Ensemble of visual place cells formed by k-means on appearance features.

    Parameters
    ----------
    n_cells : int, default=100
        Number of place cells (k-means clusters); must not exceed the number of samples.
    alpha : {"max", "mean"}, default="max"
        Cell width: the largest member distance to the centroid (paper eq. 3), or the
        mean member distance (used at one point by the authors' code).
    normalize : {"minmax", "none"}, default="minmax"
        ``"minmax"`` applies eq. 5 per observation; ``"none"`` returns eq. 4 as is.
    n_init, max_iter, tol, random_state
        Passed to :class:`sklearn.cluster.KMeans` (Lloyd's algorithm, k-means++ seeding;
        for one init of float32 features the seeding's rows are found here, the same as
        scikit-learn's and faster: :mod:`vpce.encoding.kmeans_seeding`). With
        ``centroids="random-sample"`` only ``random_state`` is used.
    clustering : {"kmeans", "agglomerative", "gmm", "motion"}, default="kmeans"
        How the formation samples are grouped into cells. ``"kmeans"``: k-means (the
        paper). ``"agglomerative"``: Ward's agglomerative clustering (no random state).
        ``"motion"``: Ward's clustering on a graph that links each sample to the samples
        of its own stop and of the stops before and after it in exploration order (the
        ``stop`` fit parameter; without it each row is its own stop, in row order), so a
        cell is a stretch of the walk. For these three the centroid is the members' mean
        and the width alpha as for k-means. ``"gmm"``: a Gaussian mixture with diagonal
        covariances (``n_init``, ``max_iter``, ``tol``, ``random_state`` as for k-means);
        the centroid is its mean and each cell fires ``exp(-sum_j (f_j - c_ij)^2 / (2
        s_ij^2))`` with its own per-feature variances ``s_i^2`` (``variances_``) in place
        of alpha; ``alpha_`` then reports their root mean, and is not used.
    centroids : {"kmeans", "random-sample"}, default="kmeans"
        ``"kmeans"`` forms the cells by k-means (the paper). ``"random-sample"`` is a
        baseline: the centroids are ``n_cells`` distinct formation rows drawn uniformly
        at random (``random_state``), with no Lloyd iterations; each formation sample is
        then assigned to its nearest centroid (ties to the lowest cell index) and
        ``alpha`` is computed from those members exactly as for k-means.
    sparsity : {"none", "threshold", "kwta"}, default="none"
        Applied last in ``transform`` (after the normalisation). ``"threshold"`` sets
        activations below ``sparsity_threshold`` to 0 (values equal to it are kept);
        ``"kwta"`` (k-winners-take-all) keeps the ``sparsity_k`` largest activations of
        each observation and sets the rest to 0, ties going to the lower cell index, so
        exactly ``sparsity_k`` entries per row survive (a surviving entry that is itself
        0 stays 0). ``raw_activation`` is never sparsified.
    sparsity_threshold : float in [0, 1], default=0.5
        Threshold for ``sparsity="threshold"`` (ignored otherwise).
    sparsity_k : int, default=10
        Winners per observation for ``sparsity="kwta"``; with that option it must be
        between 1 and ``n_cells``.

    Attributes
    ----------
    cluster_centers_ : ndarray of shape (n_cells, n_features)
        Centroids, in the dtype of the training data (float32 stays float32).
    labels_ : ndarray of shape (n_samples,)
        Cell of each formation sample (absent on estimators rebuilt by ``cells_from_table``).
    counts_ : ndarray of shape (n_cells,)
        Members per cell.
    alpha_ : ndarray of shape (n_cells,)
        Cell widths in float64; 0 for cells whose members coincide with the centroid
        (and, as a guard, for a cell left without members).
    inertia_, n_iter_ : float, int
        From k-means (for ``centroids="random-sample"``: the sum of squared distances
        to the nearest centroid, and 0).
    sample_indices_ : ndarray of shape (n_cells,)
        Only with ``centroids="random-sample"``: the formation rows used as centroids.
    variances_ : ndarray of shape (n_cells, n_features)
        Only with ``clustering="gmm"``: each cell's per-feature variances (float64).
    n_features_in_ : int
        Feature width seen in ``fit``.
    """

    def __init__(
        self,
        n_cells=100,
        alpha="max",
        normalize="minmax",
        n_init=1,
        max_iter=300,
        tol=1e-4,
        random_state=None,
        centroids="kmeans",
        sparsity="none",
        sparsity_threshold=0.5,
        sparsity_k=10,
        clustering="kmeans",
    ):
        self.n_cells = n_cells
        self.alpha = alpha
        self.normalize = normalize
        self.n_init = n_init
        self.max_iter = max_iter
        self.tol = tol
        self.random_state = random_state
        self.centroids = centroids
        self.sparsity = sparsity
        self.sparsity_threshold = sparsity_threshold
        self.sparsity_k = sparsity_k
        self.clustering = clustering

    def fit(self, X, y=None, stop=None):
        """Form the place cells from formation features ``X`` (``y`` is ignored); ``stop``
        (one per row, in exploration order) is read by ``clustering="motion"`` only."""
        self._check_options()
        X = validate_data(self, X, dtype=[np.float64, np.float32])
        n_samples = X.shape[0]
        if self.n_cells > n_samples:
            raise ValueError(f"n_cells={self.n_cells} must be <= the number of samples, but got n_samples={n_samples}.")
        if self.centroids == "random-sample":
            return self._fit_random_sample(X)
        # scikit-learn's clusterings are imported by the fit: the jobs that only encode with
        # fitted cells (analyse_model, encode_probes, place_field_gallery) skip their 0.2 s.
        from sklearn.cluster import AgglomerativeClustering, KMeans

        if self.clustering in ("agglomerative", "motion"):
            graph = (
                motion_graph(stop if stop is not None else np.arange(n_samples))
                if self.clustering == "motion"
                else None
            )
            labels = AgglomerativeClustering(n_clusters=self.n_cells, linkage="ward", connectivity=graph).fit_predict(X)
            return self._fit_labels(X, labels)
        if self.clustering == "gmm":
            return self._fit_gmm(X)
        kmeans = KMeans(
            n_clusters=self.n_cells,
            init=self._kmeans_init(X),
            n_init=self.n_init,
            max_iter=self.max_iter,
            tol=self.tol,
            random_state=self.random_state,
            algorithm="lloyd",
        ).fit(X)
        self.cluster_centers_ = kmeans.cluster_centers_
        self.labels_ = kmeans.labels_
        self.inertia_ = kmeans.inertia_
        self.n_iter_ = kmeans.n_iter_
        self.counts_ = np.bincount(self.labels_, minlength=self.n_cells).astype(np.int64)
        self.alpha_ = self._cell_widths(X)
        return self

    def _kmeans_init(self, X):
        """What `KMeans` seeds from: scikit-learn's own k-means++, or for a single float32
        init whose float64 copy fits `MAX_COPY_BYTES` the rows that it would pick, found
        faster (`kmeans_plusplus_rows`). `KMeans` seeds on the data minus its column means
        and subtracts them from rows passed in, so it starts from the same centres, bit
        for bit, either way."""
        one_init = isinstance(self.n_init, numbers.Integral) and self.n_init == 1
        if not one_init or X.dtype != np.float32 or X.size * 8 > kmeans_seeding.MAX_COPY_BYTES:
            return "k-means++"
        X = np.ascontiguousarray(X)  # as KMeans copies it, so the means are summed alike
        random_state = check_random_state(self.random_state)
        rows = kmeans_seeding.kmeans_plusplus_rows(X - X.mean(axis=0), self.n_cells, random_state)
        return X[rows]

    def _fit_labels(self, X, labels):
        """Cells from a hard clustering: centroids the members' means, alpha from the members."""
        self.labels_ = labels.astype(np.int32)
        self.counts_ = np.bincount(self.labels_, minlength=self.n_cells).astype(np.int64)
        sums = np.zeros((self.n_cells, X.shape[1]))
        np.add.at(sums, self.labels_, X.astype(np.float64))
        self.cluster_centers_ = (sums / np.maximum(self.counts_, 1)[:, None]).astype(X.dtype)
        self.inertia_ = _within_cluster_squares(X, self.cluster_centers_, self.labels_)
        self.n_iter_ = 0
        self.alpha_ = self._cell_widths(X)
        return self

    def _fit_gmm(self, X):
        # In float64: scikit-learn's diagonal variances are E[x^2] - 2 E[x] mu + mu^2, which
        # in float32 cancels to below zero on a feature that is nearly constant (the
        # multimodal features have hundreds) and fails the fit.
        from sklearn.mixture import GaussianMixture

        X64 = X.astype(np.float64)
        mixture = GaussianMixture(
            n_components=self.n_cells,
            covariance_type="diag",
            n_init=self.n_init,
            max_iter=self.max_iter,
            tol=self.tol,
            random_state=self.random_state,
        ).fit(X64)
        self.labels_ = mixture.predict(X64).astype(np.int32)
        self.counts_ = np.bincount(self.labels_, minlength=self.n_cells).astype(np.int64)
        self.cluster_centers_ = mixture.means_.astype(X.dtype)
        self.variances_ = np.asarray(mixture.covariances_, dtype=np.float64)
        self.alpha_ = np.sqrt(self.variances_.mean(axis=1))
        self.inertia_ = _within_cluster_squares(X, self.cluster_centers_, self.labels_)
        self.n_iter_ = int(mixture.n_iter_)
        return self

    def _fit_random_sample(self, X):
        """Centroids = ``n_cells`` distinct formation rows; members = nearest centroid."""
        rng = check_random_state(self.random_state)
        self.sample_indices_ = rng.choice(X.shape[0], size=self.n_cells, replace=False)
        self.cluster_centers_ = X[self.sample_indices_].copy()
        centers = self.cluster_centers_.astype(np.float64)
        labels = np.empty(X.shape[0], dtype=np.int32)  # KMeans.labels_ dtype
        inertia = 0.0
        for rows in _row_batches(*X.shape):
            squared = _squared_distances(X[rows].astype(np.float64), centers)
            labels[rows] = np.argmin(squared, axis=1)  # first minimum: lowest cell index
            inertia += float(squared[np.arange(squared.shape[0]), labels[rows]].sum())
        self.labels_ = labels
        self.inertia_ = inertia
        self.n_iter_ = 0
        self.counts_ = np.bincount(self.labels_, minlength=self.n_cells).astype(np.int64)
        self.alpha_ = self._cell_widths(X)
        return self

    def _check_options(self):
        if isinstance(self.n_cells, bool) or not isinstance(self.n_cells, (int, np.integer)):
            raise TypeError(f"n_cells must be an int, got {self.n_cells!r}.")
        if self.n_cells < 1:
            raise ValueError(f"n_cells must be >= 1, got n_cells={self.n_cells}.")
        if self.alpha not in _ALPHAS:
            raise ValueError(f"alpha must be one of {_ALPHAS}, got {self.alpha!r}.")
        if self.normalize not in _NORMALIZERS:
            raise ValueError(f"normalize must be one of {_NORMALIZERS}, got {self.normalize!r}.")
        if self.centroids not in _CENTROIDS:
            raise ValueError(f"centroids must be one of {_CENTROIDS}, got {self.centroids!r}.")
        if self.clustering not in CLUSTERINGS:
            raise ValueError(f"clustering must be one of {CLUSTERINGS}, got {self.clustering!r}.")
        if self.centroids == "random-sample" and self.clustering != "kmeans":
            raise ValueError(
                f"centroids='random-sample' replaces k-means; it needs clustering='kmeans', got {self.clustering!r}."
            )
        if self.sparsity not in _SPARSITIES:
            raise ValueError(f"sparsity must be one of {_SPARSITIES}, got {self.sparsity!r}.")
        threshold = self.sparsity_threshold
        if (
            isinstance(threshold, bool)
            or not isinstance(threshold, (int, float, np.integer, np.floating))
            or not 0.0 <= threshold <= 1.0
        ):
            raise ValueError(f"sparsity_threshold must be a number in [0, 1], got {threshold!r}.")
        k = self.sparsity_k
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"sparsity_k must be an int >= 1, got {k!r}.")
        if self.sparsity == "kwta" and k > self.n_cells:
            raise ValueError(f"sparsity_k={k} must be <= n_cells={self.n_cells} when sparsity='kwta'.")

    def _cell_widths(self, X):
        # Member distances come from explicit differences, not the ||f||^2 - 2f.c + ||c||^2
        # expansion, so a member on its centroid gives exactly 0 and alpha is not inflated
        # by cancellation.
        distances = np.empty(X.shape[0])
        centers = self.cluster_centers_.astype(np.float64)
        for rows in _row_batches(*X.shape):
            diff = X[rows].astype(np.float64) - centers[self.labels_[rows]]
            distances[rows] = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        widths = np.zeros(self.n_cells)
        if self.alpha == "max":
            np.maximum.at(widths, self.labels_, distances)
        else:
            sums = np.bincount(self.labels_, weights=distances, minlength=self.n_cells)
            np.divide(sums, self.counts_, out=widths, where=self.counts_ > 0)
        rounding = (widths <= ALPHA_ROUNDING_FLOOR * np.linalg.norm(centers, axis=1)) & (self.counts_ > 0)
        if rounding.any():
            first_member = np.full(self.n_cells, -1)
            order = np.arange(len(self.labels_))[::-1]
            first_member[self.labels_[order]] = order  # the last write per cell is its first member
            self.cluster_centers_[rounding] = X[first_member[rounding]]
            widths[rounding] = 0.0
        return widths

    def transform(self, X):
        """Activation pattern of each observation: eq. 4, min-max normalised (eq. 5) by default.

        The normalisation is evaluated from the RBF exponents: eq. 5 is unchanged when all
        ``A_i`` are scaled by one positive factor, so rescaling by ``1 / max A`` lets a
        row whose raw activations all underflow to 0 still get its true pattern. Wherever
        the raw values are representable this equals eq. 5 applied to ``raw_activation``.
        """
        self._check_options()  # normalize may have been changed by set_params after fit
        if self.normalize == "none":
            return self._sparsify(self.raw_activation(X))
        out = []
        for exponent in self._exponent_batches(X):
            lowest = exponent.min(axis=1, keepdims=True)
            # Rows where no cell fires (all exponents inf) are shifted by 0 so they stay 0.
            shift = np.where(np.isfinite(lowest), lowest, 0.0)
            span = np.expm1(-(exponent.max(axis=1, keepdims=True) - shift))
            # (A - min A) / (max A - min A) with A / max A = exp(-(exponent - lowest));
            # expm1 makes the top cell exactly 1 and the bottom cell exactly 0.
            numerator = np.expm1(-(exponent - shift)) - span
            normalized = np.ones_like(numerator)  # flat rows with a positive value
            np.divide(numerator, -span, out=normalized, where=span < 0)
            out.append(normalized)
        return self._sparsify(np.concatenate(out))

    def apply_sparsity(self, activations):
        """This estimator's ``sparsity`` option applied to activations ``transform`` gave
        without it (a copy), so several sparsity settings can share one ``transform``."""
        self._check_options()
        return self._sparsify(np.array(activations, dtype=np.float64, copy=True))

    def _sparsify(self, activations):
        """The ``sparsity`` option, applied in place to the output of ``transform``."""
        if self.sparsity == "threshold":
            activations[activations < self.sparsity_threshold] = 0.0
        elif self.sparsity == "kwta":
            activations = _k_winners_take_all(activations, self.sparsity_k)
        return activations

    def raw_activation(self, X):
        """Unnormalised activations ``A_i(f)`` of eq. 4, shape (n_samples, n_cells), float64."""
        return np.concatenate([np.exp(-exponent) for exponent in self._exponent_batches(X)])

    def _exponent_batches(self, X):
        """Yield ``||f - c_i||^2 / (2 alpha_i^2)`` per row chunk; inf where the RBF is 0."""
        check_is_fitted(self, ("cluster_centers_", "alpha_"))
        X = validate_data(self, X, dtype=[np.float64, np.float32], reset=False)
        centers = self.cluster_centers_.astype(np.float64)
        if self.clustering == "gmm":
            yield from _diagonal_exponents(X, centers, self.variances_)
            return
        scale = 2.0 * self.alpha_**2
        degenerate = scale == 0
        for rows in _row_batches(*X.shape):
            squared = _squared_distances(X[rows].astype(np.float64), centers)
            exponent = np.full_like(squared, np.inf)
            with np.errstate(over="ignore"):  # overflow to inf is the RBF's limit value
                np.divide(squared, scale, out=exponent, where=~degenerate)
            exponent[:, degenerate] = np.where(squared[:, degenerate] == 0, 0.0, np.inf)
            yield exponent


def motion_graph(stop):
    """Connectivity of ``clustering="motion"``: a sparse (n, n) graph linking every pair of
    samples of one stop or of two stops adjacent in exploration order (stops are numbered
    in that order; gaps in the numbering do not break the chain)."""
    stop = np.asarray(stop)
    order = np.unique(stop, return_inverse=True)[1]  # 0 .. n_stops - 1, in stop order
    rows, cols = [], []
    members = [np.flatnonzero(order == s) for s in range(order.max() + 1)]
    for s, here in enumerate(members):
        linked = np.concatenate([here, members[s + 1]]) if s + 1 < len(members) else here
        rows.append(np.repeat(linked, len(linked)))
        cols.append(np.tile(linked, len(linked)))
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    graph = sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(stop), len(stop))).tocsr()
    graph.data[:] = 1.0
    return graph


def _within_cluster_squares(X, centers, labels):
    """Sum of squared distances of the samples to their cell's centroid (float64)."""
    total = 0.0
    centers = centers.astype(np.float64)
    for rows in _row_batches(*X.shape):
        diff = X[rows].astype(np.float64) - centers[labels[rows]]
        total += float(np.einsum("ij,ij->", diff, diff))
    return total


def _diagonal_exponents(X, centers, variances):
    """``sum_j (f_j - c_ij)^2 / (2 s_ij^2)`` per row chunk: a diagonal Gaussian's exponent."""
    precision = 0.5 / variances
    constant = np.einsum("ij,ij->i", centers**2, precision)[None, :]
    for rows in _row_batches(*X.shape):
        chunk = X[rows].astype(np.float64)
        exponent = chunk**2 @ precision.T - 2.0 * chunk @ (centers * precision).T + constant
        yield np.maximum(exponent, 0.0)  # rounding below 0 is a distance of 0


def _k_winners_take_all(activations, k):
    """Keep the ``k`` largest entries of each row, zero the rest; ties to the lower column."""
    # A stable sort of the negated values puts equal values in column order.
    winners = np.argsort(-activations, axis=1, kind="stable")[:, :k]
    out = np.zeros_like(activations)
    rows = np.arange(activations.shape[0])[:, None]
    out[rows, winners] = activations[rows, winners]
    return out


def population_sparsity(activations):
    """Treves-Rolls population sparseness of each observation, shape (n_samples,).

    ``S = (mean_i a_i)^2 / mean_i(a_i^2)`` over the cells of a row: 1 when every cell
    fires equally (dense), ``1 / n_cells`` when exactly one cell fires (sparsest). It is
    undefined (0/0) for a row in which no cell fires; such rows get NaN (use ``np.nanmean``
    to average, and :func:`active_fraction`, which is 0 there, to count them).
    Activations must be finite and non-negative.
    """
    a = _activation_matrix(activations)
    n_cells = a.shape[1]
    total = a.sum(axis=1)
    squares = np.einsum("ij,ij->i", a, a)
    out = np.full(a.shape[0], np.nan)
    np.divide(total**2, n_cells * squares, out=out, where=squares > 0)
    return out


def active_fraction(activations):
    """Fraction of cells with a non-zero (> 0) activation in each observation, (n_samples,)."""
    a = _activation_matrix(activations)
    return np.count_nonzero(a > 0, axis=1) / a.shape[1]


def _activation_matrix(activations):
    a = np.asarray(activations, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] == 0:
        raise ValueError(f"activations must be 2-d with at least one cell, got {a.shape}.")
    if not np.isfinite(a).all() or (a < 0).any():
        raise ValueError("activations must be finite and non-negative.")
    return a


def _squared_distances(X, centers):
    """Squared Euclidean distances in float64, accurate near 0, exactly 0 for equal vectors.

    The ||f||^2 - 2 f.c + ||c||^2 expansion uses one matrix product, but cancels badly for
    large-magnitude features. Both sides are therefore centred on the mean centroid, and
    entries small enough to lie within the expansion's rounding-error bound are recomputed
    from explicit differences, which are exact for coincident vectors; every negative
    result of the expansion falls under that bound, so none is returned.
    """
    origin = centers.mean(axis=0)
    Xc = X - origin
    Cc = centers - origin
    x_sq = np.einsum("ij,ij->i", Xc, Xc)[:, None]
    c_sq = np.einsum("ij,ij->i", Cc, Cc)[None, :]
    squared = x_sq + c_sq - 2.0 * (Xc @ Cc.T)
    # Worst-case rounding error of the expansion is about 2 d eps (||f||^2 + ||c||^2).
    bound = 4.0 * (X.shape[1] + 2) * np.finfo(np.float64).eps * (x_sq + c_sq)
    rows, cols = np.nonzero(squared <= bound)
    diff = X[rows] - centers[cols]
    squared[rows, cols] = np.einsum("ij,ij->i", diff, diff)
    return squared


def clustering_quality(X, labels, *, sample_size=None, random_state=None):
    """Silhouette, Davies-Bouldin and Calinski-Harabasz scores of a labelling (paper 4.2).

    All three are undefined unless 2 <= n_labels <= n_samples - 1 (a single cluster, or
    every point its own cluster); scikit-learn raises there, this returns NaN for each so
    that a sweep over k keeps going. ``sample_size`` and ``random_state`` go to
    ``silhouette_score``, whose exact form is quadratic in the number of samples.
    """
    from sklearn.metrics import calinski_harabasz_score, davies_bouldin_score, silhouette_score

    labels = np.asarray(labels)
    n_labels = np.unique(labels).size
    if not 2 <= n_labels <= labels.shape[0] - 1:
        return {"silhouette": np.nan, "davies_bouldin": np.nan, "calinski_harabasz": np.nan}
    return {
        "silhouette": float(silhouette_score(X, labels, sample_size=sample_size, random_state=random_state)),
        "davies_bouldin": float(davies_bouldin_score(X, labels)),
        "calinski_harabasz": float(calinski_harabasz_score(X, labels)),
    }


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable: {value!r}")


def cells_to_table(model, metadata):
    """One row per place cell, so that a cells file alone can encode new observations.

    Columns: ``cell`` (int64), ``alpha`` (float64), ``count`` (int64) and ``centroid``
    (fixed-size list of float32), and for ``clustering="gmm"`` ``variance`` (fixed-size
    list of float64, the cells' widths). Schema metadata key ``b"vpce"`` holds a JSON document
    (sorted keys, so output is deterministic): ``metadata`` plus ``params`` (the
    estimator's ``get_params()``) and ``n_features_in``.
    """
    check_is_fitted(model, ("cluster_centers_", "alpha_", "counts_"))
    clash = {"params", "n_features_in"} & set(metadata)
    if clash:
        raise ValueError(f"metadata must not use the reserved keys {sorted(clash)}.")
    n_cells, n_features = model.cluster_centers_.shape
    document = {**metadata, "params": model.get_params(), "n_features_in": model.n_features_in_}
    centroids = pa.FixedSizeListArray.from_arrays(
        pa.array(model.cluster_centers_.astype(np.float32).ravel(), type=pa.float32()),
        n_features,
    )
    columns = {
        "cell": pa.array(np.arange(n_cells, dtype=np.int64)),
        "alpha": pa.array(np.asarray(model.alpha_, dtype=np.float64)),
        "count": pa.array(np.asarray(model.counts_, dtype=np.int64)),
        "centroid": centroids,
    }
    if model.get_params()["clustering"] == "gmm":  # the cells' own widths, in place of alpha
        columns["variance"] = pa.FixedSizeListArray.from_arrays(
            pa.array(np.asarray(model.variances_, dtype=np.float64).ravel(), type=pa.float64()), n_features
        )
    return pa.table(columns, metadata={METADATA_KEY: json.dumps(document, sort_keys=True, default=_json_default)})


def cells_from_table(table):
    """Rebuild a fitted :class:`VisualPlaceCells` from a table made by ``cells_to_table``.

    ``transform`` works; ``labels_``, ``inertia_`` and ``n_iter_`` are not stored and so
    are absent. Centroids come back as float32, as stored.
    """
    document = json.loads(table.schema.metadata[METADATA_KEY])
    table = table.sort_by("cell")
    n_features = document["n_features_in"]
    if not pa.types.is_fixed_size_list(table.schema.field("centroid").type):
        raise ValueError("column 'centroid' must be a fixed-size list.")
    if table.schema.field("centroid").type.list_size != n_features:
        raise ValueError(
            f"centroid width {table.schema.field('centroid').type.list_size} does not match n_features_in={n_features}."
        )
    cells = table.column("cell").to_numpy()
    if not np.array_equal(cells, np.arange(table.num_rows)):
        raise ValueError("column 'cell' must number the cells 0 .. n_cells - 1.")
    model = VisualPlaceCells(**document["params"])
    if model.n_cells != table.num_rows:
        raise ValueError(f"n_cells={model.n_cells} but the table has {table.num_rows} cells.")
    flat = table.column("centroid").combine_chunks().flatten()
    model.cluster_centers_ = flat.to_numpy().astype(np.float32).reshape(table.num_rows, n_features)
    model.alpha_ = table.column("alpha").to_numpy().astype(np.float64)
    model.counts_ = table.column("count").to_numpy().astype(np.int64)
    model.n_features_in_ = n_features
    if model.clustering == "gmm":
        if "variance" not in table.column_names:
            raise ValueError("a clustering='gmm' cells table needs its 'variance' column.")
        variances = table.column("variance").combine_chunks().flatten().to_numpy()
        model.variances_ = variances.astype(np.float64).reshape(table.num_rows, n_features)
    return model
