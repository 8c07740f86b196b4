"""Steps of recorded datasets: import a recording (images and poses) into an observations
file of the simulator's schema, and export a simulated walk as such a recording."""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq

from vpce.io import (
    atomic_output,
    encode_rgb_png,
    file_sha256,
    load_image,
    read_metadata,
    with_metadata,
    write_parquet_batches,
)
from vpce.seeds import stream
from vpce.steps.simulation import software_versions
from vpce.world.arena import load_arena
from vpce.world.exploration import free_space_summary, stop_summary
from vpce.world.free_space import free_space
from vpce.world.observations import observation_batch, observation_schema
from vpce.world.recordings import (
    check_image_files,
    image_files,
    match_images,
    read_pose_table,
    recording_poses,
    recording_spec,
)

log = logging.getLogger("vpce.steps.datasets")

EXPORT_COLUMNS = ["image", "x", "y", "theta", "heading", "stop", "split"]


def recording_coverage(poses: pd.DataFrame, arena_file: str | None, params: dict) -> dict:
    """The coverage facts of a recording: its stops, and with an arena file the free area
    reached within one exploration step of a stop, as for a simulated walk."""
    stops = poses.drop_duplicates("stop")[["x", "y"]].to_numpy()
    summary = stop_summary(stops)
    if arena_file:
        space = free_space(load_arena(arena_file), params["robot"]["collision_radius"])
        summary |= free_space_summary(space, stops, params["exploration"]["step"])
    return summary


def recorded_observations(name: str, entry: dict, arena_file: str | None, params: dict, walk: str = "fitted"):
    """Check a recording and return the observations schema and a generator of batches.

    Everything but decoding is checked before the first batch: the poses table, that rows
    and image files match one to one, and every image file's header and end marker.
    `params`: `seed`, `stream_name` (the key of its split stream), `batch_size`,
    `exploration` (`formation_fraction`, `step`), `robot` (`collision_radius`)."""
    spec = recording_spec(entry, walk)
    rng = stream(params["seed"], "split", params["stream_name"])
    poses, defined = recording_poses(
        read_pose_table(spec.poses),
        spec,
        params["exploration"]["formation_fraction"],
        rng,
        spec.poses,
        held_out=walk == "held_out",
    )
    paths = match_images(poses, image_files(spec.images), spec.poses, spec.images)
    width, height = check_image_files(paths, spec)
    summary = recording_coverage(poses, arena_file, params)
    log.info(
        "dataset %s (%s walk): %d images of %dx%d, %s; %s", name, walk, len(poses), width, height, defined, summary
    )
    metadata = {
        "kind": "observations",
        "walk": walk,
        "arena": name,
        "arena_sha256": file_sha256(arena_file) if arena_file else None,
        "source": {
            "kind": "recording",
            "images": spec.images,
            "poses": spec.poses,
            "poses_sha256": file_sha256(spec.poses),
            "defined": defined,
            "resize_to": list(spec.resize_to) if spec.resize_to else None,
        },
        "seed": params["seed"],
        "camera": {"width": width, "height": height},
        "robot": params["robot"],
        "exploration": params["exploration"],
        "coverage": summary,
        "n_stops": summary["n_stops"],
        "versions": software_versions(),
    }
    schema = with_metadata(observation_schema(), metadata)

    def batches():
        batch_size = params["batch_size"]
        for first in range(0, len(poses), batch_size):
            chunk = poses.iloc[first : first + batch_size]
            images = [
                encode_rgb_png(load_image(path, (width, height), spec.resize_to is not None, spec.drop_alpha))
                for path in paths[first : first + batch_size]
            ]
            log.info("imported images %d-%d of %d", first, first + len(chunk) - 1, len(poses))
            yield observation_batch(chunk, schema, images, [None] * len(chunk))

    return schema, batches()


def import_dataset(name: str, entry: dict, arena_file: str | None, params: dict, output: str, walk: str) -> None:
    write_parquet_batches(output, *recorded_observations(name, entry, arena_file, params, walk))


def export_recording(observations_file: str, images_dir: str | Path, poses_file: str | Path) -> int:
    """A walk as a recording: one PNG per observation (its stored bytes, so its pixels) in
    `images_dir`, and a poses CSV with the walk's stops, headings and split, so that a
    dataset import of it reproduces the walk's tables. Returns the number of images."""
    if read_metadata(observations_file).get("kind") != "observations":
        raise ValueError(f"{observations_file}: not an observations file of the workflow")
    images_dir, poses_file = Path(images_dir), Path(poses_file)
    if images_dir.exists() and any(images_dir.iterdir()):
        raise ValueError(f"{images_dir}: exists and is not empty; give a new folder")
    images_dir.mkdir(parents=True, exist_ok=True)
    parquet = pq.ParquetFile(observations_file)
    rows = []
    for batch in parquet.iter_batches(columns=[*EXPORT_COLUMNS[1:], "obs_id", "rgb_png"]):
        frame = batch.to_pandas()
        for obs_id, data in zip(frame["obs_id"], frame["rgb_png"], strict=True):
            (images_dir / f"{int(obs_id):06d}.png").write_bytes(data)
        rows.append(frame.drop(columns="rgb_png").assign(image=[f"{int(i):06d}.png" for i in frame["obs_id"]]))
    poses = pd.concat(rows, ignore_index=True)[EXPORT_COLUMNS]
    with atomic_output(poses_file) as temporary:
        poses.to_csv(temporary, index=False, float_format="%.17g")
    return len(poses)
