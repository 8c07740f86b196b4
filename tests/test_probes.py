"""Probe sets: loading, sides, and the rendered probe Parquet."""

from __future__ import annotations

import itertools

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from vpce.io import read_metadata, write_parquet_batches
from vpce.steps.simulation import probe_observations
from vpce.world.arena import load_arena
from vpce.world.probes import ProbeSet, ProbeSetError, check_probes_fit, load_probe_set, probe_table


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
    document["sides"]["south"] = [[0.0, -0.9]]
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
        "robot": {"collision_radius": 0.25},
        "batch_size": 16,
    }
    tables = {}
    for arena in ("walls", "walls_wall1_removed"):
        path = tmp_path / f"{arena}.parquet"
        schema, batches = probe_observations(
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


@pytest.mark.parametrize("probe_set", ["wall1", "wall1_dense"])
@pytest.mark.parametrize("arena", ["open", "walls", "open_wall_added", "walls_wall1_removed"])
def test_shipped_probes_stand_where_the_robot_can(repo, probe_set, arena):
    probes = load_probe_set(repo / f"resources/probes/{probe_set}.yaml")
    check_probes_fit(probes, load_arena(repo / f"resources/arenas/{arena}.yaml"), 0.25)


def test_dense_set_separations_overlap_and_allow_exact_permutations(repo):
    probes = load_probe_set(repo / "resources/probes/wall1_dense.yaml")
    assert all(len(points) >= 6 for points in probes.sides.values())
    positions = [(side, np.array(p)) for side, points in probes.sides.items() for p in points]
    same = [np.linalg.norm(a - b) for (s, a), (t, b) in itertools.combinations(positions, 2) if s == t]
    opposite = [np.linalg.norm(a - b) for (s, a), (t, b) in itertools.combinations(positions, 2) if s != t]
    assert max(same) > min(opposite) + 0.3, "same- and opposite-side separations must overlap"


def test_probe_too_close_to_an_obstacle_is_named(repo):
    probes = load_probe_set(repo / "resources/probes/wall1.yaml")
    probes = ProbeSet(**{**probes.__dict__, "sides": {**probes.sides, "south": ((0.0, -1.55),)}})
    with pytest.raises(ProbeSetError) as info:
        check_probes_fit(probes, load_arena(repo / "resources/arenas/walls.yaml"), 0.25, "wall1.yaml")
    message = str(info.value)
    for fragment in ("wall1.yaml", "probe set 'wall1'", "side 'south'", "[0.0, -1.55]", "0.175 m", "'walls'", "0.25 m"):
        assert fragment in message, message


@pytest.mark.parametrize(
    "north, message",
    [
        ([[-0.5, -0.98], [-0.5, -0.98], [0.5, -0.98]], "repeats one of side 'north'"),
        ([[-0.5, -0.98], [0.0, -0.98], [0.5, float("nan")]], "is not finite"),
    ],
)
def test_repeated_or_non_finite_positions_are_refused(repo, tmp_path, north, message):
    """Identical positions make identical images, whose pairs the wall test would count."""
    document = yaml.safe_load((repo / "resources/probes/wall1.yaml").read_text())
    document["sides"]["north"] = [[float(v) for v in p] for p in north]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ProbeSetError, match=message):
        load_probe_set(path)


def test_malformed_probe_yaml_is_named(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: broken\nsides: [north: [0, 1]\n")
    with pytest.raises(ProbeSetError, match=r"broken.yaml: not valid YAML"):
        load_probe_set(path)


def test_probes_facing_wall1_at_close_range_see_only_the_wall(repo):
    """What the README says of the probe sets: a probe in the row nearest wall1 (0.37 m
    from it in the paper's set, 0.35 m in the 8-a-side set) that faces the wall sees
    nothing but the wall, so that row's positions render one image at that heading (north
    at heading 6, south at heading 2), in both arenas that hold the wall; those same-side
    pairs have similarity 1 whatever the cells. Facing away, the positions see the arena
    and differ."""
    from vpce.world.simulation import CameraSpec, LidarSpec, Simulator

    for probe_set in ("wall1", "wall1_dense"):
        probes = load_probe_set(repo / f"resources/probes/{probe_set}.yaml")
        table = probe_table(probes)
        wall_y = probes.wall_start[1]  # wall1 runs along x
        nearest = (table["y"] - wall_y).abs().groupby(table["side"]).transform(lambda d: d == d.min())
        table = table[nearest]
        for arena_name in ("walls", "open_wall_added"):
            arena = load_arena(repo / f"resources/arenas/{arena_name}.yaml")
            with Simulator(arena, CameraSpec(), LidarSpec()) as simulator:  # 224 px, as the README counts

                def images(side, heading, table=table, simulator=simulator):
                    rows = table[(table["side"] == side) & (table["heading"] == heading)]
                    return [simulator.render(row.x, row.y, row.theta)[0] for row in rows.itertuples()]

                for side, facing, away in (("north", 6, 2), ("south", 2, 6)):
                    first, *others = images(side, facing)
                    assert len(others) >= 2, (probe_set, side)
                    assert all(np.array_equal(first, other) for other in others), (probe_set, arena_name, side)
                    first, *others = images(side, away)
                    assert not any(np.array_equal(first, other) for other in others), (probe_set, arena_name, side)
