"""A recording as a source of observations: a folder of camera images and a table of poses.

A recording takes the simulator's place in the DAG: it is imported into the same
observations schema (`vpce.world.observations`), so every later rule runs on it unchanged.
This module holds the pure part: reading and checking the poses table against the image
files, and defining what a recording may lack.

Conventions (they decide Table 2's groups and the rate maps):

* Poses: ``x``, ``y`` in metres and ``theta`` in radians, counter-clockwise from +x,
  within [-2 pi, 2 pi] (a larger value is refused: most likely degrees).
* Order: the exploration order is the table's row order, or ``timestamp`` order when the
  table has one (stable sort; a datetime column counts in seconds); ``obs_id`` numbers
  the rows in that order. Messages name rows by their 1-based place in the file.
* Stops: the ``stop`` column when given (rows of one stop must be consecutive); else a new
  stop starts where ``timestamp`` jumps by more than ``stop_gap_s``; else where the
  position moves by more than ``stop_distance_m`` from the previous row. Stops are
  numbered 0, 1, ... in order of first appearance.
* Headings: the ``heading`` column (0 .. 7) when given; else ``theta`` binned to the
  nearest of the 8 headings (a tie goes to the higher one). Table 2's heading groups and
  the rate maps use the continuous ``theta``, ``x`` and ``y``; heading tuning, decoding's
  heading accuracy and the arena-view titles use the bins.
* Split: the ``split`` column (``formation`` / ``evaluation``) when given; else seeded as
  for a simulated walk (`split_labels`).
"""

from __future__ import annotations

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
    """One walk of a `datasets` entry of the config (see config/README.md)."""

    images: str
    poses: str
    stop_gap_s: float = 1.0
    stop_distance_m: float = 0.05
    resize_to: tuple[int, int] | None = None
    drop_alpha: bool = False


def recording_spec(entry: dict, walk: str) -> RecordingSpec:
    """The spec of one walk of a dataset entry: `fitted`, or `held_out` (the entry's
    `held_out` files, with the entry's options)."""
    files = entry if walk == "fitted" else entry["held_out"]
    options = {key: entry[key] for key in ("stop_gap_s", "stop_distance_m", "drop_alpha") if key in entry}
    resize_to = entry.get("resize_to")
    return RecordingSpec(
        images=files["images"], poses=files["poses"], resize_to=tuple(resize_to) if resize_to else None, **options
    )


def image_files(images: str) -> dict[str, Path]:
    """name -> file of a recording's images: every PNG/JPEG file directly in a folder, or
    the files a glob matches (``**`` recurses; a path with * ? or [ is a glob). Names are
    paths relative to the folder, or to the glob's part before its first wildcard, with /."""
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
    return dict(sorted(found.items()))


def read_pose_table(path: str | Path) -> pd.DataFrame:
    """The poses table (CSV or Parquet) as read; a datetime or duration `timestamp` in seconds."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"poses: {path} does not exist")
    if path.suffix.lower() == ".csv":
        poses = pd.read_csv(path)
    elif path.suffix.lower() == ".parquet":
        poses = pd.read_parquet(path)
    else:
        raise RecordingError(f"poses: {path} is neither .csv nor .parquet")
    if "timestamp" in poses.columns:
        stamp = poses["timestamp"]
        if pd.api.types.is_datetime64_any_dtype(stamp):
            poses["timestamp"] = (stamp - stamp.min()).dt.total_seconds()
        elif pd.api.types.is_timedelta64_dtype(stamp):
            poses["timestamp"] = stamp.dt.total_seconds()
    return poses


def rows_named(rows) -> str:
    """Data rows (1-based, a CSV's header line not counted), the first few of them."""
    rows = np.asarray(rows)
    shown = ", ".join(str(r) for r in rows[:_SHOWN])
    return f"row{'s' if len(rows) > 1 else ''} {shown}{' ...' if len(rows) > _SHOWN else ''} ({len(rows)} in all)"


def _rows(mask: np.ndarray) -> str:
    return rows_named(np.flatnonzero(mask) + 1)


def check_pose_table(poses: pd.DataFrame, source: str, held_out: bool = False) -> None:
    """Refuse a table that cannot describe a walk, naming the file, column and rows."""
    missing = [c for c in REQUIRED_COLUMNS if c not in poses.columns]
    if missing:
        columns = ", ".join(map(str, poses.columns))
        raise RecordingError(f"{source}: no column {', '.join(missing)} (columns: {columns})")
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
    """The rows in exploration order (by timestamp, stably, when there is one), each with
    `row`, its 1-based place in the file."""
    poses = poses.assign(row=np.arange(1, len(poses) + 1))
    if "timestamp" in poses.columns:
        poses = poses.sort_values("timestamp", kind="stable")
    return poses.reset_index(drop=True)


def define_stops(poses: pd.DataFrame, stop_gap_s: float, stop_distance_m: float, source: str) -> np.ndarray:
    """Stop index of each row (rows in walk order, each with its file `row`), numbered from 0
    by first appearance."""
    if "stop" in poses.columns:
        given = poses["stop"].to_numpy(dtype=np.int64)
        starts = np.r_[True, given[1:] != given[:-1]]
        revisited = pd.Series(given[starts]).duplicated().to_numpy()
        if revisited.any():
            stop = given[starts][revisited][0]
            rows = poses["row"].to_numpy()[given == stop]
            raise RecordingError(
                f"{source}: the rows of stop {stop} are not consecutive in walk order: {rows_named(rows)}"
            )
    elif "timestamp" in poses.columns:
        starts = np.r_[True, np.diff(poses["timestamp"].to_numpy(dtype=float)) > stop_gap_s]
    else:
        xy = poses[["x", "y"]].to_numpy(dtype=float)
        starts = np.r_[True, np.hypot(*np.diff(xy, axis=0).T) > stop_distance_m]
    return np.cumsum(starts) - 1


def nearest_heading(theta: np.ndarray) -> np.ndarray:
    """The nearest of the 8 headings (index 0 .. 7) to each angle; a tie goes to the higher."""
    return np.mod(np.floor(np.asarray(theta, dtype=float) / HEADING_STEP + 0.5), N_HEADINGS).astype(np.int64)


def recording_poses(
    poses: pd.DataFrame, spec: RecordingSpec, formation_fraction: float, rng, source: str, held_out: bool = False
) -> tuple[pd.DataFrame, dict]:
    """The observation poses (`vpce.world.observations.POSE_FIELDS`, plus `image` and the
    file `row`) of a checked table, and how its order, stops, headings and split were defined."""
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
            "row": poses["row"].to_numpy(),
        }
    )
    return table, defined


def match_images(poses: pd.DataFrame, files: dict[str, Path], source: str, images: str) -> list[Path]:
    """The file of each pose's image (`poses`: `image` and file `row`); every row must have
    one and every image a row."""
    names = poses["image"].tolist()
    missing = [i for i, name in enumerate(names) if name not in files]
    if missing:
        rows = poses["row"].to_numpy()
        shown = ", ".join(f"row {rows[i]} ({names[i]!r})" for i in sorted(missing, key=lambda i: rows[i])[:_SHOWN])
        raise RecordingError(f"{source}: {len(missing)} pose row(s) have no image in {images}: {shown}")
    unposed = sorted(set(files) - set(names))
    if unposed:
        raise RecordingError(
            f"{images}: {len(unposed)} image(s) have no pose row in {source}: {', '.join(unposed[:_SHOWN])}"
        )
    return [files[name] for name in names]


# --------------------------------------------------------------------------- image files

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JPEG_START, JPEG_END = b"\xff\xd8", b"\xff\xd9"
_JPEG_FRAMES = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}
_JPEG_BARE_MARKERS = {0x01, 0xD8, *range(0xD0, 0xD8)}  # markers without a length field
# PNG colour type -> (channels as OpenCV reads them, alpha); 3 is a palette, read as RGB.
_PNG_COLOURS = {0: ("grey", False), 2: ("rgb", False), 3: ("rgb", False), 4: ("grey", True), 6: ("rgb", True)}


@dataclass(frozen=True)
class ImageHeader:
    """What a PNG or JPEG file's header says: its size, channels and bit depth."""

    width: int
    height: int
    colour: str  # "rgb", "grey" or "cmyk"
    alpha: bool
    bits: int


def image_header(data: bytes, path: Path) -> ImageHeader:
    """The header of a complete PNG or JPEG file, read without decoding; a file that is
    neither, or that ends before its end marker (truncated), is refused. Bytes after the
    end marker (a camera's trailer) are allowed."""
    if data.startswith(PNG_SIGNATURE):
        if len(data) < 33 or data[12:16] != b"IHDR":
            raise RecordingError(f"{path}: truncated PNG (no header chunk)")
        at = 8
        while at + 8 <= len(data):
            length, kind = struct.unpack(">I", data[at : at + 4])[0], data[at + 4 : at + 8]
            if kind == b"IEND":
                break
            at += 12 + length
        else:
            raise RecordingError(f"{path}: truncated PNG (no IEND chunk)")
        width, height = struct.unpack(">II", data[16:24])
        bits = 8 if data[25] == 3 else data[24]  # a palette's indices may be narrower; its colours are 8-bit
        colour, alpha = _PNG_COLOURS.get(data[25], ("unknown", False))
        return ImageHeader(width, height, colour, alpha, bits)
    if data.startswith(JPEG_START):
        at, frame = 2, None
        while at < len(data) and frame is None:
            if data[at] != 0xFF:
                raise RecordingError(f"{path}: JPEG without a readable frame header")
            while at < len(data) and data[at] == 0xFF:  # fill bytes
                at += 1
            if at >= len(data):
                break
            marker, at = data[at], at + 1
            if marker in _JPEG_BARE_MARKERS:
                continue
            if at + 2 > len(data):
                break
            if marker in _JPEG_FRAMES and at + 8 <= len(data):
                precision, (height, width), components = (
                    data[at + 2],
                    struct.unpack(">HH", data[at + 3 : at + 7]),
                    data[at + 7],
                )
                frame = ImageHeader(
                    width, height, {1: "grey", 3: "rgb", 4: "cmyk"}.get(components, "unknown"), False, precision
                )
                frame_at = at
            at += struct.unpack(">H", data[at : at + 2])[0]
        if frame is None:
            raise RecordingError(f"{path}: JPEG without a readable frame header (truncated?)")
        if data.rfind(JPEG_END) < frame_at:
            raise RecordingError(f"{path}: truncated JPEG (no end-of-image marker after its frame)")
        return frame
    raise RecordingError(f"{path}: neither a PNG nor a JPEG file (by its first bytes)")


def check_image_files(paths: list[Path], spec: RecordingSpec) -> tuple[int, int]:
    """Every image complete, 8-bit RGB (an alpha channel only with `drop_alpha`) and, unless
    `resize_to` is set, of one size; return the size the observations get. Reads headers
    only, so a bad file stops the import before any image is decoded."""
    first_size, first_path = None, None
    for path in paths:
        header = image_header(path.read_bytes(), path)
        if header.bits != 8:
            raise RecordingError(f"{path}: {header.bits}-bit pixels; only 8-bit images are supported")
        if header.colour != "rgb":
            raise RecordingError(f"{path}: {header.colour} image; only RGB images are supported")
        if header.alpha and not spec.drop_alpha:
            raise RecordingError(
                f"{path}: has an alpha channel; set drop_alpha: true in the dataset's entry to discard it"
            )
        size = (header.width, header.height)
        if first_size is None:
            first_size, first_path = size, path
        elif size != first_size and spec.resize_to is None:
            raise RecordingError(
                f"{path}: {size[0]}x{size[1]} pixels, but {first_path} is {first_size[0]}x{first_size[1]}: "
                "images of mixed sizes need resize_to (width, height) in the dataset's entry"
            )
    return tuple(spec.resize_to) if spec.resize_to is not None else first_size
