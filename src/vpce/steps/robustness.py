"""Steps of `rules/robustness.smk`: render or perturb the query poses under each perturbation,
then measure every model's code on them (`vpce.analysis.robustness`), in tables and a figure.

The query poses are a seeded subset of `robustness.n_poses` images of the held-out walk
(an independent exploration) where the source has one, else of the fitted walk's
evaluation split; the decoder's database is the rest of that design: the whole fitted walk
(held-out walk) or its formation split.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import pyarrow as pa

from vpce.io import (
    decode_rgb_png,
    encode_rgb_png,
    read_aligned_vectors,
    read_metadata,
    with_metadata,
    write_csv,
    write_parquet_batches,
)
from vpce.seeds import stream
from vpce.steps.files import encoded_images_of, read_cells, read_poses, with_model_columns_first
from vpce.world.observations import observation_batch, observation_schema, render_batches
from vpce.world.perturbations import IMAGE, PERTURBATIONS, kind_of, perturb_image, render_setting

log = logging.getLogger("vpce.steps.robustness")

POSE_COLUMNS = ["obs_id", "stop", "x", "y", "theta", "heading", "split"]
EXTRA_FIELDS = [pa.field("strength", pa.float64()), pa.field("source_obs_id", pa.int64())]


def query_poses(walk_file: str, split: str, n_poses: int, rng) -> pd.DataFrame:
    """A seeded subset of `n_poses` rows of the walk's `split` (all of them when fewer), in obs_id order."""
    poses = read_poses(walk_file, POSE_COLUMNS)
    poses = poses[poses["split"] == split].reset_index(drop=True)
    if len(poses) == 0:
        raise ValueError(f"{walk_file}: no {split!r} rows to perturb")
    chosen = np.sort(np.random.default_rng(rng).permutation(len(poses))[: min(n_poses, len(poses))])
    return poses.iloc[chosen].reset_index(drop=True)


def perturbed_batches(walk_file: str, arena_file: str | None, perturbation: str, params: dict):
    """The schema and record batches of the query poses under `perturbation` at each of its
    strengths (rows: strength by strength, poses in obs_id order; `source_obs_id` names the
    unperturbed image, `x`, `y`, `theta`, `heading` where the robot really was)."""
    seed, name = params["seed"], params["stream_name"]
    queries = query_poses(walk_file, params["split"], params["n_poses"], stream(seed, "robustness_poses", name))
    metadata = {
        "kind": "perturbed_observations",
        "perturbation": perturbation,
        "meaning": PERTURBATIONS[perturbation][1],
        "strengths": params["strengths"],
        "walk_file": str(walk_file),
        "split": params["split"],
        "camera": read_metadata(walk_file).get("camera", {}),
    }
    schema = with_metadata(observation_schema(EXTRA_FIELDS), metadata)
    return schema, _batches(walk_file, arena_file, perturbation, params, queries, schema)


def _batches(walk_file, arena_file, perturbation, params, queries, schema):
    seed, name = params["seed"], params["stream_name"]
    if kind_of(perturbation) == IMAGE:
        encoded = encoded_images_of(walk_file, queries["obs_id"], ("rgb_png", "depth_png"))
        pairs = zip(encoded["rgb_png"], queries["obs_id"], strict=True)
        images = [decode_rgb_png(data, int(i), walk_file) for data, i in pairs]
    for index, strength in enumerate(params["strengths"]):
        # The same stream at every strength (common random numbers): Gaussian noise and the
        # jitter are the same draws scaled, a larger occluder covers the smaller one, and
        # the landmarks taken at a larger count include those of a smaller, so curves
        # compare strengths.
        rng = stream(seed, "perturbation", name, perturbation)
        labels = {
            "source_obs_id": queries["obs_id"].to_numpy(),
            "obs_id": np.arange(len(queries)) + index * len(queries),
            "strength": float(strength),
            "split": "perturbed",
        }
        log.info("%s at strength %g: %d images", perturbation, strength, len(queries))
        if kind_of(perturbation) == IMAGE:
            rgb_png = [encode_rgb_png(perturb_image(perturbation, image, strength, rng)) for image in images]
            yield observation_batch(queries.assign(**labels), schema, rgb_png, encoded["depth_png"])
        else:
            yield from _rendered(arena_file, perturbation, strength, params, queries, labels, schema, rng)


def _rendered(arena_file, perturbation, strength, params, queries, labels, schema, rng):
    """The simulator's batches of the queries in the world, light and poses of a render
    perturbation (the poses rendered are where the robot really was)."""
    from vpce.steps.simulation import camera_spec, lidar_spec
    from vpce.world.arena import load_arena
    from vpce.world.simulation import Simulator

    setting = render_setting(
        perturbation, strength, load_arena(arena_file), queries, params["robot"]["collision_radius"], rng
    )
    with Simulator(setting.arena, camera_spec(params), lidar_spec(params), setting.lighting) as simulator:
        yield from render_batches(simulator, setting.poses.assign(**labels), schema, len(queries))


def perturb_each(walk_file: str, arena_file: str | None, perturbations: list[tuple[str, str]], settings: dict) -> None:
    """Each (perturbation, output) in turn, with `settings` per perturbation: an arena's
    perturbed sets in one job, as each takes about a job's start-up."""
    for perturbation, output in perturbations:
        write_parquet_batches(output, *perturbed_batches(walk_file, arena_file, perturbation, settings[perturbation]))


def _activations(cells, features_file: str, poses: pd.DataFrame, observations_file: str) -> np.ndarray:
    return cells.transform(read_aligned_vectors(features_file, "feature", poses, observations_file))


def model_robustness(files: dict, perturbations: list[str], model: dict, settings: dict, output: str) -> None:
    """One model's rows of the robustness table (`vpce.analysis.robustness`), a strength-0
    row (the unperturbed queries) first in each perturbation's.

    `files`: the model's `cells`; the decoder's `database_observations` and
    `database_features`; the query walk's `query_observations` and `query_features`; and
    per perturbation `<name>.observations` and `<name>.features`. `settings`: `design`
    (`held_out_walk`: the whole fitted walk is the database; `evaluation`: its formation
    split), `decoder`, `n_shuffles`, `stream_name`.
    """
    from vpce.analysis.robustness import ROBUSTNESS_COLUMNS, chance_errors, robustness_row
    from vpce.steps.analysis import decoder_spec, model_rng

    spec = decoder_spec(settings["decoder"])
    cells = read_cells(files["cells"])
    database = read_poses(files["database_observations"], POSE_COLUMNS)
    database_activations = _activations(cells, files["database_features"], database, files["database_observations"])
    if settings["design"] == "evaluation":
        keep = (database["split"] == "formation").to_numpy()
        database, database_activations = database[keep].reset_index(drop=True), database_activations[keep]
    database_xy, database_heading = database[["x", "y"]].to_numpy(), database["heading"].to_numpy()

    queries = read_poses(files["query_observations"], POSE_COLUMNS).set_index("obs_id", drop=False)
    query_activations = pd.DataFrame(
        _activations(cells, files["query_features"], queries.reset_index(drop=True), files["query_observations"]),
        index=queries.index,
    )
    rows, chances = [], {}

    def chance_at(patterns_xy, patterns_heading, reference):
        """The chance distribution at these query poses (one per pose set: jitter moves them)."""
        key = (patterns_xy.tobytes(), patterns_heading.tobytes())
        if key not in chances:
            chances[key] = chance_errors(
                database_activations,
                database_xy,
                database_heading,
                reference,
                patterns_xy,
                patterns_heading,
                spec,
                settings["n_shuffles"],
                model_rng(model, "robustness_chance", settings["stream_name"]),
            )
        return chances[key]

    for name in perturbations:
        perturbed_file = files[f"{name}.observations"]
        perturbed = read_poses(perturbed_file, [*POSE_COLUMNS, "strength", "source_obs_id"])
        activations = _activations(cells, files[f"{name}.features"], perturbed, perturbed_file)
        first = perturbed[perturbed["strength"] == perturbed["strength"].iloc[0]]
        reference_poses = queries.loc[first["source_obs_id"]].reset_index(drop=True)
        reference = query_activations.loc[first["source_obs_id"]].to_numpy()
        reference_xy, reference_heading = reference_poses[["x", "y"]].to_numpy(), reference_poses["heading"].to_numpy()
        measured = [(0.0, reference, reference_xy, reference_heading)]
        for strength, group in perturbed.groupby("strength", sort=False):
            if not np.array_equal(group["source_obs_id"].to_numpy(), first["source_obs_id"].to_numpy()):
                raise ValueError(f"{perturbed_file}: strength {strength} has other poses than the first strength")
            measured.append(
                (float(strength), activations[group.index], group[["x", "y"]].to_numpy(), group["heading"].to_numpy())
            )
        for strength, patterns, xy, heading in measured:
            chance = chance_at(xy, heading, reference)
            row = robustness_row(
                reference, patterns, database_activations, database_xy, database_heading, xy, heading, spec, chance
            )
            rows.append({"perturbation": name, "strength": strength, **row})
    write_csv(output, with_model_columns_first(pd.DataFrame(rows, columns=ROBUSTNESS_COLUMNS), model))


def robustness_tables(model_files: list[str], figure_k: int, outputs: dict) -> None:
    """Every model's rows in `robustness` (a clustering column when any model has one), the
    strength at which each stops localising better than chance in `robustness_claims`, and
    the figure of each measure against strength at k = `figure_k`."""
    from vpce.analysis.robustness import breaking_strengths
    from vpce.figures import robustness_figure, save_figure
    from vpce.steps.files import kmeans_rows, model_key_columns, with_clustering_column

    table = with_clustering_column(pd.concat([pd.read_csv(path) for path in model_files], ignore_index=True))
    write_csv(outputs["table"], table)
    write_csv(outputs["claims"], breaking_strengths(table, model_key_columns(table)))
    kmeans = kmeans_rows(table)
    save_figure(robustness_figure(kmeans[kmeans["k"] == figure_k]), outputs["figure"])
