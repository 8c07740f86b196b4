"""scikit-learn's k-means++ seeding of float32 data, with the same draws and the same centres,
in a third of the time.

For float32 data scikit-learn computes each seeding step's distances in float64 from chunks
of the data that it converts to float64 again at every step (with their squared norms). At
k = 500 on the paper-scale multimodal features (5,222 x 7,364) the seeding is nine tenths
of the k-means fit, and that conversion two thirds of the seeding. Here the data is
converted and its norms computed once; each step then runs the same float64 products on
the same chunks (scikit-learn's chunk size), stores the distances in float32 as
scikit-learn does, and draws from the random state in the same order, so the chosen rows
are the same, bit for bit (``tests/test_place_cells.py`` compares them with
``sklearn.cluster.kmeans_plusplus``).
It holds one float64 copy of the data (8 bytes a value: 308 MB for that matrix), so it is
for matrices whose copy fits `MAX_COPY_BYTES`; larger ones are left to scikit-learn, which
picks the same rows in more time.
"""

import math

import numpy as np
from sklearn.utils import gen_batches
from sklearn.utils.extmath import row_norms

# 1 GiB: the paper-scale matrices take a third of it; a formation split of about 18,200
# images of multimodal features (7,364 values each) fills it.
MAX_COPY_BYTES = 2**30


def _upcast_chunk_rows(n_rows, n_other_rows, n_features):
    """Rows of scikit-learn's float64 chunks (`_euclidean_distances_upcast`): about a tenth
    more memory than the float32 operands and their distances take, at least 10 MiB."""
    budget = max(((n_rows + n_other_rows) * n_features + n_rows * n_other_rows) / 10, 10 * 2**17)
    linear = 2 * n_features
    return max(int((-linear + math.sqrt(linear**2 + 4 * budget)) / 2), 1)


def _squared_distances(data64, norms64, rows):
    """float32 squared distances from data rows `rows` to every row, computed in float64."""
    n_samples, n_features = data64.shape
    distances = np.empty((len(rows), n_samples), dtype=np.float32)
    chunk = _upcast_chunk_rows(len(rows), n_samples, n_features)
    for row_slice in gen_batches(len(rows), chunk):
        centres = data64[rows[row_slice]]
        centre_norms = norms64[rows[row_slice]][:, None]
        for sample_slice in gen_batches(n_samples, chunk):
            block = -2 * (centres @ data64[sample_slice].T)
            block += centre_norms
            block += norms64[sample_slice][None, :]
            distances[row_slice, sample_slice] = block.astype(np.float32, copy=False)
    np.maximum(distances, 0, out=distances)
    return distances


def kmeans_plusplus_rows(data, n_clusters, random_state):
    """Rows of `data` (float32, 2-d, C order; `KMeans` seeds on the data minus its column
    means) that greedy k-means++ seeding picks with `random_state` (a ``RandomState``, whose
    draws it consumes as scikit-learn's does): each centre the best of ``2 + log(k)``
    candidates drawn in proportion to the squared distance to the nearest centre so far."""
    if data.dtype != np.float32 or data.ndim != 2 or not data.flags.c_contiguous:
        order = "C" if data.flags.c_contiguous else "non-C"
        raise ValueError(
            f"k-means++ seeding here is for 2-d float32 data in C order, not {data.ndim}-d {data.dtype} {order}"
        )
    n_samples = data.shape[0]
    data64 = data.astype(np.float64)
    norms64 = row_norms(data64, squared=True)
    # Unit weights in float32, as scikit-learn's: its weighted sums and its weighted first
    # draw are reproduced as it computes them, which keeps the rows and the random state's
    # draws the same.
    weights = np.ones(n_samples, dtype=data.dtype)
    n_trials = 2 + int(np.log(n_clusters))

    rows = np.full(n_clusters, -1, dtype=int)
    rows[0] = random_state.choice(n_samples, p=weights / weights.sum())
    closest = _squared_distances(data64, norms64, rows[:1])
    potential = closest @ weights
    for centre in range(1, n_clusters):
        draws = random_state.uniform(size=n_trials) * potential
        candidates = np.searchsorted(np.cumsum(weights * closest), draws)
        np.clip(candidates, None, closest.size - 1, out=candidates)
        distances = _squared_distances(data64, norms64, candidates)
        np.minimum(closest, distances, out=distances)
        potentials = distances @ weights.reshape(-1, 1)
        best = np.argmin(potentials)
        potential, closest = potentials[best], distances[best]
        rows[centre] = candidates[best]
    return rows
