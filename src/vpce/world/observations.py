"""Turning a table of poses into rendered RGB-D observations, as Arrow record batches."""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable, Iterator

import pandas as pd
import pyarrow as pa

from vpce.world.render_workers import RenderWorkers, encoded_images
from vpce.world.simulation import Simulator

log = logging.getLogger("vpce.world.observations")

POSE_FIELDS = [
    pa.field("obs_id", pa.int64()),
    pa.field("stop", pa.int64()),
    pa.field("x", pa.float64()),
    pa.field("y", pa.float64()),
    pa.field("theta", pa.float64()),
    pa.field("heading", pa.int64()),
    pa.field("split", pa.string()),
]
IMAGE_FIELDS = [pa.field("rgb_png", pa.binary()), pa.field("depth_png", pa.binary())]


def observation_schema(extra_fields: list[pa.Field] = ()) -> pa.Schema:
    return pa.schema(POSE_FIELDS + list(extra_fields) + IMAGE_FIELDS)


def observation_batch(poses: pd.DataFrame, schema: pa.Schema, rgb_png: list, depth_png: list) -> pa.RecordBatch:
    """One record batch of `schema`: the pose columns of `poses` beside their encoded images."""
    columns = {f.name: poses[f.name].to_numpy() for f in schema if f.name not in ("rgb_png", "depth_png")}
    return pa.RecordBatch.from_pydict({**columns, "rgb_png": rgb_png, "depth_png": depth_png}, schema=schema)


def render_batches(
    simulator: Simulator, poses: pd.DataFrame, schema: pa.Schema, batch_size: int = 256, processes: int = 1
) -> Iterator[pa.RecordBatch]:
    """Render every pose (x, y, theta) and yield batches with PNG-encoded images, logging
    progress; with `processes` > 1, that many worker processes render the batches."""
    firsts = range(0, len(poses), batch_size)
    chunks = [poses.iloc[first : first + batch_size] for first in firsts]
    processes = min(processes, len(chunks))
    if processes > 1:  # the simulator stays open beside them: its caller closes it
        world = (simulator.arena, simulator.camera, simulator.lidar, simulator.lighting)
        with RenderWorkers(world, processes) as workers:
            log.info("rendering %d images in %d worker processes", len(poses), processes)
            encoded = workers.render([chunk[["x", "y", "theta"]].to_numpy() for chunk in chunks])
            yield from _batches(chunks, encoded, schema)
    else:
        encoded = (_encoded(simulator, first, chunk) for first, chunk in zip(firsts, chunks, strict=True))
        yield from _batches(chunks, encoded, schema)


def _encoded(simulator: Simulator, first: int, chunk: pd.DataFrame) -> tuple[list[bytes], list[bytes]]:
    log.info("rendering images %d-%d", first, first + len(chunk) - 1)  # named if a render hangs
    return encoded_images(simulator, zip(chunk["x"], chunk["y"], chunk["theta"], strict=True))


def _batches(
    chunks: list[pd.DataFrame], encoded: Iterable[tuple[list[bytes], list[bytes]]], schema: pa.Schema
) -> Iterator[pa.RecordBatch]:
    total, done, started = sum(len(chunk) for chunk in chunks), 0, time.perf_counter()
    for chunk, (rgb_png, depth_png) in zip(chunks, encoded, strict=True):
        done += len(chunk)
        elapsed = time.perf_counter() - started
        log.info("rendered %d/%d images (%.1f img/s)", done, total, done / elapsed if elapsed else 0.0)
        yield observation_batch(chunk, schema, rgb_png, depth_png)
