"""A recording as a source of observations: a folder of camera images and a table of poses.

A recording takes the simulator's place in the DAG: it is imported into the same
observations schema (`vpce.world.observations`), so every later rule runs on it unchanged.
This module holds the pure part: reading and checking the poses table against the image
files, and defining what a recording may lack.

Conventions (they decide Table 2's groups and the rate maps):

* Poses: ``x``, ``y`` in metres and ``theta`` in radians, counter-clockwise from +x,
  within [-2 pi, 2 pi] (a larger value is refused: most likely degrees).
* Order: the exploration order is the table's row order, or ``timestamp`` order when the
  table has one (stable sort); ``obs_id`` numbers the rows in that order.
* Stops: the ``stop`` column when given (rows of one stop must be consecutive); else a new
  stop starts where ``timestamp`` jumps by more than ``stop_gap_s``; else where the
  position moves by more than ``stop_distance_m`` from the previous row. Stops are
  numbered 0, 1, ... in order of first appearance.
* Headings: the ``heading`` column (0 .. 7) when given; else ``theta`` binned to the
  nearest of the 8 headings. Table 2's heading groups and the rate maps use the
  continuous ``theta``, ``x`` and ``y``; only heading tuning uses the bins.
* Split: the ``split`` column (``formation`` / ``evaluation``) when given; else seeded as
  for a simulated walk (`split_labels`).
"""

from __future__ import annotations

import hashlib
import math
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from vpce.world.exploration import split_labels
from vpce.world.headings import HEADING_STEP, N_HEADINGS

REQUIRED_COLUMNS = ("image", "x", "y", "theta")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
SPLITS = ("formation", "evaluation")
GLOB_CHARACTERS = set("*?[")
_SHOWN = 5  # rows or files named in one message


class RecordingError(ValueError):
    """A recording that cannot be imported; the message names the file, the row or the image."""


@dataclass(frozen=True)
class RecordingSpec:
    """One `datasets` entry of the config (see config/README.md)."""

    name: str
    images: str
    poses: str
    stop_gap_s: float = 1.0
    stop_distance_m: float = 0.05
    resize_to: tuple[int, int] | None = None
    drop_alpha: bool = False


def image_files(images: str) -> tuple[Path, dict[str, Path]]:
    """(root, name -> file) of a recording's images: every PNG/JPEG file directly in a
    folder, or the files a glob matches (``**`` recurses). Names are paths relative to the
    root (the folder, or the glob's part before its first wildcard), with ``/``."""
    parts = Path(images).parts
    wild = next((i for i, part in enumerate(parts) if GLOB_CHARACTERS & set(part)), None)
    if wild is None:
        root = Path(images)
        if not root.is_dir():
            raise RecordingError(f"images: {images} is not a folder (nor a glob with * ? or [)")
        files = [path for path in root.iterdir() if path.is_file()]
    else:
        root = Path(*parts[:wild]) if wild else Path(".")
        if not root.is_dir():
            raise RecordingError(f"images: {images}: the folder {root} before the wildcard does not exist")
        files = [path for path in root.glob(str(Path(*parts[wild:]))) if path.is_file()]
    found = {path.relative_to(root).as_posix(): path for path in files if path.suffix.lower() in IMAGE_SUFFIXES}
    if not found:
        raise RecordingError(f"images: {images} holds no image file ({', '.join(IMAGE_SUFFIXES)})")
    return root, dict(sorted(found.items()))


def read_pose_table(path: str | Path) -> pd.DataFrame:
    """The poses table (CSV or Parquet) as read, before any check."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"poses: {path} does not exist")
    if path.suffix.lower() == ".csv":
        return pd.read_csv(path)
    if path.suffix.lower() == ".parquet":
        return pd.read_parquet(path)
    raise RecordingError(f"poses: {path} is neither .csv nor .parquet")


def _rows(mask: np.ndarray) -> str:
    """The first failing data rows, 1-based (a CSV's header line is not counted)."""
    rows = np.flatnonzero(mask) + 1
    shown = ", ".join(str(r) for r in rows[:_SHOWN])
    return f"row{'s' if len(rows) > 1 else ''} {shown}{' ...' if len(rows) > _SHOWN else ''} ({len(rows)} in all)"


def check_pose_table(poses: pd.DataFrame, source: str, held_out: bool = False) -> None:
    """Refuse a table that cannot describe a walk, naming the file, column and rows."""
    missing = [c for c in REQUIRED_COLUMNS if c not in poses.columns]
    if missing:
        raise RecordingError(
            f"{source}: no column {', '.join(missing)} (columns: {', '.join(map(str, poses.columns))})"
        )
    if poses.empty:
        raise RecordingError(f"{source}: no rows")
    names = poses["image"]
    if names.isna().any():
        raise RecordingError(f"{source}: column image is empty in {_rows(names.isna().to_numpy())}")
    duplicated = names.astype(str).duplicated(keep=False).to_numpy()
    if duplicated.any():
        raise RecordingError(f"{source}: image names repeat in {_rows(duplicated)}: {names[duplicated].iloc[0]!r}")
    for column in ("x", "y", "theta", "timestamp"):
        if column in poses.columns:
            values = pd.to_numeric(poses[column], errors="coerce").to_numpy(dtype=float)
            bad = ~np.isfinite(values)
            if bad.any():
                raise RecordingError(f"{source}: column {column} is not a finite number in {_rows(bad)}")
    theta = poses["theta"].to_numpy(dtype=float)
    beyond = np.abs(theta) > 2 * math.pi + 1e-9
    if beyond.any():
        hint = " (they look like degrees: give radians, degrees x pi / 180)" if np.abs(theta).max() <= 360 else ""
        raise RecordingError(
            f"{source}: column theta must be in radians within [-2 pi, 2 pi]; {_rows(beyond)} are beyond, "
            f"largest {np.abs(theta).max():g}{hint}"
        )
    for column, low, high in (("heading", 0, N_HEADINGS - 1), ("stop", 0, None)):
        if column in poses.columns:
            values = pd.to_numeric(poses[column], errors="coerce").to_numpy(dtype=float)
            bad = ~np.isfinite(values) | (values != np.round(values)) | (values < low)
            if high is not None:
                bad |= values > high
            if bad.any():
                limits = f"{low} .. {high}" if high is not None else f">= {low}"
                raise RecordingError(f"{source}: column {column} must be an integer {limits}; {_rows(bad)} are not")
    if "split" in poses.columns:
        allowed = ("held_out",) if held_out else SPLITS
        bad = ~poses["split"].isin(allowed).to_numpy()
        if bad.any():
            raise RecordingError(
                f"{source}: column split must be {' or '.join(allowed)}; {_rows(bad)} are not "
                f"(first: {poses['split'][bad].iloc[0]!r})"
            )


def walk_order(poses: pd.DataFrame) -> pd.DataFrame:
    """The rows in exploration order: by timestamp (stable) when there is one."""
    if "timestamp" in poses.columns:
        poses = poses.sort_values("timestamp", kind="stable")
    return poses.reset_index(drop=True)


def define_stops(poses: pd.DataFrame, stop_gap_s: float, stop_distance_m: float, source: str) -> np.ndarray:
    """Stop index of each row (rows in walk order), numbered from 0 by first appearance."""
    if "stop" in poses.columns:
        given = poses["stop"].to_numpy(dtype=np.int64)
        starts = np.r_[True, given[1:] != given[:-1]]
        revisited = pd.Series(given[starts]).duplicated().to_numpy()
        if revisited.any():
            stop = given[starts][revisited][0]
            raise RecordingError(f"{source}: the rows of stop {stop} are not consecutive (in walk order)")
    elif "timestamp" in poses.columns:
        starts = np.r_[True, np.diff(poses["timestamp"].to_numpy(dtype=float)) > stop_gap_s]
    else:
        xy = poses[["x", "y"]].to_numpy(dtype=float)
        starts = np.r_[True, np.hypot(*np.diff(xy, axis=0).T) > stop_distance_m]
    return np.cumsum(starts) - 1


def nearest_heading(theta: np.ndarray) -> np.ndarray:
    """The nearest of the 8 headings (index 0 .. 7) to each angle."""
    return np.mod(np.round(np.asarray(theta, dtype=float) / HEADING_STEP), N_HEADINGS).astype(np.int64)


def recording_poses(
    poses: pd.DataFrame, spec: RecordingSpec, formation_fraction: float, rng, source: str, held_out: bool = False
) -> tuple[pd.DataFrame, dict]:
    """The observation poses (`vpce.world.observations.POSE_FIELDS` plus `image`) of a
    checked table, and how its stops, headings and split were defined."""
    check_pose_table(poses, source, held_out)
    poses = walk_order(poses)
    n = len(poses)
    defined = {
        "order": "timestamp" if "timestamp" in poses.columns else "rows",
        "stops": "stop" if "stop" in poses.columns else "timestamp" if "timestamp" in poses.columns else "distance",
        "headings": "heading" if "heading" in poses.columns else "nearest of 8",
        "split": "split" if "split" in poses.columns else ("held_out" if held_out else "seeded"),
    }
    if held_out:
        split = np.full(n, "held_out", dtype=object)
    elif "split" in poses.columns:
        split = poses["split"].to_numpy(dtype=object)
    else:
        split = split_labels(n, formation_fraction, rng)
    theta = poses["theta"].to_numpy(dtype=float)
    heading = poses["heading"].to_numpy(dtype=np.int64) if "heading" in poses.columns else nearest_heading(theta)
    table = pd.DataFrame(
        {
            "obs_id": np.arange(n, dtype=np.int64),
            "stop": define_stops(poses, spec.stop_gap_s, spec.stop_distance_m, source).astype(np.int64),
            "x": poses["x"].to_numpy(dtype=float),
            "y": poses["y"].to_numpy(dtype=float),
            "theta": theta,
            "heading": heading,
            "split": split,
            "image": poses["image"].astype(str).to_numpy(),
        }
    )
    return table, defined


def match_images(names, files: dict[str, Path], source: str, images: str) -> list[Path]:
    """The file of each pose row's image; every row must have one and every image a row."""
    names = list(names)
    missing = [i for i, name in enumerate(names) if name not in files]
    if missing:
        shown = ", ".join(f"row {i + 1} ({names[i]!r})" for i in missing[:_SHOWN])
        raise RecordingError(f"{source}: {len(missing)} pose row(s) have no image in {images}: {shown}")
    unposed = sorted(set(files) - set(names))
    if unposed:
        raise RecordingError(
            f"{images}: {len(unposed)} image(s) have no pose row in {source}: {', '.join(unposed[:_SHOWN])}"
        )
    return [files[name] for name in names]


# --------------------------------------------------------------------------- image files

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_END = b"IEND\xaeB`\x82"
JPEG_START, JPEG_END = b"\xff\xd8", b"\xff\xd9"
_JPEG_FRAMES = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}


def image_size(data: bytes, path: Path) -> tuple[int, int]:
    """(width, height) of a complete PNG or JPEG file, from its header, without decoding;
    a file that is neither, or that ends before its end marker (truncated), is refused."""
    if data.startswith(PNG_SIGNATURE):
        if not data.endswith(PNG_END) or len(data) < 33:
            raise RecordingError(f"{path}: truncated PNG (no IEND chunk at the end)")
        return struct.unpack(">II", data[16:24])
    if data.startswith(JPEG_START):
        if not data.rstrip(b"\x00").endswith(JPEG_END):
            raise RecordingError(f"{path}: truncated JPEG (no end-of-image marker)")
        at = 2
        while at + 9 < len(data):
            if data[at] != 0xFF:
                break
            marker, length = data[at + 1], struct.unpack(">H", data[at + 2 : at + 4])[0]
            if marker in _JPEG_FRAMES:
                height, width = struct.unpack(">HH", data[at + 5 : at + 9])
                return width, height
            at += 2 + length
        raise RecordingError(f"{path}: JPEG without a readable frame header")
    raise RecordingError(f"{path}: neither a PNG nor a JPEG file (by its first bytes)")


def check_image_files(paths: list[Path], resize_to: tuple[int, int] | None) -> tuple[int, int]:
    """Every image complete and, unless `resize_to` is set, of one size; return the size the
    observations get. Reads headers only, so a bad file stops the import before any decoding."""
    first_size, first_path = None, None
    for path in paths:
        size = image_size(path.read_bytes(), path)
        if first_size is None:
            first_size, first_path = size, path
        elif size != first_size and resize_to is None:
            raise RecordingError(
                f"{path}: {size[0]}x{size[1]} pixels, but {first_path} is {first_size[0]}x{first_size[1]}: "
                "images of mixed sizes need resize_to (width, height) in the dataset's entry"
            )
    return tuple(resize_to) if resize_to is not None else first_size


def file_sha256(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
