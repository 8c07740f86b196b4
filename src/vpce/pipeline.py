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
    side_matrices,
    side_pairs,
    side_similarity,
    spatial_encoding,
)
from vpce.features import make_extractor
from vpce.exploration import explore, observation_table
from vpce.free_space import check_connected, coverage, free_space, reached, start_position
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
from vpce.wall_statistics import TEST_COLUMNS, change_values, condition_tests
from vpce.simulation import Simulator

log = logging.getLogger("vpce.pipeline")


def software_versions() -> dict:
    return {name: version(name) for name in ("numpy", "pyarrow", "pybullet", "opencv-python-headless")} | {
        "vpce": vpce.__version__
    }


def explore_arena(arena, simulator: Simulator, spec, seed: int):
    """Algorithm 1 in one arena, LiDAR only: its free space, the trace, and coverage facts."""
    space = check_connected(arena, spec.clearance)
    rng = stream(seed, "exploration", arena.name)
    start = start_position(arena, space, rng, spec.max_start_attempts)
    trace = explore(simulator.scan, start, spec, rng)
    return space, trace, exploration_summary(space, trace, spec)


def exploration_summary(space, trace, spec) -> dict:
    """Coverage and repetition of one exploration, for run_info and the coverage table."""
    n_feasible = int(trace.feasible.sum())
    distinct = len(np.unique(np.round(trace.stops, 9), axis=0)) if len(trace.stops) else 0
    return {
        "free_area_m2": round(space.area_m2, 4),
        "n_free_components": len(space.places()),
        "reached_share": round(coverage(space, trace.stops, spec.step), 4),
        "n_stops": len(trace.stops),
        "n_distinct_stops": int(distinct),
        "distinct_pose_share": round(distinct / len(trace.stops), 4) if len(trace.stops) else float("nan"),
        "feasible_iterations": n_feasible,
        "infeasible_iterations": int(len(trace.feasible) - n_feasible),
    }


def simulate_observations(arena_file: str, params: dict):
    """Explore the arena with the seeded policy; return the schema and a generator of rendered batches."""
    arena = load_arena(arena_file)
    camera, lidar, spec = camera_spec(params), lidar_spec(params), exploration_spec(params)
    simulator = Simulator(arena, camera, lidar)
    _, trace, summary = explore_arena(arena, simulator, spec, params["seed"])
    poses = observation_table(
        trace.stops, params["exploration"]["formation_fraction"], stream(params["seed"], "split", arena.name)
    )
    log.info("arena %s: %d iterations, %d observations, %s", arena.name, spec.iterations, len(poses), summary)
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
        "coverage": summary,
        "n_stops": len(trace.stops),
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema(), metadata)
    return schema, _closing(simulator, render_batches(simulator, poses, schema, params["batch_size"]))


def render_probe_observations(arena_file: str, probe_file: str, params: dict):
    """Render a probe set in an arena; return the schema and a generator of batches."""
    arena = load_arena(arena_file)
    probe_set = load_probe_set(probe_file)
    check_probes_fit(probe_set, arena, params["robot"]["collision_radius"], probe_file)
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


PROBE_ROLES = {"": "paper", "inference_": "inference"}  # file-key prefix -> role of the probe set


def wall_experiment(name: str, files: dict, seed: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Pair similarities and every wall test, per probe set and condition (before, after, change).

    The paper's probe set gets the pair-level tests and the paper-design test; the
    inference set the same and the position-level tests. A change experiment adds the
    condition `change`: after minus before, pair by pair.
    """
    values, tests = [], []
    primary = "after" if "after_probes" in files else "before"
    for prefix, role in PROBE_ROLES.items():
        by_condition = {}
        for condition in ("before", "after"):
            if f"{prefix}{condition}_probes" not in files:
                continue
            probes, obs_ids, activations = probe_activations(files[f"{prefix}{condition}_probes"], files[f"{prefix}{condition}_activations"])
            by_condition[condition] = (probes, side_similarity(side_pairs(probes), obs_ids, activations))
        if len(by_condition) == 2:
            by_condition["change"] = (by_condition["before"][0], change_values(by_condition["before"][1], by_condition["after"][1]))
        probe_set = read_metadata(files[f"{prefix}before_probes"])["probe_set"]
        for condition, (probes, condition_values) in by_condition.items():
            table = condition_tests(
                condition_values,
                probes,
                paper_rng=stream(seed, "paper_design", name, condition) if role == "paper" else None,
                permutation_rng=stream(seed, "permutation", name, condition, probe_set),
            )
            tests.append(table.assign(probe_set=probe_set, probe_role=role, condition=condition))
            if condition != "change":
                values.append(condition_values.assign(probe_set=probe_set, condition=condition))
    tests = pd.concat(tests, ignore_index=True)
    tests.insert(0, "experiment", name)
    tests["primary"] = tests["condition"] == primary
    columns = ["experiment", "probe_set", "probe_role", "condition", "primary"] + [c for c in TEST_COLUMNS if c not in ("probe_set", "condition")]
    values = pd.concat(values, ignore_index=True)
    front = ["probe_set", "condition"]
    return values[front + [c for c in values.columns if c not in front]], tests[columns]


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
        shown = (experiment_values["condition"] == primary) & (experiment_values["probe_set"] == experiment["probe_set"])
        values.append(experiment_values[shown].assign(experiment=name))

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


COVERAGE_COLUMNS = [
    "arena", "free_area_m2", "n_free_components", "reached_share", "n_stops", "n_distinct_stops",
    "distinct_pose_share", "feasible_iterations", "infeasible_iterations",
]


def coverage_table(observation_files: list[str]) -> pd.DataFrame:
    """One row per explored arena: its free area and how much of it the exploration reached."""
    rows = [{"arena": read_metadata(path)["arena"], **read_metadata(path)["coverage"]} for path in observation_files]
    return pd.DataFrame(rows, columns=COVERAGE_COLUMNS).sort_values("arena").reset_index(drop=True)


def coverage_figure_data(arena_files: list[str], observation_files: list[str]):
    """Per explored arena: the arena, its free space, the reached cells and the stops."""
    panels = []
    for arena_file, observations_file in zip(arena_files, observation_files):
        meta = read_metadata(observations_file)
        arena = load_arena(arena_file)
        if arena.name != meta["arena"]:
            raise ValueError(f"{observations_file} is of arena {meta['arena']!r}, not {arena.name!r} ({arena_file})")
        space = free_space(arena, meta["robot"]["collision_radius"])
        stops = stop_positions(observations_file)
        panels.append((arena, space, reached(space, stops, meta["exploration"]["step"]), stops, meta["coverage"]))
    return panels


def stop_positions(observations_file: str) -> np.ndarray:
    """(n_stops, 2) positions in visiting order."""
    poses = pq.read_table(observations_file, columns=["stop", "x", "y"]).to_pandas()
    return poses.drop_duplicates("stop").sort_values("stop")[["x", "y"]].to_numpy()


def run_info(observation_files: list[str], feature_files: list[str], seed: int) -> pd.DataFrame:
    """Key/value provenance: what every stage used, read from the files it wrote."""
    rows = [("seed", seed)]
    for path in observation_files:
        meta = read_metadata(path)
        rows += [
            (f"arena.{meta['arena']}.sha256", meta["arena_sha256"]),
            (f"arena.{meta['arena']}.stops", meta["n_stops"]),
        ]
        rows += [(f"arena.{meta['arena']}.{key}", value) for key, value in meta["coverage"].items() if key != "n_stops"]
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
    stops = stop_positions(observations_file)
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
