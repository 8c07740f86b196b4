"""Robustness to perturbations (issue 15, part 1): each perturbation's known answers, the
measures of a code under them, and the config checks."""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import REPO
from vpce.analysis.decoding import DecoderSpec
from vpce.analysis.robustness import ALPHA, breaking_strengths, chance_errors, pattern_change, robustness_row
from vpce.config_checks import ConfigError, check_config
from vpce.io import with_metadata, write_parquet_batches
from vpce.steps.robustness import perturbed_batches
from vpce.world.arena import load_arena
from vpce.world.observations import observation_schema, render_batches
from vpce.world.perturbations import (
    DEFAULT_LIGHT_ELEVATION_DEG,
    IMAGE,
    PERTURBATIONS,
    RENDER,
    perturb_image,
    render_setting,
)
from vpce.world.simulation import CameraSpec, LidarSpec, Lighting, Simulator

IMAGE_PERTURBATIONS = [name for name, (kind, _) in PERTURBATIONS.items() if kind == IMAGE]
RENDER_PERTURBATIONS = [name for name, (kind, _) in PERTURBATIONS.items() if kind == RENDER]


def scene(seed=0) -> np.ndarray:
    """A textured 48 x 64 image with every value away from the clip limits."""
    rng = np.random.default_rng(seed)
    return rng.integers(40, 215, size=(48, 64, 3)).astype(np.uint8)


@pytest.mark.parametrize("name", IMAGE_PERTURBATIONS)
def test_strength_zero_is_the_image_and_more_strength_changes_it_more(name):
    image = scene()
    assert np.array_equal(perturb_image(name, image, 0.0, np.random.default_rng(1)), image)
    strengths = {"blur": [0.5, 1.5, 4.0]}.get(name, [0.05, 0.2, 0.6])
    changes = [
        np.abs(perturb_image(name, image, s, np.random.default_rng(1)).astype(float) - image).mean() for s in strengths
    ]
    assert 0 < changes[0] < changes[1] < changes[2], changes


@pytest.mark.parametrize("name", IMAGE_PERTURBATIONS)
def test_a_perturbed_image_is_reproducible_from_its_stream(name):
    image = scene()
    first = perturb_image(name, image, 0.3, np.random.default_rng(5))
    assert np.array_equal(first, perturb_image(name, image, 0.3, np.random.default_rng(5)))
    assert first.dtype == np.uint8 and first.shape == image.shape


def test_brightness_adds_its_share_of_full_scale_and_clips():
    image = np.full((4, 4, 3), 100, np.uint8)
    assert (perturb_image("brightness", image, 0.2, None) == 151).all()
    assert (perturb_image("brightness", image, 1.0, None) == 255).all()


def test_contrast_one_leaves_the_mean_only():
    image = scene()
    flat = perturb_image("contrast", image, 1.0, None)
    assert flat.min() == flat.max() == round(image.mean())


def test_contrast_halves_every_pixels_distance_from_the_mean_at_one_half():
    image = scene()
    half = perturb_image("contrast", image, 0.5, None).astype(float)
    np.testing.assert_allclose(half - image.mean(), (image - image.mean()) / 2, atol=0.5 + 1e-9)


@pytest.mark.parametrize("sigma", [1.0, 2.0, 4.0])
def test_blur_is_a_gaussian_of_its_sd_in_pixels(sigma):
    from scipy import ndimage

    image = scene()
    blurred = perturb_image("blur", image, sigma, None).astype(float)
    expected = ndimage.gaussian_filter(image.astype(float), sigma=(sigma, sigma, 0), mode="reflect")
    np.testing.assert_allclose(blurred, np.rint(expected), atol=1)
    twice = ndimage.gaussian_filter(image.astype(float), sigma=(2 * sigma, 2 * sigma, 0), mode="reflect")
    assert np.abs(blurred - twice).max() > 1  # half the sd is another image


def test_occlusion_hides_its_share_of_the_image_in_grey():
    image = np.zeros((40, 40, 3), np.uint8)
    hidden = perturb_image("occlusion", image, 0.25, np.random.default_rng(0))
    grey = (hidden == 128).all(axis=2)
    assert grey.sum() == 20 * 20
    rows, cols = np.nonzero(grey)
    assert rows.max() - rows.min() == cols.max() - cols.min() == 19  # one square


def test_a_larger_occluder_covers_the_smaller_one_of_the_same_stream():
    image = np.zeros((48, 64, 3), np.uint8)
    hidden = [(perturb_image("occlusion", image, s, np.random.default_rng(3)) == 128).all(axis=2) for s in (0.1, 0.3)]
    assert hidden[0].sum() < hidden[1].sum() and not (hidden[0] & ~hidden[1]).any()


def test_gaussian_noise_has_its_sd():
    image = np.full((200, 200, 3), 128, np.uint8)
    noisy = perturb_image("gaussian_noise", image, 0.1, np.random.default_rng(0)).astype(float)
    assert noisy.std() == pytest.approx(25.5, rel=0.03)


def test_shot_noise_grows_with_the_signal_as_photon_noise_does():
    dark, bright = np.full((200, 200, 3), 40, np.uint8), np.full((200, 200, 3), 200, np.uint8)
    strength = 0.05  # 400 photons at full scale
    for image, level in ((dark, 40), (bright, 200)):
        noisy = perturb_image("shot_noise", image, strength, np.random.default_rng(0)).astype(float)
        expected_sd = math.sqrt(level / 255 * 400) * 255 / 400
        assert noisy.std() == pytest.approx(expected_sd, rel=0.05)


def test_an_image_perturbation_refuses_a_render_one_and_a_negative_strength():
    with pytest.raises(ValueError, match="needs the simulator"):
        perturb_image("position_jitter", scene(), 0.1, None)
    with pytest.raises(ValueError, match="strength must be >= 0"):
        perturb_image("blur", scene(), -1, None)
    with pytest.raises(ValueError, match="unknown perturbation 'fog'"):
        perturb_image("fog", scene(), 1, None)


@pytest.fixture(scope="module")
def arena():
    return load_arena(REPO / "resources/arenas/walls.yaml")


@pytest.fixture
def poses():
    return pd.DataFrame(
        {
            "x": [0.0, 0.5, -0.8, 1.2],
            "y": [0.0, -0.6, 0.9, 0.3],
            "theta": [0.0, math.pi / 2, math.pi, 7 * math.pi / 4],
            "heading": [0, 2, 4, 7],
        }
    )


@pytest.mark.parametrize("name", RENDER_PERTURBATIONS)
def test_render_strength_zero_is_the_world_as_it_was(name, arena, poses):
    setting = render_setting(name, 0, arena, poses, 0.25, np.random.default_rng(0))
    assert setting.arena == arena and setting.lighting == Lighting()
    pd.testing.assert_frame_equal(setting.poses, poses)


def test_light_direction_turns_about_the_vertical(arena, poses):
    turned = render_setting("light_direction", 90, arena, poses, 0.25, None).lighting.direction
    np.testing.assert_allclose(turned, (0.4, 0.3, 1.0), atol=1e-12)
    assert render_setting("light_colour", 1.0, arena, poses, 0.25, None).lighting.colour == (1.0, 0.5, 0.0)
    assert render_setting("light_colour", 0.5, arena, poses, 0.25, None).lighting.colour == (1.0, 0.75, 0.5)


def elevation_deg(direction):
    return math.degrees(math.atan2(direction[2], math.hypot(direction[0], direction[1])))


def test_shadows_lower_the_light_by_the_strength_and_cast_shadows(arena, poses):
    default = Lighting().direction
    lowered = render_setting("shadows", 20, arena, poses, 0.25, None).lighting
    assert lowered.shadows and not Lighting().shadows
    assert render_setting("light_elevation", 20, arena, poses, 0.25, None).lighting == replace(lowered, shadows=False)
    assert elevation_deg(lowered.direction) == pytest.approx(DEFAULT_LIGHT_ELEVATION_DEG - 20, abs=1e-9)
    assert DEFAULT_LIGHT_ELEVATION_DEG == pytest.approx(63.43, abs=0.01)
    assert math.atan2(lowered.direction[1], lowered.direction[0]) == pytest.approx(math.atan2(default[1], default[0]))
    assert np.linalg.norm(lowered.direction) == pytest.approx(np.linalg.norm(default))
    with pytest.raises(ValueError, match="at or below the horizon"):
        render_setting("shadows", 64, arena, poses, 0.25, None)


def test_bodies_cast_shadows_in_the_render(arena):
    """The same low light with and without the shadow map: a wall's shadow darkens the
    pixels it falls on and lightens none."""
    low = render_setting("shadows", 33.4, arena, pd.DataFrame(), 0.25, None).lighting
    camera = CameraSpec(width=96, height=96)
    images = []
    for lighting in (Lighting(direction=low.direction), low):
        with Simulator(arena, camera, LidarSpec(), lighting) as simulator:
            images.append(simulator.render(1.2, -0.3, 2.5)[0].astype(int))
    darker = (images[0] - images[1]).max(axis=2)
    assert (darker > 8).mean() > 0.02 and (darker >= -1).all()


def test_every_render_perturbation_at_strength_zero_renders_the_stored_images(tmp_path):
    """The render path of the robustness rules (arena file, camera and LiDAR from the
    params, the default light) at strength 0 gives back the walk's own PNG bytes: what a
    perturbation changes is the perturbation's doing, not an offset of re-rendering."""
    arena_file = REPO / "resources/arenas/walls.yaml"
    params = {
        "seed": 1,
        "stream_name": "walls",
        "split": "evaluation",
        "n_poses": 4,
        "strengths": [0.0],
        "camera": {"width": 48, "height": 48, "hfov_deg": 45.0, "mount_height": 0.15, "near": 0.02, "far": 15.0},
        "lidar": {"beams": 360, "min_range": 0.05, "max_range": 12.0, "mount_height": 0.2},
        "robot": {"collision_radius": 0.25},
    }
    walk = pd.DataFrame(
        {
            "obs_id": np.arange(6),
            "stop": np.arange(6),
            "x": [0.0, 0.5, -0.8, 1.2, -1.0, 0.4],
            "y": [0.0, -0.6, 0.9, 0.3, 0.8, 1.1],
            "theta": np.arange(6) * math.pi / 4,
            "heading": np.arange(6),
            "split": "evaluation",
        }
    )
    walk_file = tmp_path / "walk.parquet"
    schema = with_metadata(observation_schema(), {"kind": "observations", "camera": params["camera"]})
    with Simulator(load_arena(arena_file), CameraSpec(**params["camera"]), LidarSpec(**params["lidar"])) as simulator:
        write_parquet_batches(walk_file, schema, render_batches(simulator, walk, schema))
    stored = pd.read_parquet(walk_file).set_index("obs_id")["rgb_png"]
    for name in RENDER_PERTURBATIONS:
        _, batches = perturbed_batches(walk_file, arena_file, name, params)
        rendered = pd.concat([batch.to_pandas() for batch in batches], ignore_index=True)
        assert len(rendered) == 4 and (rendered["strength"] == 0).all()
        assert rendered["rgb_png"].tolist() == stored.loc[rendered["source_obs_id"]].tolist(), name


def test_landmarks_are_removed_or_recoloured_by_count(arena, poses):
    removed = render_setting("landmark_removed", 2, arena, poses, 0.25, np.random.default_rng(0)).arena
    assert len(removed.landmarks) == len(arena.landmarks) - 2
    recoloured = render_setting("landmark_recoloured", 3, arena, poses, 0.25, np.random.default_rng(0)).arena
    changed = [a for a, b in zip(arena.landmarks, recoloured.landmarks, strict=True) if a != b]
    assert len(changed) == 3 and all(
        b.rgba == arena.perimeter.rgba for b in recoloured.landmarks if b not in arena.landmarks
    )
    with pytest.raises(ValueError, match="whole number of landmarks"):
        render_setting("landmark_removed", 1.5, arena, poses, 0.25, None)


def test_position_jitter_keeps_the_robot_clear_of_everything(arena):
    rng = np.random.default_rng(0)
    many = pd.DataFrame({"x": rng.uniform(-1, 1, 300), "y": rng.uniform(-1, 1, 300), "theta": 0.0, "heading": 0})
    many = many[arena.clearance_at(many[["x", "y"]].to_numpy()) >= 0.25].reset_index(drop=True)
    jittered = render_setting("position_jitter", 0.5, arena, many, 0.25, np.random.default_rng(1)).poses
    moved = np.hypot(jittered["x"] - many["x"], jittered["y"] - many["y"])
    assert (arena.clearance_at(jittered[["x", "y"]].to_numpy()) >= 0.25).all()
    assert moved.median() > 0.2  # most poses really moved


def test_position_jitter_is_its_sd_times_the_streams_normal_draws():
    arena = load_arena(REPO / "resources/arenas/open.yaml")
    centre = pd.DataFrame({"x": np.zeros(2000), "y": np.zeros(2000), "theta": 0.0, "heading": 0})
    assert arena.clearance_at(np.zeros((1, 2)))[0] > 1.0  # 0.05 m errors are never blocked there
    jittered = render_setting("position_jitter", 0.05, arena, centre, 0.25, np.random.default_rng(7)).poses
    draws = np.random.default_rng(7).normal(size=(2000, 2))
    np.testing.assert_allclose(jittered[["x", "y"]].to_numpy(), 0.05 * draws, rtol=1e-12, atol=1e-15)
    assert np.std(jittered[["x", "y"]].to_numpy()) == pytest.approx(0.05, rel=0.05)


def test_heading_jitter_is_its_sd_in_degrees_times_the_streams_draws(arena, poses):
    jittered = render_setting("heading_jitter", 10, arena, poses, 0.25, np.random.default_rng(4)).poses
    turn = np.radians(10 * np.random.default_rng(4).normal(size=len(poses)))
    np.testing.assert_allclose(jittered["theta"], np.mod(poses["theta"] + turn, 2 * math.pi), rtol=1e-12)


def test_heading_jitter_moves_theta_and_names_its_nearest_heading(arena, poses):
    jittered = render_setting("heading_jitter", 30, arena, poses, 0.25, np.random.default_rng(2)).poses
    assert not np.allclose(jittered["theta"], poses["theta"])
    nearest = np.rint(jittered["theta"] / (math.pi / 4)).astype(int) % 8
    assert (jittered["heading"] == nearest).all()


def test_an_unperturbed_code_keeps_every_pattern_and_best_cell():
    patterns = np.random.default_rng(0).random((30, 6))
    same = {"n_pv_poses": 30, "pv_correlation": pytest.approx(1.0), "same_best_cell": 1.0}
    assert pattern_change(patterns, patterns) == same
    shuffled = patterns[::-1]
    changed = pattern_change(patterns, shuffled)
    assert changed["pv_correlation"] < 0.5
    assert changed["same_best_cell"] == np.mean(patterns.argmax(axis=1) == shuffled.argmax(axis=1)) < 1
    # A pattern scaled and shifted is the same pattern to a correlation.
    assert pattern_change(patterns, 2 * patterns + 1)["pv_correlation"] == pytest.approx(1.0)
    flat = patterns.copy()
    flat[:4] = 0.5  # no correlation of a flat pattern: left out of the mean, counted out
    assert pattern_change(patterns, flat)["n_pv_poses"] == 26


def place_code(xy, centres, width=0.5):
    return np.exp(-((xy[:, None, :] - centres[None]) ** 2).sum(axis=2) / (2 * width**2))


def place_code_world(rng):
    """40 Gaussian place cells over a 4 m square: a database of 400 poses, 60 queries, one
    heading, and the chance errors of the queries against it."""
    centres = rng.uniform(-2, 2, size=(40, 2))
    database_xy, query_xy = rng.uniform(-2, 2, size=(400, 2)), rng.uniform(-2, 2, size=(60, 2))
    database, queries = place_code(database_xy, centres), place_code(query_xy, centres)
    heading, query_heading = np.zeros(400, int), np.zeros(60, int)
    spec = DecoderSpec(n_neighbors=3)
    chance = chance_errors(database, database_xy, heading, queries, query_xy, query_heading, spec, 19, 1)
    return queries, database, database_xy, heading, query_xy, query_heading, spec, chance


def test_a_place_code_localises_better_than_chance_and_noise_breaks_it():
    rng = np.random.default_rng(0)
    queries, database, database_xy, heading, query_xy, query_heading, spec, chance = place_code_world(rng)
    clean = robustness_row(queries, queries, database, database_xy, heading, query_xy, query_heading, spec, chance)
    assert clean["better_than_chance"] and clean["chance_p"] == pytest.approx(1 / 20)
    assert clean["median_error_m"] < 0.2 * clean["chance_median_error_m"]
    noise = rng.random(queries.shape)  # patterns of nothing
    broken = robustness_row(queries, noise, database, database_xy, heading, query_xy, query_heading, spec, chance)
    assert not broken["better_than_chance"] and broken["pv_correlation"] < 0.5
    assert 1 / 20 <= broken["chance_p"] <= 1 and ALPHA == 0.05


def test_a_planted_break_is_found_from_the_measures_of_each_strength():
    """Noise added to a place code, small then overwhelming: the claim names the strength
    at which the code stops localising, from robustness_row's own verdicts."""
    rng = np.random.default_rng(1)
    queries, database, database_xy, heading, query_xy, query_heading, spec, chance = place_code_world(rng)
    noise = rng.normal(size=queries.shape)
    rows = []
    for strength in (0.0, 0.01, 20.0):
        perturbed = queries + strength * noise
        row = robustness_row(queries, perturbed, database, database_xy, heading, query_xy, query_heading, spec, chance)
        rows.append({"arena": "open", "method": "cnn", "k": 40, "perturbation": "noise", "strength": strength, **row})
    table = pd.DataFrame(rows)
    assert table.loc[0, "pv_correlation"] == pytest.approx(1.0) and table.loc[0, "same_best_cell"] == 1.0
    claim = breaking_strengths(table, ["arena", "method", "k"]).iloc[0]
    assert claim["localises_up_to"] == 0.01 and claim["breaks_at"] == 20.0


def test_the_breaking_strength_is_the_first_that_fails():
    table = pd.DataFrame(
        {
            "arena": "open",
            "method": "cnn",
            "k": 5,
            "perturbation": ["blur"] * 4 + ["brightness"] * 2 + ["contrast"] * 2,
            "strength": [0, 1, 2, 3, 0, 0.5, 0, 0.5],
            "better_than_chance": [True, True, False, True, True, True, False, False],
        }
    )
    rows = breaking_strengths(table, ["arena", "method", "k"]).set_index("perturbation")
    assert rows.loc["blur", "breaks_at"] == 2 and rows.loc["blur", "localises_up_to"] == 1
    assert "up to strength 1, not at 2" in rows.loc["blur", "claim"]
    assert np.isnan(rows.loc["brightness", "breaks_at"]) and rows.loc["brightness", "localises_up_to"] == 0.5
    assert rows.loc["contrast", "claim"] == "contrast: no better than chance even unperturbed"


@pytest.fixture
def config(monkeypatch):
    monkeypatch.chdir(REPO)
    return copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))


def with_robustness(config, **perturbations):
    config["robustness"] = {"n_poses": 50, "n_shuffles": 19, "figure_k": 100, "perturbations": perturbations}
    return config


def test_the_schema_names_every_perturbation():
    schema = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
    assert set(schema["properties"]["robustness"]["properties"]["perturbations"]["properties"]) == set(PERTURBATIONS)


@pytest.mark.parametrize(
    ("perturbations", "message"),
    [
        ({"blur": [2.0, 1.0]}, r"robustness.perturbations.blur: strengths \[2.0, 1.0\] must increase"),
        ({"occlusion": [0.5, 1.5]}, r"robustness.perturbations.occlusion: 1.5 is a share, at most 1"),
        ({"shadows": [30, 70]}, r"robustness.perturbations.shadows: 70 deg lowers the light to or below the horizon"),
        ({"light_elevation": [64]}, r"robustness.perturbations.light_elevation: 64 deg lowers the light to or below"),
        ({"landmark_removed": [1, 9]}, r"landmark_removed: \[9\] are not whole numbers of landmarks up to the 8"),
    ],
)
def test_bad_robustness_settings_are_refused_naming_the_key(config, perturbations, message):
    with pytest.raises(ConfigError, match=message):
        check_config(with_robustness(config, **perturbations))


def test_the_robustness_figure_needs_a_fitted_k(config):
    config = with_robustness(config, blur=[1.0])
    config["robustness"]["figure_k"] = 7
    with pytest.raises(ConfigError, match=r"robustness.figure_k: k = 7 is not in cells.k"):
        check_config(config)
