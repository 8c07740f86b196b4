"""File edges: PNG codecs for the image columns, atomic Parquet writing, batched image reading.

Every writer goes to a temporary name in the target folder and is renamed into place
only when complete, so an interrupted job never leaves a truncated file that looks done.
OpenCV is imported by the image functions only: most jobs read and write tables alone, and
every job imports this module.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import sys
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

METADATA_KEY = b"vpce"


def _png_options(cv2) -> list[int]:
    """Fastest zlib level and no PNG row filter: measured 2x faster than OpenCV's default
    adaptive filtering on rendered frames, and no larger, so encoding stays small next to
    rendering (benchmarks/bench_simulation.py)."""
    return [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_NONE]


class ImageDecodeError(ValueError):
    """An image cell that is missing or not a decodable PNG; the message names obs_id and file."""


def encode_rgb_png(rgb: np.ndarray) -> bytes:
    import cv2

    ok, buffer = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), _png_options(cv2))
    if not ok:
        raise ValueError("PNG encoding of an RGB image failed")
    return buffer.tobytes()


def encode_depth_png(depth_m: np.ndarray) -> bytes:
    """Depth as 16-bit PNG in millimetres (saturating at 65.535 m)."""
    import cv2

    millimetres = np.clip(np.round(depth_m * 1000.0), 0, np.iinfo(np.uint16).max).astype(np.uint16)
    ok, buffer = cv2.imencode(".png", millimetres, _png_options(cv2))
    if not ok:
        raise ValueError("PNG encoding of a depth image failed")
    return buffer.tobytes()


def decode_rgb_png(data: bytes | None, obs_id: int = -1, source: str = "<memory>") -> np.ndarray:
    """RGB uint8 (H, W, 3); grey images are expanded and an alpha channel is dropped."""
    import cv2

    if data is None or len(data) == 0:
        raise ImageDecodeError(f"{source}: obs_id {obs_id}: image is missing")
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise ImageDecodeError(f"{source}: obs_id {obs_id}: image bytes are not a decodable PNG")
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


class ImageInputError(ValueError):
    """An image file the feature pipeline cannot take; the message names the file."""


def load_image(path: Path, size: tuple[int, int], resize: bool, drop_alpha: bool) -> np.ndarray:
    """Read one image file as RGB uint8 of `size` (width, height), resized (cv2.INTER_AREA)
    if `resize`, or explain why not."""
    import cv2

    if not path.is_file():
        raise ImageInputError(f"{path}: no such file")
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ImageInputError(f"{path}: not an image OpenCV can read")
    if image.dtype != np.uint8:
        raise ImageInputError(f"{path}: {image.dtype} pixels; only 8-bit images are supported")
    if image.ndim == 2 or image.shape[2] == 1:
        raise ImageInputError(f"{path}: greyscale image; only RGB images are supported")
    if image.shape[2] == 4:
        if not drop_alpha:
            raise ImageInputError(
                f"{path}: has an alpha channel; discard it (--drop-alpha of vpce encode, drop_alpha of a dataset)"
            )
        image = image[:, :, :3]
    height, width = image.shape[:2]
    if (width, height) != size:
        if not resize:
            raise ImageInputError(
                f"{path}: {width}x{height} pixels, but {size[0]}x{size[1]} are needed; resize "
                "(--resize of vpce encode, resize_to of a dataset)"
            )
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def decode_depth_png(data: bytes) -> np.ndarray:
    """Depth in metres (float32) from a 16-bit millimetre PNG."""
    import cv2

    millimetres = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    return millimetres.astype(np.float32) / 1000.0


@contextmanager
def atomic_output(path: str | Path):
    """Yield a temporary path beside `path`; rename it to `path` only if the block succeeds.
    The temporary name keeps `path`'s suffix, for writers that check it (pynwb)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{path.name}.tmp-*"):  # left by a killed earlier attempt
        stale.unlink()
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}{path.suffix}")
    try:
        yield temporary
        os.replace(temporary, path)
    finally:
        if temporary.exists():
            temporary.unlink()


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes, read in 1 MiB blocks."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def with_metadata(schema: pa.Schema, metadata: dict) -> pa.Schema:
    """Attach the project's JSON metadata (sorted keys: deterministic bytes) to a schema."""
    return schema.with_metadata({METADATA_KEY: json.dumps(metadata, sort_keys=True).encode()})


def frame_table(frame, metadata: dict) -> pa.Table:
    """A pandas table as Arrow (no index), with the project's metadata beside pandas' own."""
    table = pa.Table.from_pandas(frame, preserve_index=False)
    return table.replace_schema_metadata(
        {**(table.schema.metadata or {}), **with_metadata(table.schema, metadata).metadata}
    )


def read_metadata(path: str | Path) -> dict:
    """The project's JSON metadata of a Parquet file written by this package."""
    schema = pq.read_schema(path)
    raw = (schema.metadata or {}).get(METADATA_KEY)
    if raw is None:
        raise ValueError(f"{path}: no '{METADATA_KEY.decode()}' metadata: not written by vpce")
    return json.loads(raw)


def write_parquet_batches(path: str | Path, schema: pa.Schema, batches: Iterable[pa.RecordBatch]) -> None:
    """Stream record batches into one Parquet file (a row group each), atomically."""
    with atomic_output(path) as temporary:
        with pq.ParquetWriter(temporary, schema, compression="zstd") as writer:
            for batch in batches:
                writer.write_batch(batch)


def write_table(path: str | Path, table: pa.Table) -> None:
    with atomic_output(path) as temporary:
        pq.write_table(table, temporary, compression="zstd")


def write_csv(path: str | Path, frame) -> None:
    with atomic_output(path) as temporary:
        frame.to_csv(temporary, index=False, float_format="%.6g")


def iter_rgb_batches(path: str | Path, batch_size: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Yield (obs_ids, images (N, H, W, 3) uint8) from an observations file, batch by batch."""
    parquet = pq.ParquetFile(path)
    for batch in parquet.iter_batches(batch_size=batch_size, columns=["obs_id", "rgb_png"]):
        obs_ids = batch.column("obs_id").to_numpy()
        images = [
            decode_rgb_png(data, int(obs_id), str(path))
            for obs_id, data in zip(obs_ids, batch.column("rgb_png").to_pylist(), strict=True)
        ]
        yield obs_ids, np.stack(images)


def log_to_file(path: str | Path) -> None:
    """Send the package's log records (progress, choices made) to a rule's log file."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path, mode="w")
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(logging.INFO)
    logging.captureWarnings(True)
    if not getattr(sys.excepthook, "logs_to_file", False):  # once per process
        sys.excepthook = _log_uncaught(sys.excepthook)


def _log_uncaught(previous):
    """An excepthook that writes the error that ends a job to its log, where Snakemake's
    "check log file(s) for error details" sends the user, and then reports it as before."""

    def hook(kind, value, traceback):
        logging.getLogger("vpce").critical("the job failed", exc_info=(kind, value, traceback))
        previous(kind, value, traceback)

    hook.logs_to_file = True
    return hook


FLOAT32 = pa.float32()


def matrix_column(matrix: np.ndarray, dtype: pa.DataType = FLOAT32) -> pa.FixedSizeListArray:
    """A 2-D array as an Arrow fixed-size-list column (one row per observation)."""
    width = matrix.shape[1]
    values = pa.array(np.ascontiguousarray(matrix).reshape(-1), type=dtype)
    return pa.FixedSizeListArray.from_arrays(values, width)


def column_matrix(table: pa.Table, column: str) -> np.ndarray:
    """A fixed-size-list column back to a 2-D numpy array, without a Python loop."""
    array = table.column(column).combine_chunks()
    width = array.type.list_size
    return array.flatten().to_numpy(zero_copy_only=False).reshape(-1, width)


OBS_ID_FIELD = pa.field("obs_id", pa.int64())


def vector_schema(column: str, width: int, metadata: dict, id_field: pa.Field = OBS_ID_FIELD) -> pa.Schema:
    """The schema of a features (`feature`) or activations (`activation`) file: an id and a
    fixed-size float32 vector per row, with the project's metadata."""
    return with_metadata(pa.schema([id_field, pa.field(column, pa.list_(pa.float32(), width))]), metadata)


def vector_table(ids, column: str, matrix: np.ndarray, metadata: dict, id_field: pa.Field = OBS_ID_FIELD) -> pa.Table:
    """One features/activations table of `vector_schema` from ids and a (n, width) matrix."""
    schema = vector_schema(column, matrix.shape[1], metadata, id_field)
    return pa.Table.from_arrays([pa.array(ids, id_field.type), matrix_column(matrix)], schema=schema)


def read_vectors(path: str | Path, column: str) -> tuple[np.ndarray, np.ndarray]:
    """(obs_id, matrix) from a features or activations Parquet file."""
    table = pq.read_table(path, columns=["obs_id", column])
    return table.column("obs_id").to_numpy(), column_matrix(table, column)


def read_aligned_vectors(path: str | Path, column: str, rows, rows_file: str | Path) -> np.ndarray:
    """The matrix of a features/activations file, checked to be row for row the same
    observations (obs_id) as `rows`, a table read from `rows_file`."""
    obs_ids, matrix = read_vectors(path, column)
    if not np.array_equal(obs_ids, np.asarray(rows["obs_id"])):
        raise ValueError(f"{path}: obs_id column does not match {rows_file}")
    return matrix
