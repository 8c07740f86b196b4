"""Time k-means++ seeding and the whole k-means fit of `fit_cells`: scikit-learn's own against
`kmeans_plusplus_rows` (vpce.encoding.kmeans_seeding), in one run, rounds alternating.

Usage:
    .venv/bin/python benchmarks/bench_kmeans_seeding.py \\
        [--features results/seed1/open/features/multimodal.parquet \\
         --observations results/seed1/open/observations.parquet] [--k 500] [--rounds 2]

With a features file it seeds on that walk's formation split (as `fit_cells` does); without,
on float32 blobs of the paper-scale multimodal shape (5,222 x 7,364). Prints, each round,
the seconds of either seeding and whether they pick the same rows, then the seconds of
`KMeans(init="k-means++").fit` and `VisualPlaceCells.fit` and whether their centres,
labels, inertia and iterations are the same.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from sklearn.cluster import KMeans, kmeans_plusplus

from vpce.encoding.kmeans_seeding import kmeans_plusplus_rows
from vpce.encoding.place_cells import VisualPlaceCells


def formation_matrix(features, observations, seed):
    if features is None:
        rng = np.random.default_rng(seed)
        centres = 3.0 * rng.standard_normal((50, 7364), dtype=np.float32)
        return centres[rng.integers(50, size=5222)] + rng.standard_normal((5222, 7364), dtype=np.float32)
    from vpce.steps.files import formation_features

    return formation_features(str(features), str(observations))[1]


def timed(function):
    started = time.perf_counter()
    result = function()
    return time.perf_counter() - started, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--features")
    parser.add_argument("--observations")
    parser.add_argument("--k", type=int, default=500)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if (args.features is None) != (args.observations is None):
        parser.error("--features and --observations go together")

    X = formation_matrix(args.features, args.observations, args.seed)
    centred = X - X.mean(axis=0)
    print(f"formation {X.shape} {X.dtype}, k = {args.k}, seed {args.seed}")
    for round_ in range(1, args.rounds + 1):
        sklearn_s, (_, expected) = timed(lambda: kmeans_plusplus(centred, args.k, random_state=args.seed))
        ours_s, rows = timed(lambda: kmeans_plusplus_rows(centred, args.k, np.random.RandomState(args.seed)))
        print(
            f"round {round_} seeding: scikit-learn {sklearn_s:6.1f} s, kmeans_plusplus_rows {ours_s:6.1f} s "
            f"({sklearn_s / ours_s:.2f}x); same rows: {np.array_equal(rows, expected)}",
            flush=True,
        )
    for round_ in range(1, args.rounds + 1):
        options = dict(n_init=1, max_iter=300, tol=1e-4, random_state=args.seed)
        sklearn_s, kmeans = timed(lambda: KMeans(args.k, algorithm="lloyd", **options).fit(X))
        ours_s, cells = timed(lambda: VisualPlaceCells(n_cells=args.k, **options).fit(X))
        same = (
            np.array_equal(cells.cluster_centers_, kmeans.cluster_centers_)
            and np.array_equal(cells.labels_, kmeans.labels_)
            and (cells.inertia_, cells.n_iter_) == (kmeans.inertia_, kmeans.n_iter_)
        )
        print(
            f"round {round_} fit: KMeans {sklearn_s:6.1f} s, VisualPlaceCells {ours_s:6.1f} s "
            f"({sklearn_s / ours_s:.2f}x, {cells.n_iter_} iterations); same cells: {same}",
            flush=True,
        )


if __name__ == "__main__":
    main()
