"""Recorded datasets: the poses table, the image files and the import into observations."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from vpce.io import decode_rgb_png, read_metadata
from vpce.steps.datasets import export_recording, recorded_observations
from vpce.world.recordings import (
    RecordingError,
    RecordingSpec,
    check_image_files,
    define_stops,
    image_files,
    nearest_heading,
    read_pose_table,
    recording_poses,
)

PARAMS = {
    "seed": 3,
    "stream_name": "rec",
    "robot": {"collision_radius": 0.25},
    "exploration": {"formation_fraction": 0.75, "step": 0.3},
    "batch_size": 4,
}


def make_recording(folder, n=10, size=(32, 24), columns=None, suffix=".png"):
    """n small random images and a poses CSV of a straight walk; returns the entry."""
    folder.mkdir(parents=True, exist_ok=True)
    images = folder / "images"
    images.mkdir()
    rng = np.random.default_rng(0)
    names = []
    for i in range(n):
        name = f"img_{i:03d}{suffix}"
        cv2.imwrite(str(images / name), rng.integers(0, 256, (size[1], size[0], 3), dtype=np.uint8))
        names.append(name)
    poses = pd.DataFrame({"image": names, "x": np.linspace(-1, 1, n), "y": np.zeros(n), "theta": np.linspace(0, 6, n)})
    for column, values in (columns or {}).items():
        poses[column] = values
    poses.to_csv(folder / "poses.csv", index=False)
    return {"images": str(images), "poses": str(folder / "poses.csv")}


def import_rows(entry, walk="fitted", arena_file=None):
    schema, batches = recorded_observations("rec", entry, arena_file, PARAMS, walk)
    return schema, list(batches)


def message(entry, walk="fitted") -> str:
    with pytest.raises(RecordingError) as error:
        import_rows(entry, walk)
    return str(error.value)


# ----------------------------------------------------------------------------- happy path


def test_import_gives_the_simulators_schema_with_seeded_split_and_derived_stops(tmp_path):
    entry = make_recording(tmp_path, n=10)
    schema, batches = import_rows(entry)
    table = pa.Table.from_batches(batches, schema=schema).to_pandas()
    assert list(table.columns) == ["obs_id", "stop", "x", "y", "theta", "heading", "split", "rgb_png", "depth_png"]
    assert table["obs_id"].tolist() == list(range(10))
    # Positions 0.22 m apart and no timestamp: every row is its own stop (distance rule).
    assert table["stop"].tolist() == list(range(10))
    assert (table["split"] == "formation").sum() == round(0.75 * 10)
    assert table["heading"].tolist() == nearest_heading(np.linspace(0, 6, 10)).tolist()
    assert table["depth_png"].isna().all()
    original = cv2.cvtColor(cv2.imread(str(tmp_path / "images" / "img_004.png")), cv2.COLOR_BGR2RGB)
    np.testing.assert_array_equal(decode_rgb_png(table["rgb_png"][4]), original)
    meta = read_schema_metadata(schema)
    assert meta["source"]["defined"] == {
        "order": "rows",
        "stops": "distance",
        "headings": "nearest of 8",
        "split": "seeded",
    }
    assert meta["camera"] == {"width": 32, "height": 24}


def read_schema_metadata(schema):
    import json

    return json.loads(schema.metadata[b"vpce"])


def test_the_seeded_split_changes_with_the_seed_and_stream_name_only(tmp_path):
    entry = make_recording(tmp_path, n=40)

    def split(entry, seed=3):
        schema, batches = recorded_observations("rec", entry, None, {**PARAMS, "seed": seed}, "fitted")
        return pa.Table.from_batches(batches, schema=schema).column("split").to_pylist()

    assert split(entry) == split(entry)
    assert split(entry) != split(entry, seed=4)
    schema, batches = recorded_observations("rec", entry, None, {**PARAMS, "stream_name": "open"}, "fitted")
    assert split(entry) != pa.Table.from_batches(batches, schema=schema).column("split").to_pylist()


def test_timestamps_order_the_walk_and_their_gaps_make_stops():
    poses = pd.DataFrame(
        {
            "image": list("abcdef"),
            "x": [0.0, 0.0, 1.0, 1.0, 1.0, 2.0],
            "y": 0.0,
            "theta": 0.0,
            "timestamp": [5.0, 0.0, 0.5, 10.0, 10.2, 30.0],
        }
    )
    table, defined = recording_poses(poses, RecordingSpec("i", "p"), 0.5, np.random.default_rng(0), "p")
    assert table["image"].tolist() == list("bcadef")  # by timestamp
    assert table["stop"].tolist() == [0, 0, 1, 2, 2, 3]  # gaps above 1 s
    assert table["row"].tolist() == [2, 3, 1, 4, 5, 6]  # each row's place in the file
    assert defined["stops"] == "timestamp"


def test_given_stops_headings_and_split_are_kept():
    poses = pd.DataFrame(
        {
            "image": list("abcd"),
            "x": 0.0,
            "y": 0.0,
            "theta": [0.0, math.pi / 4, 0.0, math.pi / 4],
            "stop": [4, 4, 9, 9],
            "heading": [0, 1, 0, 1],
            "split": ["formation", "evaluation", "formation", "formation"],
        }
    )
    table, defined = recording_poses(poses, RecordingSpec("i", "p"), 0.5, np.random.default_rng(0), "p")
    assert table["stop"].tolist() == [0, 0, 1, 1]  # renumbered by first appearance
    assert table["split"].tolist() == poses["split"].tolist()
    assert defined == {"order": "rows", "stops": "stop", "headings": "heading", "split": "split"}


def test_nearest_heading_bins_to_the_eight_headings():
    theta = np.array([0.0, 0.39, 0.40, math.pi, -math.pi / 4, 2 * math.pi - 0.1])
    assert nearest_heading(theta).tolist() == [0, 0, 1, 4, 7, 0]
    ties = np.array([1, 3, 5]) * math.pi / 8  # halfway between two headings: the higher one
    assert nearest_heading(ties).tolist() == [1, 2, 3]


def test_distance_rule_makes_stops_of_images_taken_in_place():
    poses = pd.DataFrame({"x": [0.0, 0.01, 0.02, 0.5, 0.5], "y": 0.0})
    assert define_stops(poses, 1.0, 0.05, "p").tolist() == [0, 0, 0, 1, 1]


def test_resize_to_resizes_mixed_sizes(tmp_path):
    entry = make_recording(tmp_path, n=4)
    cv2.imwrite(str(tmp_path / "images" / "img_002.png"), np.zeros((50, 40, 3), np.uint8))
    schema, batches = import_rows({**entry, "resize_to": [16, 16]})
    images = [decode_rgb_png(data) for batch in batches for data in batch.column("rgb_png").to_pylist()]
    assert {image.shape for image in images} == {(16, 16, 3)}


def test_a_glob_selects_images_and_names_them_relative_to_its_folder(tmp_path):
    entry = make_recording(tmp_path, n=3)
    (tmp_path / "images" / "notes.txt").write_text("not an image")
    files = image_files(str(tmp_path / "images" / "*.png"))
    assert list(files) == ["img_000.png", "img_001.png", "img_002.png"]
    assert files["img_001.png"] == tmp_path / "images" / "img_001.png"
    assert list(image_files(entry["images"])) == list(files)  # the folder form ignores other files


def test_a_recursive_glob_names_images_by_their_subfolder(tmp_path):
    for day in ("day1", "day2"):
        (tmp_path / "rec" / day).mkdir(parents=True)
        cv2.imwrite(str(tmp_path / "rec" / day / "a.jpg"), np.zeros((8, 8, 3), np.uint8))
    assert list(image_files(str(tmp_path / "rec" / "**" / "*.jpg"))) == ["day1/a.jpg", "day2/a.jpg"]
    with pytest.raises(RecordingError, match="is not a folder"):
        image_files(str(tmp_path / "rec" / "day1" / "a.jpg"))


def test_a_parquet_poses_table_with_datetime_timestamps(tmp_path):
    entry = make_recording(tmp_path, n=6)
    poses = pd.read_csv(entry["poses"])
    poses["timestamp"] = pd.to_datetime("2026-01-01") + pd.to_timedelta([0, 0.5, 5, 5.5, 10, 10.5], unit="s")
    poses.to_parquet(tmp_path / "poses.parquet")
    schema, batches = import_rows({**entry, "poses": str(tmp_path / "poses.parquet")})
    table = pa.Table.from_batches(batches, schema=schema).to_pandas()
    assert table["stop"].tolist() == [0, 0, 1, 1, 2, 2]  # gaps of 4.5 s in seconds, not nanoseconds
    assert read_schema_metadata(schema)["source"]["defined"]["stops"] == "timestamp"


def test_jpeg_images_are_read(tmp_path):
    entry = make_recording(tmp_path, n=3, suffix=".jpg")
    schema, batches = import_rows(entry)
    assert sum(len(b) for b in batches) == 3


def test_export_then_import_gives_the_same_poses_and_pixels(tmp_path):
    entry = make_recording(tmp_path / "a", n=12)
    schema, batches = import_rows(entry)
    first = tmp_path / "first.parquet"
    pq.write_table(pa.Table.from_batches(batches, schema=schema), first)
    assert export_recording(str(first), tmp_path / "exported", tmp_path / "exported.csv") == 12
    again = {"images": str(tmp_path / "exported"), "poses": str(tmp_path / "exported.csv")}
    schema2, batches2 = import_rows(again)
    a = pq.read_table(first).to_pandas()
    b = pa.Table.from_batches(batches2, schema=schema2).to_pandas()
    pd.testing.assert_frame_equal(a.drop(columns=["rgb_png", "depth_png"]), b.drop(columns=["rgb_png", "depth_png"]))
    for x, y in zip(a["rgb_png"], b["rgb_png"], strict=True):
        np.testing.assert_array_equal(decode_rgb_png(x), decode_rgb_png(y))


def test_export_refuses_a_folder_that_is_not_empty(tmp_path):
    entry = make_recording(tmp_path / "a", n=2)
    schema, batches = import_rows(entry)
    path = tmp_path / "obs.parquet"
    pq.write_table(pa.Table.from_batches(batches, schema=schema), path)
    assert read_metadata(path)["kind"] == "observations"
    with pytest.raises(ValueError, match="not empty"):
        export_recording(str(path), tmp_path / "a", tmp_path / "p.csv")


# ----------------------------------------------------------------------------- bad input


def test_a_pose_row_with_no_image(tmp_path):
    entry = make_recording(tmp_path, n=5)
    (tmp_path / "images" / "img_003.png").unlink()
    text = message(entry)
    assert "poses.csv" in text and "row 4 ('img_003.png')" in text and "no image" in text


def test_an_image_with_no_pose(tmp_path):
    entry = make_recording(tmp_path, n=5)
    cv2.imwrite(str(tmp_path / "images" / "extra.png"), np.zeros((24, 32, 3), np.uint8))
    text = message(entry)
    assert "extra.png" in text and "no pose row" in text


def test_duplicate_image_names(tmp_path):
    entry = make_recording(tmp_path, n=5)
    poses = pd.read_csv(entry["poses"])
    poses.loc[3, "image"] = poses.loc[1, "image"]
    poses.to_csv(entry["poses"], index=False)
    text = message(entry)
    assert "repeat" in text and "rows 2, 4" in text and "img_001.png" in text


def test_an_unreadable_image(tmp_path):
    entry = make_recording(tmp_path, n=5)
    (tmp_path / "images" / "img_002.png").write_bytes(b"this is not a picture")
    text = message(entry)
    assert "img_002.png" in text and "neither a PNG nor a JPEG" in text


@pytest.mark.parametrize("suffix", [".png", ".jpg"])
def test_a_truncated_image(tmp_path, suffix):
    entry = make_recording(tmp_path, n=5, suffix=suffix)
    path = tmp_path / "images" / f"img_002{suffix}"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    text = message(entry)
    assert f"img_002{suffix}" in text and "truncated" in text


def test_mixed_sizes_without_resize(tmp_path):
    entry = make_recording(tmp_path, n=5)
    cv2.imwrite(str(tmp_path / "images" / "img_003.png"), np.zeros((30, 30, 3), np.uint8))
    text = message(entry)
    assert "img_003.png: 30x30 pixels" in text and "32x24" in text and "resize_to" in text


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_poses(tmp_path, value):
    entry = make_recording(tmp_path, n=5)
    poses = pd.read_csv(entry["poses"])
    poses.loc[2, "y"] = value
    poses.to_csv(entry["poses"], index=False)
    text = message(entry)
    assert "column y is not a finite number in row 3 " in text


def test_theta_in_degrees(tmp_path):
    entry = make_recording(tmp_path, n=5, columns={"theta": [0.0, 45.0, 90.0, 180.0, 270.0]})
    text = message(entry)
    assert "radians" in text and "look like degrees" in text and "rows 2, 3, 4, 5" in text and "largest 270" in text


def test_an_empty_folder(tmp_path):
    (tmp_path / "images").mkdir()
    pd.DataFrame({"image": ["a.png"], "x": [0.0], "y": [0.0], "theta": [0.0]}).to_csv(tmp_path / "p.csv", index=False)
    with pytest.raises(RecordingError, match="holds no image file"):
        import_rows({"images": str(tmp_path / "images"), "poses": str(tmp_path / "p.csv")})


def test_missing_columns_and_files(tmp_path):
    pd.DataFrame({"image": ["a.png"], "x": [0.0]}).to_csv(tmp_path / "p.csv", index=False)
    with pytest.raises(RecordingError, match=r"p.csv: no column y, theta"):
        recording_poses(read_pose_table(tmp_path / "p.csv"), RecordingSpec("i", "p"), 0.5, None, "p.csv")
    with pytest.raises(RecordingError, match="does not exist"):
        read_pose_table(tmp_path / "absent.csv")
    (tmp_path / "p.txt").write_text("image,x,y,theta\n")
    with pytest.raises(RecordingError, match="neither .csv nor .parquet"):
        read_pose_table(tmp_path / "p.txt")


def test_stops_that_are_not_consecutive(tmp_path):
    entry = make_recording(tmp_path, n=4, columns={"stop": [0, 1, 0, 2]})
    assert "rows of stop 0 are not consecutive in walk order: rows 1, 3" in message(entry)


def test_a_split_that_is_not_formation_or_evaluation(tmp_path):
    entry = make_recording(tmp_path, n=3, columns={"split": ["formation", "train", "evaluation"]})
    assert "column split must be formation or evaluation; row 2" in message(entry)


def test_headings_out_of_range(tmp_path):
    entry = make_recording(tmp_path, n=3, columns={"heading": [0, 8, 1]})
    assert "column heading must be an integer 0 .. 7; row 2" in message(entry)


def test_an_rgba_image_needs_drop_alpha(tmp_path):
    entry = make_recording(tmp_path, n=3)
    cv2.imwrite(str(tmp_path / "images" / "img_001.png"), np.zeros((24, 32, 4), np.uint8))
    with pytest.raises(RecordingError, match="img_001.png: has an alpha channel; set drop_alpha"):
        import_rows(entry)
    schema, batches = import_rows({**entry, "drop_alpha": True})
    assert sum(len(b) for b in batches) == 3


def test_a_missing_image_is_named_by_its_row_in_the_file_after_a_timestamp_sort(tmp_path):
    entry = make_recording(tmp_path, n=4, columns={"timestamp": [3.0, 2.0, 1.0, 0.0]})
    (tmp_path / "images" / "img_000.png").unlink()
    assert "row 1 ('img_000.png')" in message(entry)  # first in the file, last in the walk


def test_check_image_files_returns_the_common_size(tmp_path):
    make_recording(tmp_path, n=3, size=(20, 10))
    paths = sorted((tmp_path / "images").iterdir())
    assert check_image_files(paths, RecordingSpec("i", "p")) == (20, 10)
    assert check_image_files(paths, RecordingSpec("i", "p", resize_to=(8, 8))) == (8, 8)


@pytest.mark.parametrize("suffix", [".png", ".jpg"])
def test_bytes_after_the_end_marker_are_allowed(tmp_path, suffix):
    entry = make_recording(tmp_path, n=3, suffix=suffix)
    path = tmp_path / "images" / f"img_001{suffix}"
    path.write_bytes(path.read_bytes() + b"camera trailer")
    schema, batches = import_rows(entry)
    assert sum(len(b) for b in batches) == 3


def test_a_jpeg_with_fill_bytes_before_a_marker(tmp_path):
    entry = make_recording(tmp_path, n=2, suffix=".jpg")
    path = tmp_path / "images" / "img_000.jpg"
    data = path.read_bytes()
    path.write_bytes(data[:2] + b"\xff\xff" + data[2:])  # fill bytes are allowed before any marker
    assert cv2.imread(str(path)) is not None
    schema, batches = import_rows(entry)
    assert sum(len(b) for b in batches) == 2


@pytest.mark.parametrize(
    ("pixels", "suffix", "expected"),
    [
        (np.zeros((24, 32), np.uint8), ".png", "grey image; only RGB"),
        (np.zeros((24, 32), np.uint8), ".jpg", "grey image; only RGB"),
        (np.zeros((24, 32, 3), np.uint16), ".png", "16-bit pixels; only 8-bit"),
    ],
)
def test_grey_and_16_bit_images_are_refused_from_their_headers(tmp_path, pixels, suffix, expected):
    entry = make_recording(tmp_path, n=3, suffix=suffix)
    cv2.imwrite(str(tmp_path / "images" / f"img_001{suffix}"), pixels)
    text = message(entry)
    assert f"img_001{suffix}" in text and expected in text


def test_non_finite_timestamps_and_negative_stops(tmp_path):
    entry = make_recording(tmp_path / "a", n=3, columns={"timestamp": [0.0, np.nan, 2.0]})
    assert "column timestamp is not a finite number in row 2 " in message(entry)
    entry = make_recording(tmp_path / "b", n=3, columns={"stop": [0, -1, 1]})
    assert "column stop must be an integer >= 0; row 2 " in message(entry)
    entry = make_recording(tmp_path / "c", n=3, columns={"stop": [0, 0.5, 1]})
    assert "column stop must be an integer >= 0; row 2 " in message(entry)


def test_a_held_out_recording_is_all_held_out(tmp_path):
    entry = make_recording(tmp_path / "a", n=4)
    held = make_recording(tmp_path / "b", n=6)
    schema, batches = import_rows({**entry, "held_out": held}, walk="held_out")
    table = pa.Table.from_batches(batches, schema=schema).to_pandas()
    assert len(table) == 6 and set(table["split"]) == {"held_out"}
    bad = make_recording(tmp_path / "c", n=2, columns={"split": ["formation", "formation"]})
    assert "column split must be held_out" in message({**entry, "held_out": bad}, walk="held_out")
