"""Arenas as data: the shipped arenas load, and bad arena files are rejected naming the item."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from vpce.world.arena import ArenaError, arena_from_dict, load_arena

SHIPPED = ["open", "walls", "open_wall_added", "walls_wall1_removed"]


@pytest.fixture
def walls_doc(repo):
    return yaml.safe_load((repo / "resources/arenas/walls.yaml").read_text())


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_arenas_load(repo, name):
    arena = load_arena(repo / f"resources/arenas/{name}.yaml")
    assert arena.name == name
    assert len(arena.landmarks) == 8
    assert len({lm.rgba for lm in arena.landmarks}) == 8, "landmark colours must be unique"
    assert arena.perimeter.sides == 8
    assert len(arena.sha256) == 64


def test_shipped_wall_sets_differ_as_the_paper_says(repo):
    walls = {n: {w.name for w in load_arena(repo / f"resources/arenas/{n}.yaml").walls} for n in SHIPPED}
    assert walls["open"] == set()
    assert walls["open_wall_added"] == {"wall1"}
    assert walls["walls_wall1_removed"] == walls["walls"] - {"wall1"}
    assert len(walls["walls"]) == 6


def test_perimeter_first_vertex_on_positive_x(repo):
    vertices = load_arena(repo / "resources/arenas/open.yaml").perimeter.vertices()
    assert vertices[0] == pytest.approx([2.61, 0.0])


def test_clearance_and_crossing(repo):
    arena = load_arena(repo / "resources/arenas/walls.yaml")
    # wall1 runs along y = -1.35 with thickness 0.05: its face is 0.325 m from (0, -1.0).
    assert arena.clearance(0.0, -1.0) == pytest.approx(0.325)
    assert arena.clearance(5.0, 0.0) < 0, "outside the perimeter counts as inside an obstacle"
    assert arena.move_crosses_wall((0.0, -1.2), (0.0, -1.5))
    assert not arena.move_crosses_wall((0.0, -0.9), (0.0, -1.2))


def test_vectorised_clearance_matches_the_geometry(repo):
    """Against a brute-force reference: distance to sampled points of every obstacle's outline."""
    arena = load_arena(repo / "resources/arenas/walls.yaml")
    rng = np.random.default_rng(0)
    points = rng.uniform(-2.3, 2.3, size=(300, 2))
    outline = []
    for wall in arena.all_walls():
        u = np.array([np.cos(wall.yaw), np.sin(wall.yaw)])
        v = np.array([-u[1], u[0]])
        s, t = np.meshgrid(np.linspace(-0.5, 0.5, 2000), [-0.5, 0.5])
        sides = wall.length * s.ravel()[:, None] * u + wall.thickness * t.ravel()[:, None] * v
        t, s = np.meshgrid(np.linspace(-0.5, 0.5, 100), [-0.5, 0.5])
        ends = wall.length * s.ravel()[:, None] * u + wall.thickness * t.ravel()[:, None] * v
        outline.append(np.array(wall.midpoint) + np.vstack([sides, ends]))
    for lm in arena.landmarks:
        angle = np.linspace(0, 2 * np.pi, 2000)
        outline.append(np.array(lm.position) + lm.radius * np.column_stack([np.cos(angle), np.sin(angle)]))
    outline = np.vstack(outline)
    inside = np.array([arena.contains(*p) for p in points])
    free = inside & (arena.clearance_at(points) > 0)
    nearest = np.min(np.linalg.norm(points[free, None, :] - outline[None], axis=2), axis=1)
    np.testing.assert_allclose(arena.clearance_at(points[free]), nearest, atol=2e-3)
    np.testing.assert_allclose(arena.clearance_at(points), [arena.clearance(*p) for p in points], atol=1e-12)


def _expect_error(document, *fragments):
    with pytest.raises(ArenaError) as info:
        arena_from_dict(document, source="bad.yaml")
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_landmark_outside_perimeter(walls_doc):
    walls_doc["landmarks"][0]["position"] = [3.0, 0.0]
    _expect_error(walls_doc, "bad.yaml", "landmark 'red'", "perimeter")


def test_landmark_poking_through_perimeter(walls_doc):
    walls_doc["landmarks"][0]["position"] = [2.45, 0.0]  # centre inside, radius crosses the wall
    _expect_error(walls_doc, "landmark 'red'", "perimeter")


def test_wall_outside_perimeter(walls_doc):
    walls_doc["walls"][0]["end"] = [-3.0, -1.25]
    _expect_error(walls_doc, "wall 'wall1'", "outside the perimeter")


def test_landmark_intersecting_wall(walls_doc):
    walls_doc["landmarks"][0]["position"] = [0.0, -1.35]
    _expect_error(walls_doc, "landmark 'red'", "intersects wall 'wall1'")


def test_duplicate_names(walls_doc):
    walls_doc["landmarks"][1]["name"] = "red"
    _expect_error(walls_doc, "duplicate", "red")


def test_unknown_key_is_named(walls_doc):
    walls_doc["landmarks"][2]["colour"] = [1, 0, 0, 1]
    _expect_error(walls_doc, "landmarks[2] (blue)", "colour")


def test_unknown_top_level_key(walls_doc):
    bad = copy.deepcopy(walls_doc)
    bad["ceiling"] = True
    _expect_error(bad, "ceiling")


def test_bad_value_is_named(walls_doc):
    walls_doc["walls"][3]["thickness"] = -0.1
    _expect_error(walls_doc, "walls[3] (wall4).thickness")


def test_missing_file(tmp_path):
    with pytest.raises(ArenaError, match="does not exist"):
        load_arena(tmp_path / "nope.yaml")


def test_invalid_yaml(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(ArenaError, match="broken.yaml"):
        load_arena(path)


def test_zero_length_wall(walls_doc):
    walls_doc["walls"][0]["end"] = list(walls_doc["walls"][0]["start"])
    with pytest.raises(ArenaError, match=r"wall '.*' has length 0"):
        arena_from_dict(walls_doc)


def test_overlapping_landmarks(walls_doc):
    x, y = walls_doc["landmarks"][0]["position"]
    walls_doc["landmarks"][1]["position"] = [0.95 * x, 0.95 * y + 0.05]  # 0.13 m away, radii 0.2 each
    with pytest.raises(ArenaError, match="overlap"):
        arena_from_dict(walls_doc)


@pytest.mark.parametrize("name", SHIPPED)
def test_the_arena_figures_wall_labels_do_not_overlap(repo, name):
    """Each wall's name is drawn just past its end: crossing walls (the walled arena's
    diagonals) share a midpoint, where labels at the middle overlapped."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vpce.figures import arena_figure

    arena = load_arena(repo / f"resources/arenas/{name}.yaml")
    figure = arena_figure(arena)
    renderer = figure.canvas.get_renderer()
    labels = [text for text in figure.axes[0].texts if text.get_text() in {wall.name for wall in arena.walls}]
    assert len(labels) == len(arena.walls)
    boxes = [label.get_window_extent(renderer) for label in labels]
    overlapping = [
        (labels[i].get_text(), labels[j].get_text())
        for i in range(len(boxes))
        for j in range(i + 1, len(boxes))
        if boxes[i].overlaps(boxes[j])
    ]
    plt.close(figure)
    assert not overlapping, overlapping
