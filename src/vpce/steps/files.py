"""Readers of the workflow's own file kinds, shared by the steps (observations, features,
cells, activations, probes), each checking what it joins."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from vpce.analysis.model import ModelData
from vpce.config import parse_model_label
from vpce.encoding.clusterings import KMEANS
from vpce.io import decode_rgb_png, read_aligned_vectors, read_metadata, read_vectors
from vpce.validation import load_yaml

# What names a model in a seed's tables; a model of a clustering other than k-means also
# has `clustering` (the column appears only when such a model is configured, so that the
# k-means tables stay as they are).
MODEL_COLUMNS = ("arena", "method", "k")
CLUSTERING = "clustering"


def files_under(files: dict, prefix: str) -> dict:
    """The inputs of one group of a job that reads several (its keys `<prefix>.<key>`, as the
    workflow names them), keyed by `<key>`."""
    return {key.removeprefix(f"{prefix}."): path for key, path in files.items() if key.startswith(f"{prefix}.")}


def read_yaml(path: str):
    """A YAML resource the workflow reads (published values, literature)."""
    with open(path) as handle:
        return load_yaml(handle.read())


def model_of(wildcards) -> dict:
    """A per-model job's model: its arena, method, k (and clustering, when not k-means) and
    seed, recorded in what it writes. The `k` wildcard is the model's label."""
    return labelled_model(wildcards.arena, wildcards.method, wildcards.k, wildcards.seed)


def labelled_model(arena: str, method: str, label: str, seed) -> dict:
    """The model of an arena, a method and a model label (k, and the clustering when not
    k-means), in one seed."""
    k, clustering = parse_model_label(label)
    model = {"arena": arena, "method": method, "k": k}
    if clustering != KMEANS:
        model[CLUSTERING] = clustering
    return {**model, "seed": int(seed)}


def clustering_of(model: dict) -> str:
    return model.get(CLUSTERING, KMEANS)


def model_columns(model: dict) -> dict:
    columns = [*MODEL_COLUMNS, CLUSTERING] if CLUSTERING in model else MODEL_COLUMNS
    return {column: model[column] for column in columns}


def with_model_columns_first(table: pd.DataFrame, model: dict) -> pd.DataFrame:
    """`table` (changed in place and returned) with the columns naming `model` in front."""
    for position, (column, value) in enumerate(model_columns(model).items()):
        table.insert(position, column, value)
    return table


def model_key_columns(table: pd.DataFrame) -> list[str]:
    """The columns that name a model in `table`: with `clustering` where it has one."""
    return [*MODEL_COLUMNS, CLUSTERING] if CLUSTERING in table.columns else list(MODEL_COLUMNS)


def with_clustering_column(table: pd.DataFrame) -> pd.DataFrame:
    """Rows of several models gathered in one table: where any has a clustering, every
    k-means row says `kmeans`, and the column stands after `k`; rows of no model (raw
    features, no k) keep it empty. A table of k-means models only is returned as it is."""
    if CLUSTERING not in table.columns:
        return table
    table = table.copy()
    clustering = table.pop(CLUSTERING)
    clustering = clustering.where(clustering.notna() | table["k"].isna(), KMEANS)
    table.insert(table.columns.get_loc("k") + 1, CLUSTERING, clustering)
    return table


def kmeans_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of k-means models (and of no model: raw features), without the clustering
    column: what the paper's own tables and claims, and the figures over k, are made of."""
    if CLUSTERING not in table.columns:
        return table
    keep = table[CLUSTERING].isna() | (table[CLUSTERING] == KMEANS)
    return table[keep].drop(columns=CLUSTERING).reset_index(drop=True)


def read_model(path: str) -> dict:
    """The model a per-model Parquet file belongs to, from its own metadata."""
    metadata = read_metadata(path)
    if "model" not in metadata:
        raise ValueError(f"{path}: its metadata does not say which model it belongs to (no 'model')")
    return metadata["model"]


def read_poses(observations_file: str, columns: list[str]) -> pd.DataFrame:
    return pq.read_table(observations_file, columns=columns).to_pandas()


def read_cells(cells_file: str):
    """The fitted `VisualPlaceCells` of a cells file (scikit-learn is imported here: most
    steps that read this module's files read no cells)."""
    from vpce.encoding.place_cells import cells_from_table

    return cells_from_table(pq.read_table(cells_file))


def evaluation_obs_ids(observations_file: str) -> np.ndarray:
    frame = read_poses(observations_file, ["obs_id", "split"])
    return frame.loc[frame["split"] == "evaluation", "obs_id"].to_numpy()


def evaluation_poses(observations_file: str) -> pd.DataFrame:
    frame = read_poses(observations_file, ["obs_id", "stop", "x", "y", "theta", "heading", "split"])
    return frame[frame["split"] == "evaluation"].drop(columns="split").reset_index(drop=True)


def formation_features(features_file: str, observations_file: str) -> tuple[np.ndarray, np.ndarray]:
    """(stop, X) of the formation split in exploration order (the stop of each row, which
    the motion-continuity clustering links), checking that features and observations line up."""
    observations = read_poses(observations_file, ["obs_id", "stop", "split"])
    features = read_aligned_vectors(features_file, "feature", observations, observations_file)
    mask = (observations["split"] == "formation").to_numpy()
    return observations["stop"].to_numpy()[mask], features[mask]


def load_model(observations_file: str, features_file: str, cells_file: str) -> ModelData:
    poses = read_poses(observations_file, ["obs_id", "stop", "x", "y", "theta", "heading", "split"])
    features = read_aligned_vectors(features_file, "feature", poses, observations_file)
    return ModelData(poses=poses, features=features, cells=read_cells(cells_file))


def probe_activations(probes_file: str, activations_file: str) -> tuple[pd.DataFrame, np.ndarray, np.ndarray]:
    """Probe poses with sides, and their activations (obs_id aligned)."""
    probes = read_poses(probes_file, ["obs_id", "stop", "x", "y", "theta", "heading", "side"])
    activations = read_aligned_vectors(activations_file, "activation", probes, probes_file)
    return probes, probes["obs_id"].to_numpy(), activations.astype(np.float64)


def read_activations(activations_file: str) -> tuple[np.ndarray, np.ndarray]:
    """(obs_id, float64 activations) of an activations file."""
    obs_ids, activations = read_vectors(activations_file, "activation")
    return obs_ids, activations.astype(np.float64)


def stop_positions(observations_file: str) -> np.ndarray:
    """(n_stops, 2) positions in visiting order."""
    poses = read_poses(observations_file, ["stop", "x", "y"])
    return poses.drop_duplicates("stop").sort_values("stop")[["x", "y"]].to_numpy()


def encoded_images_of(observations_file: str, obs_ids, columns=("rgb_png",)) -> dict[str, list[bytes]]:
    """The encoded images (`rgb_png`, `depth_png`) of `obs_ids`, in their order, reading only those rows."""
    table = pq.read_table(
        observations_file, columns=["obs_id", *columns], filters=[("obs_id", "in", list(map(int, obs_ids)))]
    )
    row_of = {obs_id: row for row, obs_id in enumerate(table.column("obs_id").to_pylist())}
    rows = [row_of[int(i)] for i in obs_ids]
    return {column: [table.column(column)[row].as_py() for row in rows] for column in columns}


def images_of(observations_file: str, obs_ids) -> list[np.ndarray]:
    encoded = encoded_images_of(observations_file, obs_ids)["rgb_png"]
    return [decode_rgb_png(data, int(i), observations_file) for data, i in zip(encoded, obs_ids, strict=True)]
