"""Probe sets: loading, sides, and the rendered probe Parquet."""

from __future__ import annotations

import pyarrow.parquet as pq
import pytest
import yaml

from vpce.io import read_metadata, write_parquet_batches
from vpce.pipeline import render_probe_observations
from vpce.probes import ProbeSetError, load_probe_set, probe_table


def test_shipped_probe_set(repo):
    probe_set = load_probe_set(repo / "resources/probes/wall1.yaml")
    table = probe_table(probe_set)
    assert list(table.columns) == ["obs_id", "stop", "x", "y", "theta", "heading", "split", "side"]
    assert len(table) == 8 * sum(len(p) for p in probe_set.sides.values())
    assert set(table["side"]) == {"north", "south"}
    assert (table.groupby("stop")["heading"].nunique() == 8).all()
    assert (table["split"] == "probe").all()


def test_sides_must_be_on_opposite_sides(repo, tmp_path):
    document = yaml.safe_load((repo / "resources/probes/wall1.yaml").read_text())
    document["sides"]["south"] = [[0.0, -0.8]]
    path = tmp_path / "same.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ProbeSetError, match="same side"):
        load_probe_set(path)


def test_unknown_key(repo, tmp_path):
    document = yaml.safe_load((repo / "resources/probes/wall1.yaml").read_text())
    document["headings"] = 4
    path = tmp_path / "extra.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ProbeSetError, match="headings"):
        load_probe_set(path)


def test_rendered_probes_at_the_same_positions_before_and_after(repo, tmp_path):
    params = {
        "camera": {"width": 32, "height": 32, "hfov_deg": 45.0, "mount_height": 0.15, "near": 0.02, "far": 15.0},
        "lidar": {"beams": 360, "min_range": 0.05, "max_range": 12.0, "mount_height": 0.2},
        "batch_size": 16,
    }
    tables = {}
    for arena in ("walls", "walls_wall1_removed"):
        path = tmp_path / f"{arena}.parquet"
        schema, batches = render_probe_observations(
            str(repo / f"resources/arenas/{arena}.yaml"), str(repo / "resources/probes/wall1.yaml"), params
        )
        write_parquet_batches(path, schema, batches)
        tables[arena] = pq.read_table(path).to_pandas()
        assert read_metadata(path)["probe_set"] == "wall1"
    before, after = tables["walls"], tables["walls_wall1_removed"]
    assert before[["x", "y", "theta", "side"]].equals(after[["x", "y", "theta", "side"]])
    # Looking south from the north side, wall1 is in view before and gone after.
    looking_south = (before["side"] == "north") & (before["heading"] == 6)
    assert (before.loc[looking_south, "rgb_png"].values != after.loc[looking_south, "rgb_png"].values).all()
