"""The arena-scale study: scaled arenas keep the template's design, the k-needed
interpolation and the power law have known answers, and bad settings are refused by key."""

from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats

from conftest import REPO
from vpce.analysis.scale import (
    k_needed,
    k_needed_table,
    power_law,
    relation_across_seeds,
    relation_statement,
    relation_table,
    size_table,
)
from vpce.config import scaled_arena_name, scaled_arenas, source_arena_file
from vpce.config_checks import ConfigError, check_config, scale_sizes
from vpce.world.arena import load_arena
from vpce.world.free_space import check_connected, free_space
from vpce.world.scaling import arena_width_m, scaled_arena, scaled_arena_document, scaled_iterations

RADIUS = 0.25


def template(name="open") -> dict:
    return yaml.safe_load((REPO / f"resources/arenas/{name}.yaml").read_text())


def test_names_say_the_size_in_centimetres():
    assert scaled_arena_name("open", 4.0) == "open_r400"
    assert scaled_arena_name("walls", 2.61) == "walls_r261"
    config = {"scale": {"template": "open", "circumradii": [2.61, 6.0]}, "datasets": {}, "arena_dir": "x"}
    assert scaled_arenas(config) == {"open_r261": 2.61, "open_r600": 6.0}
    assert source_arena_file(config, "open_r600") == "results/arenas/open_r600.yaml"
    assert source_arena_file(config, "open") == "x/open.yaml"


@pytest.mark.parametrize("name", ["open", "walls"])
def test_the_template_size_is_the_template(name):
    doc = template(name)
    same = scaled_arena_document(doc, doc["perimeter"]["circumradius"], name, 2 * RADIUS)
    assert same["walls"] == doc["walls"] and same["perimeter"] == doc["perimeter"]
    for new, old in zip(same["landmarks"], doc["landmarks"], strict=True):
        assert new["position"] == pytest.approx(old["position"], abs=1e-6)


@pytest.mark.parametrize("name", ["open", "walls"])
def test_the_plan_scales_and_what_the_robot_meets_keeps_its_size(name):
    doc = template(name)
    arena = scaled_arena(doc, 6.0, "big", 2 * RADIUS)
    original = load_arena(REPO / f"resources/arenas/{name}.yaml")
    factor = 6.0 / original.perimeter.circumradius
    assert arena.perimeter.circumradius == 6.0 and arena.perimeter.height == original.perimeter.height
    for new, old in zip(arena.walls, original.walls, strict=True):
        assert new.start == pytest.approx(np.multiply(old.start, factor), abs=1e-5)
        assert new.length == pytest.approx(old.length * factor, abs=1e-5)
        assert (new.height, new.thickness) == (old.height, old.thickness)
    for new, old in zip(arena.landmarks, original.landmarks, strict=True):
        assert (new.radius, new.height, new.rgba) == (old.radius, old.height, old.rgba)
        # Against the perimeter in the template, against it still: the gap behind it is kept,
        # on the same bearing.
        assert edge_gap(arena, new) == pytest.approx(edge_gap(original, old), abs=1e-5)
        assert math.atan2(*new.position[::-1]) == pytest.approx(math.atan2(*old.position[::-1]), abs=1e-6)
    assert arena_width_m(arena) == pytest.approx(arena_width_m(original) * factor)
    check_connected(arena, RADIUS)  # no pocket opened behind a landmark


def edge_gap(arena, landmark) -> float:
    apothem = arena.perimeter.circumradius * math.cos(math.pi / arena.perimeter.sides)
    return (
        apothem
        - max(
            landmark.position[0] * math.cos(a) + landmark.position[1] * math.sin(a)
            for a in 2 * math.pi * (np.arange(arena.perimeter.sides) + 0.5) / arena.perimeter.sides
        )
        - landmark.radius
    )


def test_a_landmark_away_from_the_perimeter_moves_with_the_plan():
    doc = template()
    doc["landmarks"] = [{**doc["landmarks"][0], "position": [1.0, 0.0]}]
    moved = scaled_arena_document(doc, 5.22, "x", 2 * RADIUS)["landmarks"][0]["position"]
    assert moved == pytest.approx([2.0, 0.0])


def test_iterations_keep_the_stops_per_free_square_metre():
    original = load_arena(REPO / "resources/arenas/open.yaml")
    big = scaled_arena(template(), 4.0, "big", 2 * RADIUS)
    template_area, big_area = free_space(original, RADIUS).area_m2, free_space(big, RADIUS).area_m2
    ratio = big_area / template_area
    assert ratio > (4.0 / 2.61) ** 2  # the robot's fixed size takes a smaller share of a larger arena
    assert scaled_iterations(1000, template_area, big_area) == round(1000 * ratio)
    assert scaled_iterations(1000, template_area, template_area) == 1000
    # The sizes of config/future.yaml, as the README states them.
    sizes = [free_space(scaled_arena(template(), r, "s", 2 * RADIUS), RADIUS).area_m2 for r in (3.6, 5.0)]
    assert [scaled_iterations(1000, template_area, area) for area in sizes] == [2152, 4471]


def test_k_needed_interpolates_in_log_k_and_says_when_the_grid_does_not_bracket_it():
    ks = [10, 100, 1000]
    assert k_needed(ks, [0.3, 0.2, 0.1], 0.15) == pytest.approx((math.sqrt(100 * 1000), "none"))
    assert k_needed(ks, [0.3, 0.2, 0.1], 0.2) == (100.0, "none")
    assert k_needed(ks, [0.3, 0.2, 0.1], 0.35) == (10.0, "below_grid")
    value, censoring = k_needed(ks, [0.3, 0.2, 0.1], 0.05)
    assert math.isnan(value) and censoring == "above_grid"
    # The first crossing counts, even where the error rises again later.
    assert k_needed(ks, [0.3, 0.1, 0.2], 0.15)[0] == pytest.approx(10**1.75)
    # A missing error is no data, not a grid point to interpolate across.
    for shares in ([0.3, np.nan, 0.1], [np.nan] * 3):
        value, censoring = k_needed(ks, shares, 0.2)
        assert math.isnan(value) and censoring == "no_data"


PLANTED_KS = tuple(np.geomspace(5, 1e5, 14).round())


def planted_sizes(exponent: float, areas=(10.0, 40.0, 160.0), ks=PLANTED_KS, noise=None):
    """Error shares linear in log k, shifted by exponent * log area: k needed = c * area^exponent."""
    rows = []
    for index, area in enumerate(areas):
        width = math.sqrt(area)
        for k in ks:
            share = 0.3 - 0.1 * (math.log10(k) - exponent * math.log10(area))
            if noise is not None:
                share += noise[index]
            rows.append(
                {
                    "arena": f"a{index}",
                    "method": "multimodal",
                    "k": k,
                    "circumradius_m": width,
                    "width_m": width,
                    "free_area_m2": area,
                    "place_cells_error_share": share,
                    "random_centroids_error_share": share + 0.05,
                }
            )
    return pd.DataFrame(rows)


@pytest.mark.parametrize("exponent", [0.5, 1.0, 1.3])
def test_the_fit_recovers_a_planted_relation(exponent):
    needed = k_needed_table(planted_sizes(exponent), [0.2, 0.25])
    assert set(needed["censoring"]) == {"none"}
    relation = relation_table(needed).set_index(["decoder", "error_fraction"])
    for decoder, fraction in relation.index:
        row = relation.loc[(decoder, fraction)]
        assert row["exponent"] == pytest.approx(exponent, abs=1e-9)
        assert row["n_sizes"] == 3 and row["r_squared"] == pytest.approx(1.0)
    # Random centroids, 0.05 worse everywhere, need 10^0.5 times the cells.
    # Share 0.3 - 0.1 (log10 k - b log10 area) reaches f at k = 10^(10 (0.3 - f)) area^b.
    assert relation.loc[("place_cells", 0.2), "coefficient"] == pytest.approx(10.0)
    assert relation.loc[("place_cells", 0.25), "coefficient"] == pytest.approx(10**0.5)
    ratio = relation.loc[("random_centroids", 0.2), "coefficient"] / relation.loc[("place_cells", 0.2), "coefficient"]
    assert ratio == pytest.approx(10**0.5)


def test_censored_sizes_are_left_out_of_the_fit_and_counted():
    # Area 0.1 reaches the error at the smallest k (below the grid), 1e6 at none (above it).
    sizes = planted_sizes(1.0, areas=(0.1, 10.0, 40.0, 160.0, 1e6, 500.0))
    sizes.loc[(sizes["arena"] == "a5") & (sizes["k"] == PLANTED_KS[3]), "place_cells_error_share"] = np.nan
    needed = k_needed_table(sizes, [0.2])
    assert needed.loc[needed["decoder"] == "place_cells", "censoring"].tolist() == [
        "below_grid",
        "none",
        "none",
        "none",
        "above_grid",
        "no_data",
    ]
    row = relation_table(needed).iloc[0]
    assert (row["n_below_grid"], row["n_above_grid"], row["n_no_data"], row["n_sizes"]) == (1, 1, 1, 3)
    assert row["exponent"] == pytest.approx(1.0)
    assert power_law([10.0], [5.0])["n_sizes"] == 1 and math.isnan(power_law([10.0], [5.0])["exponent"])


def test_across_seeds_the_interval_covers_the_planted_exponent_and_the_claim_says_so():
    rng = np.random.default_rng(0)
    relations = [
        relation_table(k_needed_table(planted_sizes(1.0, noise=rng.normal(0, 0.01, 3)), [0.2])) for _ in range(5)
    ]
    row = relation_across_seeds(relations, list(range(5))).set_index("decoder").loc["place_cells"]
    exponents = [table.set_index("decoder").loc["place_cells", "exponent"] for table in relations]
    assert row["exponent"] == pytest.approx(np.mean(exponents)) and len(set(exponents)) == 5
    half_width = stats.t.ppf(0.975, 4) * np.std(exponents, ddof=1) / math.sqrt(5)
    assert row["exponent_ci95_low"] == pytest.approx(np.mean(exponents) - half_width)
    assert row["exponent_ci95_high"] == pytest.approx(np.mean(exponents) + half_width)
    assert row["n_seeds_fitted"] == 5 and row["exponent_ci95_low"] < 1 < row["exponent_ci95_high"]
    assert (row["n_sizes_min"], row["n_sizes_max"]) == (3, 3)
    assert "consistent with growing in proportion to the area" in row["statement"]
    assert "each on 3 sizes" in row["statement"]
    two = relation_across_seeds(relations[:2], [0, 1]).set_index("decoder").loc["place_cells"]
    two_half_width = stats.t.ppf(0.975, 1) * np.std(exponents[:2], ddof=1) / math.sqrt(2)
    assert two["exponent_ci95_high"] - two["exponent_ci95_low"] == pytest.approx(2 * two_half_width)
    one = relation_across_seeds(relations[:1], [0]).iloc[0]
    assert math.isnan(one["exponent_ci95_low"]) and "no interval" in one["statement"]
    # A seed whose fit rests on two sizes is named: two points fit any line exactly.
    two_sizes = relation_across_seeds([relations[0].assign(n_sizes=2)], [0]).iloc[0]
    assert "on 2 sizes, and two sizes fit a line exactly" in two_sizes["statement"]
    unfitted = [table.assign(exponent=np.nan) for table in relations[:2]]
    none = relation_across_seeds(unfitted, [0, 1]).iloc[0]
    assert none["n_seeds_fitted"] == 0 and "no relation is fitted" in none["statement"]


@pytest.mark.parametrize(
    ("low", "high", "words"),
    [
        (1.2, 1.5, "faster than"),
        (0.3, 0.6, "slower than"),
        (0.5, 1.4, "consistent with growing in proportion"),
        (0.01, 50.0, "consistent with growing in proportion"),
        (-0.2, 0.4, "does not grow"),
        (-0.9, -0.2, "falls"),
        (-18.0, 20.0, "holds both 0 and 1"),
    ],
)
def test_the_claim_names_the_verdict_of_the_interval(low, high, words):
    row = {
        "method": "cnn",
        "decoder": "place_cells",
        "error_fraction": 0.1,
        "n_seeds_fitted": 3,
        "n_sizes_min": 2,
        "n_sizes_max": 3,
        "exponent": (low + high) / 2,
        "exponent_ci95_low": low,
        "exponent_ci95_high": high,
    }
    assert words in relation_statement(row)


def test_the_size_table_joins_decoding_fields_and_sizes():
    decoding = pd.DataFrame(
        [
            {"split": split, "decoder": decoder, "median_error_m": error, "arena": "a", "method": "cnn", "k": 5}
            for split, decoder, error in [
                ("held_out_walk", "place_cells", 1.0),
                ("held_out_walk", "random_centroids", 2.0),
                ("held_out_walk", "shuffled_positions", 3.0),
                ("per_image", "place_cells", 9.0),
            ]
        ]
    )
    fields = pd.DataFrame([{"arena": "a", "method": "cnn", "k": 5, "median_field_area_m2": 2.0}])
    sizes = pd.DataFrame([{"arena": "a", "circumradius_m": 3.0, "width_m": 4.0, "free_area_m2": 20.0}])
    row = size_table(decoding, fields, sizes, "held_out_walk").iloc[0]
    assert row["place_cells_median_error_m"] == 1.0 and row["random_centroids_error_share"] == 0.5
    assert row["median_field_area_m2"] == 2.0 and row["split"] == "held_out_walk"
    with pytest.raises(ValueError, match="no place-cell decoding rows on split 'stop_blocks'"):
        size_table(decoding, fields, sizes, "stop_blocks")


@pytest.fixture
def config(monkeypatch):
    monkeypatch.chdir(REPO)
    config = copy.deepcopy(yaml.safe_load((REPO / "config/config.yaml").read_text()))
    config["scale"] = {
        "template": "open",
        "circumradii": [2.61, 4.0],
        "methods": ["multimodal"],
        "k": [10, 100],
        "error_fractions": [0.1],
    }
    return config


def test_a_valid_study_passes_and_its_sizes_scale_the_iterations(config):
    check_config(config)
    sizes = scale_sizes(config)
    assert list(sizes) == ["open_r261", "open_r400"]
    assert sizes["open_r261"].iterations == 1000 and sizes["open_r400"].iterations > 2000
    assert sizes["open_r400"].factor == pytest.approx(4.0 / 2.61)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"template": "nowhere"}, r"scale.template: arena file resources/arenas/nowhere.yaml does not exist"),
        ({"circumradii": [4.0, 2.61]}, r"scale.circumradii: \[4.0, 2.61\] must increase"),
        ({"circumradii": [4.0, 4.001]}, r"name the same arena twice"),
        ({"circumradii": [2.61, 8.0]}, r"camera.far \(15.0 m\) must exceed the diameter of scale arena 'open_r800'"),
        ({"circumradii": [0.9, 2.61]}, r"scale.circumradii: arena 'open_r90': .*no free space for a robot"),
        ({"k": [100, 10]}, r"scale.k: \[100, 10\] must increase"),
        ({"k": [10, 7000]}, r"scale.k: 7000 exceeds the formation observations"),
        ({"error_fractions": [0.1, 0.1]}, r"scale.error_fractions: \[0.1, 0.1\] repeat a fraction"),
    ],
)
def test_bad_scale_settings_are_refused_naming_the_key(config, change, message):
    config["scale"].update(change)
    with pytest.raises(ConfigError, match=message):
        check_config(config)


def test_the_study_needs_its_methods_extracted(config):
    config["features"]["methods"] = ["multimodal"]
    config["spatial_encoding"]["figure"]["method"] = "multimodal"
    config["scale"]["methods"] = ["cnn"]
    with pytest.raises(ConfigError, match=r"scale.methods: \['cnn'\] are not in features.methods \['multimodal'\]"):
        check_config(config)


def test_the_study_needs_the_analysis(config):
    config["analysis"]["enabled"] = False
    with pytest.raises(ConfigError, match="scale: needs analysis.enabled"):
        check_config(config)


def test_each_size_is_checked_with_its_own_iterations(config):
    # The template's 60 iterations fill Table 2's groups; a 1.8 m size explored with 21 cannot.
    config["exploration"]["iterations"] = 60
    config["cells"]["k"] = [10, 20, 100]
    config["scale"]["circumradii"] = [1.8, 2.61]
    with pytest.raises(ConfigError, match=r"a walk of exploration.iterations \(21\) moves .* in arena 'open_r180'"):
        check_config(config)


def test_the_relation_step_reads_each_seeds_tables_and_gives_an_interval(tmp_path):
    """The rule's step over two seeds' files: the interval (t, one degree of freedom) of
    their exponents, in the seeds' order, and the figure."""
    from vpce.steps.scale import scale_relation

    files = {"table": [], "k_needed": [], "relation": []}
    exponents = {1: 0.8, 2: 1.1}
    for seed, exponent in exponents.items():
        sizes = planted_sizes(exponent)
        needed = k_needed_table(sizes, [0.2])
        for name, frame in (("table", sizes), ("k_needed", needed), ("relation", relation_table(needed))):
            path = tmp_path / f"seed{seed}.{name}.csv"
            frame.to_csv(path, index=False)
            files[name].append(str(path))
    outputs = {"table": str(tmp_path / "relation.csv"), "figure": str(tmp_path / "relation.png")}
    scale_relation(files, list(exponents), outputs)
    row = pd.read_csv(outputs["table"]).set_index("decoder").loc["place_cells"]
    assert row["n_seeds"] == row["n_seeds_fitted"] == 2 and row["exponent"] == pytest.approx(0.95)
    half_width = stats.t.ppf(0.975, 1) * np.std([0.8, 1.1], ddof=1) / math.sqrt(2)
    assert row["exponent_ci95_high"] == pytest.approx(0.95 + half_width)
    assert "2 seeds, each on 3 sizes" in row["statement"] and (tmp_path / "relation.png").stat().st_size > 0
