"""Free configuration space: connectivity checked before any job, gaps named, coverage measured."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml

from vpce.config_checks import ConfigError, check_config
from vpce.steps.simulation import exploration_spec, lidar_spec
from vpce.world.arena import arena_from_dict, load_arena
from vpce.world.exploration import explore_arena
from vpce.world.free_space import DisconnectedArenaError, check_connected, coverage, free_space, start_position
from vpce.world.simulation import CameraSpec, Simulator

SHIPPED = ["open", "walls", "open_wall_added", "walls_wall1_removed"]
# Reached share at the defaults on every seed of config/replicates.yaml (issue: >= 95 % in
# the open arenas, >= 85 % in the walled ones).
COVERAGE_TARGETS = {"open": 0.95, "open_wall_added": 0.95, "walls": 0.85, "walls_wall1_removed": 0.85}


def _document(repo, name="open"):
    return yaml.safe_load((repo / f"resources/arenas/{name}.yaml").read_text())


BEARING = math.radians(22.5)  # towards the middle of a perimeter face, away from the landmarks in the corners
APOTHEM = 2.61 * math.cos(BEARING)


def _split_document(repo, half_length, offset=0.0):
    """The open arena with a wall through the centre (shifted by `offset` along its normal)
    towards the middles of two opposite perimeter faces, reaching `half_length` each way."""
    document = _document(repo)
    document["name"] = "split"
    u = np.array([math.cos(BEARING), math.sin(BEARING)])
    shift = offset * np.array([-u[1], u[0]])
    ends = [(shift + sign * half_length * u).round(6).tolist() for sign in (-1, 1)]
    document["walls"] = [{"name": "across", "start": ends[0], "end": ends[1], "height": 0.5, "thickness": 0.05}]
    return document


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_arenas_are_one_connected_space(repo, name):
    space = check_connected(load_arena(repo / f"resources/arenas/{name}.yaml"), 0.25)
    assert len(space.places()) == 1
    assert space.places()[0].area_m2 == pytest.approx(space.area_m2, rel=0.01)


def test_the_authors_geometry_is_disconnected(repo):
    """Landmarks near the wall midpoints at 2.0 m and walls at +-1.25 m (authors' code) close four pockets."""
    document = _document(repo, "walls")
    for lm, bearing in zip(document["landmarks"], 22.5 + 45 * np.arange(8)):
        lm["position"] = [2.0 * math.cos(math.radians(bearing)), 2.0 * math.sin(math.radians(bearing))]
    for wall in document["walls"][:4]:
        wall["start"] = [v * 1.25 / 1.35 if abs(v) == 1.35 else v for v in wall["start"]]
        wall["end"] = [v * 1.25 / 1.35 if abs(v) == 1.35 else v for v in wall["end"]]
    space = free_space(arena_from_dict(document), 0.25)
    assert len(space.places()) == 5
    assert [round(c.area_m2, 1) for c in space.places()[1:]] == [0.5] * 4
    assert all(0.34 < gap.width_m < 0.40 for gap in space.gaps())


def test_a_wall_straight_across_fails_naming_parts_and_gap(repo):
    # Each end of the wall faces the middle of a perimeter face: the gap is the apothem minus
    # the perimeter's half-thickness minus the half-length, 2.405 - 1.95 = 0.455 m < 0.50 m.
    arena = arena_from_dict(_split_document(repo, 1.95))
    with pytest.raises(DisconnectedArenaError) as info:
        check_connected(arena, 0.25, source="split.yaml")
    message = str(info.value)
    for fragment in ("split.yaml", "falls into 2 parts", "m2", "gap 0.4", "allow_disconnected"):
        assert fragment in message, message
    (gap,) = free_space(arena, 0.25).gaps()
    expected = APOTHEM - 0.006 - 1.95
    assert gap.width_m == pytest.approx(expected, abs=0.03)
    middle = (1.95 + expected / 2) * np.array([math.cos(BEARING), math.sin(BEARING)])
    assert min(np.linalg.norm(np.array(gap.at) - middle), np.linalg.norm(np.array(gap.at) + middle)) < 0.05, gap.at


def test_a_shorter_wall_leaves_the_space_connected(repo):
    check_connected(arena_from_dict(_split_document(repo, 1.85)), 0.25)  # a 0.555 m gap


def test_allow_disconnected_accepts_and_starts_in_the_largest_part(repo):
    document = _split_document(repo, 1.95, offset=-0.6)  # the part on the wall's left is larger
    with pytest.raises(DisconnectedArenaError):
        check_connected(arena_from_dict(document), 0.25)
    document["allow_disconnected"] = True
    arena = arena_from_dict(document)
    space = check_connected(arena, 0.25)
    normal = np.array([-math.sin(BEARING), math.cos(BEARING)])
    for seed in range(20):
        x, y = start_position(arena, space, np.random.default_rng(seed))
        assert np.array([x, y]) @ normal > -0.6 and space.label_at(x, y) == 1


def test_start_from_the_arena_file_is_used_and_checked(repo):
    document = _document(repo)
    document["start"] = [0.3, -0.2]
    arena = arena_from_dict(document)
    assert start_position(arena, free_space(arena, 0.25), np.random.default_rng(0)) == (0.3, -0.2)
    document["start"] = [0.0, -2.0]  # 0.17 m from purple's surface
    arena = arena_from_dict(document)
    with pytest.raises(DisconnectedArenaError, match=r"start \[0.0, -2.0\] has clearance 0.170 m"):
        start_position(arena, free_space(arena, 0.25), np.random.default_rng(0))


def test_check_config_stops_a_split_arena_before_any_job(repo, tmp_path, smoke_config):
    arena_dir = tmp_path / "arenas"
    arena_dir.mkdir()
    for name in SHIPPED:
        (arena_dir / f"{name}.yaml").write_text((repo / f"resources/arenas/{name}.yaml").read_text())
    document = _split_document(repo, 1.95)
    document["name"] = "walls"
    (arena_dir / "walls.yaml").write_text(yaml.safe_dump(document))
    config = copy.deepcopy(smoke_config) | {"arena_dir": str(arena_dir), "probe_dir": str(repo / "resources/probes")}
    config["report"]["published"] = str(repo / config["report"]["published"])
    with pytest.raises(ConfigError, match=r"arenas: arena 'walls': .*falls into 2 parts"):
        check_config(config)


def test_coverage_known_answers(repo):
    space = free_space(load_arena(repo / "resources/arenas/open.yaml"), 0.25)
    assert coverage(space, np.zeros((0, 2)), 0.3) == 0.0
    assert coverage(space, space.cell_centres(space.free), 0.3) == 1.0
    one = coverage(space, np.array([[0.0, 0.0]]), 0.3)
    assert one == pytest.approx(math.pi * 0.3**2 / space.area_m2, rel=0.05)


@pytest.fixture(scope="module")
def default_config(repo):
    config = yaml.safe_load((repo / "config/config.yaml").read_text())
    config["seeds"] = yaml.safe_load((repo / "config/replicates.yaml").read_text())["seeds"]
    return config


@pytest.mark.parametrize("name", SHIPPED)
def test_algorithm_1_covers_every_arena_at_the_defaults(repo, default_config, name):
    """Traversability, LiDAR only (no rendering): every replicate seed reaches the target share."""
    arena = load_arena(repo / f"resources/arenas/{name}.yaml")
    spec = exploration_spec(default_config)
    with Simulator(arena, CameraSpec(width=8, height=8), lidar_spec(default_config)) as simulator:
        shares = {
            seed: explore_arena(arena, simulator.scan, spec, seed)[2]["reached_share"]
            for seed in default_config["seeds"]
        }
    assert min(shares.values()) >= COVERAGE_TARGETS[name], shares


def test_the_held_out_walk_is_another_walk_of_the_same_seed(repo, smoke_config):
    """Its own stream: another start and other stops, the same for the same seed; the
    fitted walk is unchanged by its existence."""
    arena = load_arena(repo / "resources/arenas/open.yaml")
    spec = exploration_spec(smoke_config)
    with Simulator(arena, CameraSpec(width=16, height=16), lidar_spec(smoke_config)) as simulator:
        _, fitted, _ = explore_arena(arena, simulator.scan, spec, 7)
        _, held_out, _ = explore_arena(arena, simulator.scan, spec, 7, walk="held_out")
        _, again, _ = explore_arena(arena, simulator.scan, spec, 7, walk="held_out")
        _, fitted_again, _ = explore_arena(arena, simulator.scan, spec, 7, walk="fitted")
    assert fitted.start != held_out.start
    np.testing.assert_array_equal(held_out.stops, again.stops)
    np.testing.assert_array_equal(fitted.stops, fitted_again.stops)
    with pytest.raises(ValueError, match="walk"):
        explore_arena(arena, simulator.scan, spec, 7, walk="third")
