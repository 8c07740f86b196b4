"""Each workflow step as one call: the rule scripts unpack Snakemake objects and call these."""

from __future__ import annotations

import json
import logging
import time
from importlib.metadata import version

import cv2
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from threadpoolctl import threadpool_info

import vpce
from vpce.arena import load_arena
from vpce.config import camera_spec, exploration_spec, lidar_spec
from vpce.experiments import (
    GroupingSpec,
    draw_groups,
    group_matrices,
    same_vs_opposite_tests,
    side_matrices,
    side_pairs,
    side_similarity,
    spatial_encoding,
)
from vpce.features import make_extractor
from vpce.exploration import explore, observation_table, sample_start
from vpce.io import (
    decode_rgb_png,
    iter_rgb_batches,
    matrix_column,
    read_aligned_vectors,
    read_metadata,
    read_vectors,
    with_metadata,
)
from vpce.observations import observation_schema, render_batches
from vpce.place_cells import VisualPlaceCells, cells_from_table, cells_to_table, clustering_quality
from vpce.probes import check_probes_fit, load_probe_set, probe_table
from vpce.seeds import stream
from vpce.simulation import Simulator

log = logging.getLogger("vpce.pipeline")


def software_versions() -> dict:
    return {name: version(name) for name in ("numpy", "pyarrow", "pybullet", "opencv-python-headless")} | {
        "vpce": vpce.__version__
    }


def simulate_observations(arena_file: str, params: dict):
    """Explore the arena with the seeded policy; return the schema and a generator of rendered batches."""
    arena = load_arena(arena_file)
    camera, lidar, spec = camera_spec(params), lidar_spec(params), exploration_spec(params)
    simulator = Simulator(arena, camera, lidar)
    rng = stream(params["seed"], "exploration", arena.name)
    start = sample_start(arena.clearance, arena.perimeter.circumradius, spec.clearance, rng, spec.max_start_attempts)
    trace = explore(simulator.scan, start, spec, rng)
    poses = observation_table(
        trace.stops, params["exploration"]["formation_fraction"], stream(params["seed"], "split", arena.name)
    )
    log.info(
        "arena %s: %d iterations, %d feasible moves, %d observations",
        arena.name,
        spec.iterations,
        len(trace.stops),
        len(poses),
    )
    metadata = {
        "kind": "observations",
        "arena": arena.name,
        "arena_sha256": arena.sha256,
        "seed": params["seed"],
        "camera": params["camera"],
        "lidar": params["lidar"],
        "robot": params["robot"],
        "exploration": params["exploration"],
        "start": list(trace.start),
        "n_stops": len(trace.stops),
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema(), metadata)
    return schema, _closing(simulator, render_batches(simulator, poses, schema, params["batch_size"]))


def render_probe_observations(arena_file: str, probe_file: str, params: dict):
    """Render a probe set in an arena; return the schema and a generator of batches."""
    arena = load_arena(arena_file)
    probe_set = load_probe_set(probe_file)
    check_probes_fit(probe_set, arena, probe_file)
    poses = probe_table(probe_set)
    simulator = Simulator(arena, camera_spec(params), lidar_spec(params))
    metadata = {
        "kind": "probes",
        "arena": arena.name,
        "arena_sha256": arena.sha256,
        "probe_set": probe_set.name,
        "wall": {"name": probe_set.wall_name, "start": list(probe_set.wall_start), "end": list(probe_set.wall_end)},
        "camera": params["camera"],
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema([pa.field("side", pa.string())]), metadata)
    return schema, _closing(simulator, render_batches(simulator, poses, schema, params["batch_size"]))


def _closing(simulator: Simulator, batches):
    with simulator:
        yield from batches


def extract_features(images_file: str, method: str, options: dict, threads: int, batch_size: int):
    """Stream an observations/probes file through one feature extractor; return schema and batches."""
    cv2.setNumThreads(threads)  # OpenCV's own pool ignores OMP_NUM_THREADS; keep to the job's share
    extractor = make_extractor(method, options, threads=threads)
    total = pq.ParquetFile(images_file).metadata.num_rows
    log.info("features %s on %s: %d images, %s", method, images_file, total, extractor.metadata)
    metadata = {"kind": "features", "method": method, "options": options, "extractor": extractor.metadata}
    schema = with_metadata(
        pa.schema([pa.field("obs_id", pa.int64()), pa.field("feature", pa.list_(pa.float32(), extractor.dim))]),
        metadata,
    )

    def batches():
        done, started = 0, time.perf_counter()
        for obs_ids, images in iter_rgb_batches(images_file, batch_size):
            features = extractor.transform(images)
            done += len(obs_ids)
            rate = done / (time.perf_counter() - started)
            log.info("features %d/%d images (%.1f img/s)", done, total, rate)
            yield pa.RecordBatch.from_arrays(
                [pa.array(obs_ids, pa.int64()), matrix_column(features)], schema=schema
            )

    return schema, batches()


def formation_features(features_file: str, observations_file: str) -> tuple[np.ndarray, np.ndarray]:
    """(obs_id, X) of the formation split, checking that features and observations line up."""
    observations = pq.read_table(observations_file, columns=["obs_id", "split"]).to_pandas()
    features = read_aligned_vectors(features_file, "feature", observations, observations_file)
    mask = (observations["split"] == "formation").to_numpy()
    return observations["obs_id"].to_numpy()[mask], features[mask]


def fit_cells(features_file: str, observations_file: str, k: int, options: dict, random_state: int):
    """Form the place cells on the formation split; return the cells table and the Table 1 metrics."""
    _, X = formation_features(features_file, observations_file)
    log.info("k-means: %d formation observations x %d features, k = %d", *X.shape, k)
    log.info("thread pools: %s", [(pool["internal_api"], pool["num_threads"]) for pool in threadpool_info()])
    started = time.perf_counter()
    model = VisualPlaceCells(n_cells=k, random_state=random_state, **options).fit(X)
    log.info("k-means done in %.1f s (%d iterations)", time.perf_counter() - started, model.n_iter_)
    feature_metadata = read_metadata(features_file)
    metadata = {
        "kind": "cells",
        "features": feature_metadata,
        "n_formation": int(X.shape[0]),
        "inertia": float(model.inertia_),
        "n_iter": int(model.n_iter_),
        "observations": read_metadata(observations_file).get("camera", {}),
    }
    quality = clustering_quality(X, model.labels_)
    quality["n_formation"] = int(X.shape[0])
    return cells_to_table(model, metadata), quality


def encode(cells_file: str, features_file: str, keep_obs_ids=None) -> pa.Table:
    """Activations of the observations in a features file (optionally only `keep_obs_ids`)."""
    cells_table = pq.read_table(cells_file)
    model = cells_from_table(cells_table)
    obs_ids, features = read_vectors(features_file, "feature")
    if keep_obs_ids is not None:
        mask = np.isin(obs_ids, keep_obs_ids)
        obs_ids, features = obs_ids[mask], features[mask]
    activations = model.transform(features)
    metadata = {
        "kind": "activations",
        "cells_file": str(cells_file),
        "features_file": str(features_file),
        "n_cells": int(model.n_cells),
    }
    schema = with_metadata(
        pa.schema([pa.field("obs_id", pa.int64()), pa.field("activation", pa.list_(pa.float32(), model.n_cells))]),
        metadata,
    )
    return pa.Table.from_arrays([pa.array(obs_ids, pa.int64()), matrix_column(activations)], schema=schema)


def evaluation_obs_ids(observations_file: str) -> np.ndarray:
    frame = pq.read_table(observations_file, columns=["obs_id", "split"]).to_pandas()
    return frame.loc[frame["split"] == "evaluation", "obs_id"].to_numpy()


def quality_table(rows: list[dict]) -> pd.DataFrame:
    columns = ["arena", "method", "k", "silhouette", "davies_bouldin", "calinski_harabasz", "n_formation"]
    return pd.DataFrame(rows)[columns].sort_values(["arena", "method", "k"]).reset_index(drop=True)


def evaluation_poses(observations_file: str) -> pd.DataFrame:
    columns = ["obs_id", "stop", "x", "y", "theta", "heading", "split"]
    frame = pq.read_table(observations_file, columns=columns).to_pandas()
    return frame[frame["split"] == "evaluation"].drop(columns="split").reset_index(drop=True)


def draw_spatial_groups(observations_file: str, spec: dict, seed: int, arena: str) -> pa.Table:
    """The paper's 200 references and their groups; the same for every method and k of an arena."""
    groups, summary = draw_groups(evaluation_poses(observations_file), GroupingSpec(**spec), stream(seed, "references", arena))
    log.info("spatial groups of %s: %s", arena, summary)
    table = pa.Table.from_pandas(groups, preserve_index=False)
    return table.replace_schema_metadata({b"vpce": json.dumps({"kind": "spatial_groups", **summary}, sort_keys=True).encode()})


def spatial_encoding_rows(groups_file: str, activations_file: str, arena: str, method: str, k: int) -> pd.DataFrame:
    groups = pq.read_table(groups_file).to_pandas()
    obs_ids, activations = read_vectors(activations_file, "activation")
    table = spatial_encoding(groups, obs_ids, activations.astype(np.float64))
    table.insert(0, "k", k)
    table.insert(0, "method", method)
    table.insert(0, "arena", arena)
    return table


def probe_activations(probes_file: str, activations_file: str) -> tuple[pd.DataFrame, np.ndarray, np.ndarray]:
    """Probe poses with sides, and their activations (obs_id aligned)."""
    probes = pq.read_table(probes_file, columns=["obs_id", "stop", "x", "y", "theta", "heading", "side"]).to_pandas()
    activations = read_aligned_vectors(activations_file, "activation", probes, probes_file)
    return probes, probes["obs_id"].to_numpy(), activations.astype(np.float64)


def wall_experiment(name: str, files: dict) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Pair similarities and same- vs opposite-side t-tests, per condition (before/after)."""
    values, tests = [], []
    for condition in ("before", "after"):
        if f"{condition}_probes" not in files:
            continue
        probes, obs_ids, activations = probe_activations(files[f"{condition}_probes"], files[f"{condition}_activations"])
        condition_values = side_similarity(side_pairs(probes), obs_ids, activations)
        condition_values.insert(0, "condition", condition)
        condition_tests = same_vs_opposite_tests(condition_values)
        condition_tests.insert(0, "condition", condition)
        values.append(condition_values)
        tests.append(condition_tests)
    tests = pd.concat(tests, ignore_index=True)
    main = "after" if "after_probes" in files else "before"
    tests.insert(0, "experiment", name)
    tests.insert(2, "primary", tests["condition"] == main)
    return pd.concat(values, ignore_index=True), tests


def grouping_figure_data(groups_file: str, activations_file: str, observations_file: str):
    """The first used reference: its pose, its groups' poses and member-by-member matrices."""
    groups = pq.read_table(groups_file).to_pandas()
    if groups.empty:
        raise ValueError(f"{groups_file}: no reference had enough candidates for every group")
    poses = pq.read_table(observations_file, columns=["obs_id", "x", "y", "theta"]).to_pandas().set_index("obs_id")
    obs_ids, activations = read_vectors(activations_file, "activation")
    reference = int(groups["reference"].iloc[0])
    members = groups[groups["reference"] == reference]
    group_poses = {
        grouping: poses.loc[rows["member"]].reset_index()
        for grouping, rows in members.groupby("grouping", sort=False)
    }
    matrices = group_matrices(groups, reference, obs_ids, activations.astype(np.float64))
    return poses.loc[reference], group_poses, matrices


def wall_figure_data(inputs: dict, experiments: dict, figures: dict) -> dict:
    """Everything the wall figures draw, from the experiments' own files."""
    def condition_data(name, condition):
        probes, obs_ids, activations = probe_activations(
            inputs[f"{name}.{condition}_probes"], inputs[f"{name}.{condition}_activations"]
        )
        return load_arena(inputs[f"{name}.{condition}_arena"]), probes, obs_ids, activations

    positions, values = [], []
    for name, experiment in experiments.items():
        for condition in ("before", "after"):
            if condition in experiment:
                arena, probes, _, _ = condition_data(name, condition)
                positions.append((f"{name}: {condition} ({arena.name})", arena, probes))
        experiment_values = pq.read_table(inputs[f"{name}.values"]).to_pandas()
        primary = "after" if "after" in experiment else "before"
        values.append(experiment_values[experiment_values["condition"] == primary].assign(experiment=name))

    def matrix_row(name, condition, heading):
        arena, probes, obs_ids, activations = condition_data(name, condition)
        rows, matrices = side_matrices(probes, obs_ids, activations, heading)
        title = f"{name}: {condition} ({arena.name}), theta = {heading * np.pi / 4:.2f}"
        return title, arena, rows, matrices

    matrices_spec, before_after = figures["matrices"], figures["before_after"]
    walls_name = matrices_spec["experiment"]
    walls_condition = "after" if "after" in experiments[walls_name] else "before"
    return {
        "positions": positions,
        "matrices": [matrix_row(walls_name, walls_condition, h) for h in matrices_spec["headings"]],
        "before_after": [
            matrix_row(before_after["experiment"], condition, before_after["heading"])
            for condition in ("before", "after")
        ],
        "values": pd.concat(values, ignore_index=True),
    }


def run_info(observation_files: list[str], feature_files: list[str], seed: int) -> pd.DataFrame:
    """Key/value provenance: what every stage used, read from the files it wrote."""
    rows = [("seed", seed)]
    for path in observation_files:
        meta = read_metadata(path)
        rows += [
            (f"arena.{meta['arena']}.sha256", meta["arena_sha256"]),
            (f"arena.{meta['arena']}.stops", meta["n_stops"]),
        ]
    rows += [(f"versions.{name}", value) for name, value in read_metadata(observation_files[0])["versions"].items()]
    for path in feature_files:
        meta = read_metadata(path)
        for key, value in sorted(meta["extractor"].items()):
            if isinstance(value, (str, int, float, bool)) or value is None:
                rows.append((f"features.{path}.{key}", value))
    rows += [(f"versions.{name}", version(name)) for name in ("torch", "torchvision", "scikit-learn", "scipy", "snakemake")]
    return pd.DataFrame(rows, columns=["key", "value"]).drop_duplicates()


def _images_of(observations_file: str, obs_ids) -> list[np.ndarray]:
    table = pq.read_table(observations_file, columns=["obs_id", "rgb_png"], filters=[("obs_id", "in", list(map(int, obs_ids)))])
    by_id = dict(zip(table.column("obs_id").to_pylist(), table.column("rgb_png").to_pylist()))
    return [decode_rgb_png(by_id[int(i)], int(i), observations_file) for i in obs_ids]


def arena_view_data(observations_file: str):
    """Stop positions in order, and the 8 images of the middle stop."""
    poses = pq.read_table(observations_file, columns=["obs_id", "stop", "x", "y", "heading"]).to_pandas()
    stops = poses.drop_duplicates("stop").sort_values("stop")[["x", "y"]].to_numpy()
    middle = poses[poses["stop"] == poses["stop"].max() // 2].sort_values("heading")
    return stops, _images_of(observations_file, middle["obs_id"]), middle[["x", "y"]].iloc[0].to_numpy()


def model_figure_data(observations_file: str, features_file: str, cells_file: str, activations_file: str) -> dict:
    """Real outputs for the activation-example and pipeline figures: the first evaluation observation."""
    from sklearn.decomposition import PCA

    poses = pq.read_table(observations_file, columns=["obs_id", "x", "y", "theta", "split"]).to_pandas()
    features = read_aligned_vectors(features_file, "feature", poses, observations_file)
    formation = (poses["split"] == "formation").to_numpy()
    formation_ids, X = poses["obs_id"].to_numpy()[formation], features[formation]
    model = cells_from_table(pq.read_table(cells_file))
    labels = model.raw_activation(X).argmax(axis=1)
    pca = PCA(n_components=2, random_state=0).fit(X)
    obs_ids, activations = read_vectors(activations_file, "activation")
    query = int(obs_ids[0])
    poses = poses.drop(columns="split").set_index("obs_id")
    return {
        "pose": poses.loc[query].to_dict() | {"obs_id": query},
        "query_image": _images_of(observations_file, [query])[0],
        "activation": activations[0],
        "sample_images": _images_of(observations_file, formation_ids[:4]),
        "projected": pca.transform(X),
        "labels": labels,
        "projected_centres": pca.transform(model.cluster_centers_),
        "query_point": pca.transform(features[poses.index.get_loc(query)][None])[0],
    }
