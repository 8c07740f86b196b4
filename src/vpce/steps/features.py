"""Steps of `rules/features.smk`: images in Parquet to feature vectors, streamed."""

from __future__ import annotations

import logging
import time

import cv2
import pyarrow as pa
import pyarrow.parquet as pq

from vpce.encoding.features import make_extractor, method_threads
from vpce.io import iter_rgb_batches, matrix_column, vector_schema, write_parquet_batches

log = logging.getLogger("vpce.steps.features")


def feature_batches(images_file: str, method: str, options: dict, threads: int, batch_size: int):
    """Stream an observations/probes file through one feature extractor; return schema and
    batches. Of the job's `threads` it uses what the method does (`method_threads`)."""
    threads = method_threads(method, threads)
    cv2.setNumThreads(threads)  # OpenCV's own pool ignores OMP_NUM_THREADS; keep to the job's share
    extractor = make_extractor(method, options, threads=threads)
    total = pq.ParquetFile(images_file).metadata.num_rows
    log.info("features %s on %s: %d images, %s", method, images_file, total, extractor.metadata)
    metadata = {"kind": "features", "method": method, "options": options, "extractor": extractor.metadata}
    schema = vector_schema("feature", extractor.dim, metadata)

    def batches():
        done, started = 0, time.perf_counter()
        for obs_ids, images in iter_rgb_batches(images_file, batch_size):
            features = extractor.transform(images)
            done += len(obs_ids)
            rate = done / (time.perf_counter() - started)
            log.info("features %d/%d images (%.1f img/s)", done, total, rate)
            yield pa.RecordBatch.from_arrays([pa.array(obs_ids, pa.int64()), matrix_column(features)], schema=schema)

    return schema, batches()


def extract_features(images_file: str, method: str, options: dict, threads: int, batch_size: int, output: str) -> None:
    write_parquet_batches(output, *feature_batches(images_file, method, options, threads, batch_size))


def extract_each(files: list[tuple[str, str, str]], options: dict, threads: int, batch_size: int) -> None:
    """Each (images file, method, output) in turn, with `options` per method and the job's
    `threads`: every probe render's (or an arena's perturbed sets') features in one job, as
    each set takes about a job's start-up."""
    for images_file, method, output in files:
        extract_features(images_file, method, options[method], threads, batch_size, output)
