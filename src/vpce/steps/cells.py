"""Steps of `rules/cells.smk`: form the place cells, encode observations and probes, Table 1,
and the figures of one model."""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_info

from vpce.io import (
    atomic_output,
    read_aligned_vectors,
    read_metadata,
    read_vectors,
    vector_table,
    write_csv,
    write_table,
)
from vpce.steps.files import (
    clustering_of,
    evaluation_obs_ids,
    formation_features,
    images_of,
    kmeans_rows,
    model_key_columns,
    read_cells,
    read_model,
    read_poses,
    with_clustering_column,
)
from vpce.world.arena import optional_arena

log = logging.getLogger("vpce.steps.cells")

QUALITY_COLUMNS = ["arena", "method", "k", "silhouette", "davies_bouldin", "calinski_harabasz", "n_formation"]


def fitted_cells(features_file: str, observations_file: str, model: dict, options: dict, random_state: int):
    """Form the place cells of `model` (arena, method, k, seed) on the formation split; return
    the cells table and the Table 1 metrics."""
    from vpce.encoding.place_cells import VisualPlaceCells, cells_to_table
    from vpce.encoding.place_cells import clustering_quality as quality_metrics

    stop, X = formation_features(features_file, observations_file)
    clustering = clustering_of(model)
    log.info("%s: %d formation observations x %d features, k = %d", clustering, *X.shape, model["k"])
    log.info("thread pools: %s", [(pool["internal_api"], pool["num_threads"]) for pool in threadpool_info()])
    started = time.perf_counter()
    cells = VisualPlaceCells(n_cells=model["k"], clustering=clustering, random_state=random_state, **options)
    cells.fit(X, stop=stop)
    log.info("%s done in %.1f s (%d iterations)", clustering, time.perf_counter() - started, cells.n_iter_)
    metadata = {
        "kind": "cells",
        "model": model,
        "features": read_metadata(features_file),
        "n_formation": int(X.shape[0]),
        "inertia": float(cells.inertia_),
        "n_iter": int(cells.n_iter_),
        "observations": read_metadata(observations_file).get("camera", {}),
    }
    quality = quality_metrics(X, cells.labels_)
    quality["n_formation"] = int(X.shape[0])
    return cells_to_table(cells, metadata), quality


def fit_cells(
    features_file: str,
    observations_file: str,
    model: dict,
    options: dict,
    random_state: int,
    cells_output: str,
    quality_output: str,
    evaluation_output: str,
) -> None:
    """`model`: the arena, method, k and seed of the fit, recorded with its Table 1 metrics.
    The evaluation split is encoded by the cells as read back from `cells_output`, so its
    activations are those any later job computes from that file."""
    cells, quality = fitted_cells(features_file, observations_file, model, options, random_state)
    quality.update(model)
    write_table(cells_output, cells)
    with atomic_output(quality_output) as temporary:
        temporary.write_text(json.dumps(quality, sort_keys=True, indent=1))
    encode(cells_output, features_file, observations_file, evaluation_output)


def activations_table(cells_file: str, features_file: str, keep_obs_ids=None):
    """Activations of the observations in a features file (optionally only `keep_obs_ids`)."""
    cells = read_cells(cells_file)
    obs_ids, features = read_vectors(features_file, "feature")
    if keep_obs_ids is not None:
        mask = np.isin(obs_ids, keep_obs_ids)
        obs_ids, features = obs_ids[mask], features[mask]
    metadata = {
        "kind": "activations",
        "model": read_model(cells_file),
        "cells_file": str(cells_file),
        "features_file": str(features_file),
        "n_cells": int(cells.n_cells),
    }
    return vector_table(obs_ids, "activation", cells.transform(features), metadata)


def encode(cells_file: str, features_file: str, observations_file: str | None, output: str) -> None:
    """Activations of a features file; of its evaluation split when `observations_file` is given."""
    keep = evaluation_obs_ids(observations_file) if observations_file else None
    write_table(output, activations_table(cells_file, features_file, keep))


def encode_each(encodings: list[tuple[str, str, str]]) -> None:
    """Each (cells, features, output) in turn: all probe activations of a seed in one job,
    as each takes about a job's start-up."""
    for cells_file, features_file, output in encodings:
        encode(cells_file, features_file, None, output)


def quality_table(rows: list[dict]) -> pd.DataFrame:
    """Table 1 rows, sorted by model; with a clustering column when any model has one."""
    table = with_clustering_column(pd.DataFrame(rows))
    columns = model_key_columns(table)
    return table[[*columns, *QUALITY_COLUMNS[3:]]].sort_values(columns).reset_index(drop=True)


def clustering_quality(quality_files: list[str], table_output: str, figure_output: str) -> None:
    from vpce.figures import clustering_quality_figure, save_figure

    table = quality_table([json.loads(Path(path).read_text()) for path in quality_files])
    write_csv(table_output, table)
    save_figure(clustering_quality_figure(kmeans_rows(table)), figure_output)  # over k: k-means


def compare_clusterings(tables: dict, dense_variant: str, table_output: str, figure_output: str) -> None:
    """`tables`: the seed's `quality` and `spatial` tables (CSV paths), and its
    `place_fields`, `place_cells` and `decoding` when the analysis ran."""
    from vpce.analysis.clusterings import clustering_comparison
    from vpce.figures import clusterings_figure, save_figure

    read = {key: pd.read_csv(path) for key, path in tables.items()}
    table = clustering_comparison(
        read["quality"],
        read["spatial"],
        read.get("place_fields"),
        read.get("place_cells"),
        read.get("decoding"),
        dense_variant=dense_variant,
    )
    write_csv(table_output, table)
    save_figure(clusterings_figure(table), figure_output)


def model_figure_data(observations_file: str, features_file: str, cells_file: str, activations_file: str) -> dict:
    """Real outputs for the activation-example and pipeline figures: the first evaluation observation."""
    from sklearn.decomposition import PCA

    poses = read_poses(observations_file, ["obs_id", "x", "y", "theta", "split"])
    features = read_aligned_vectors(features_file, "feature", poses, observations_file)
    formation = (poses["split"] == "formation").to_numpy()
    formation_ids, X = poses["obs_id"].to_numpy()[formation], features[formation]
    model = read_cells(cells_file)
    labels = model.raw_activation(X).argmax(axis=1)
    pca = PCA(n_components=2, random_state=0).fit(X)
    obs_ids, activations = read_vectors(activations_file, "activation")
    query = int(obs_ids[0])
    poses = poses.drop(columns="split").set_index("obs_id")
    return {
        "pose": poses.loc[query].to_dict() | {"obs_id": query},
        "query_image": images_of(observations_file, [query])[0],
        "activation": activations[0],
        "sample_images": images_of(observations_file, formation_ids[:4]),
        "projected": pca.transform(X),
        "labels": labels,
        "projected_centres": pca.transform(model.cluster_centers_),
        "query_point": pca.transform(features[poses.index.get_loc(query)][None])[0],
    }


def model_figures(
    arena_file: str | None, files: dict, model: dict, activation_output: str, pipeline_output: str
) -> None:
    """`files`: the model's observations, features, cells and evaluation activations."""
    from vpce.figures import activation_example_figure, pipeline_figure, save_figure

    data = model_figure_data(files["observations"], files["features"], files["cells"], files["activations"])
    title = f"{model['arena']} arena, {model['method']} features, k = {model['k']}"
    arena = optional_arena(arena_file)
    save_figure(
        activation_example_figure(arena, data["pose"], data["query_image"], data["activation"], title),
        activation_output,
    )
    save_figure(
        pipeline_figure(
            data["sample_images"],
            data["projected"],
            data["labels"],
            data["projected_centres"],
            data["query_image"],
            data["query_point"],
            data["activation"],
            title,
        ),
        pipeline_output,
    )
