"""Time VisualPlaceCells.fit / transform at paper scale, against bare scikit-learn baselines.

Sizes follow the paper's largest setting: 8000 images split 80/20 (6400 formation,
1600 evaluation), 2048-d CNN features, k = 500 place cells. Targets on the project's
2-core machine: fit within 60 s, transform within 1 s. Run:

    .venv/bin/python benchmarks/bench_place_cells.py
"""

import time

import numpy as np
from sklearn.cluster import KMeans
from sklearn.metrics.pairwise import euclidean_distances
from threadpoolctl import threadpool_info

from vpce.encoding.place_cells import VisualPlaceCells

N_FORMATION, N_EVALUATION, N_FEATURES = 6400, 1600, 2048
N_BLOBS, N_CELLS, SEED = 50, 500, 0
REPEATS = 3  # transform-sized timings are short: report the best of a few


def mixture(n_samples, centres, rng):
    """Gaussian blobs around ``centres``, float32 like the extracted features."""
    members = rng.integers(len(centres), size=n_samples)
    noise = rng.standard_normal((n_samples, centres.shape[1]), dtype=np.float32)
    return centres[members] + noise


def timed(function, repeats=1):
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def main():
    rng = np.random.default_rng(SEED)
    centres = 3.0 * rng.standard_normal((N_BLOBS, N_FEATURES), dtype=np.float32)
    formation = mixture(N_FORMATION, centres, rng)
    evaluation = mixture(N_EVALUATION, centres, rng)

    print(
        f"formation {formation.shape} {formation.dtype}, evaluation {evaluation.shape}, "
        f"{N_BLOBS} blobs, n_cells={N_CELLS}"
    )
    for pool in threadpool_info():
        print(
            f"threadpool: {pool['internal_api']} ({pool['user_api']}) "
            f"num_threads={pool['num_threads']} {pool.get('architecture', '')}"
        )

    model = VisualPlaceCells(n_cells=N_CELLS, random_state=SEED)
    seconds, _ = timed(lambda: model.fit(formation))
    print(
        f"VisualPlaceCells.fit           {seconds:8.3f} s  (n_iter={model.n_iter_}, "
        f"centres {model.cluster_centers_.dtype}, target 60 s)"
    )
    kmeans = KMeans(
        n_clusters=N_CELLS,
        n_init=model.n_init,
        max_iter=model.max_iter,
        tol=model.tol,
        random_state=SEED,
        algorithm="lloyd",
    )
    seconds, _ = timed(lambda: kmeans.fit(formation))
    print(f"baseline KMeans.fit            {seconds:8.3f} s  (n_iter={kmeans.n_iter_})")

    seconds, activations = timed(lambda: model.transform(evaluation), REPEATS)
    print(
        f"VisualPlaceCells.transform     {seconds:8.3f} s  -> {activations.shape} "
        f"{activations.dtype}, finite={np.isfinite(activations).all()} (target 1 s)"
    )
    seconds, _ = timed(lambda: model.raw_activation(evaluation), REPEATS)
    print(f"VisualPlaceCells.raw_activation{seconds:8.3f} s")
    seconds, _ = timed(lambda: euclidean_distances(evaluation, model.cluster_centers_, squared=True), REPEATS)
    print(f"baseline euclidean_distances   {seconds:8.3f} s  (float32 in, squared)")
    print(
        f"cells: alpha median {np.median(model.alpha_):.2f}, "
        f"members per cell min {model.counts_.min()} max {model.counts_.max()}, "
        f"cells with alpha 0: {int((model.alpha_ == 0).sum())}"
    )


if __name__ == "__main__":
    main()
