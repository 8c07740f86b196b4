"""The semantic checks a JSON schema cannot make, run on the config before any job.

The Snakefile validates the config against `workflow/schemas/config.schema.yaml` and then
calls `check_config`, so that a missing arena file or an impossible range stops the run
before any job starts, with a message naming the key.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.distance import cdist

from vpce.config import (
    DEFAULT_SETTING,
    GROUPING_RULES,
    PROBE_FILES,
    SETTING_FIXED,
    arena_path,
    extra_clusterings,
    has_held_out_walk,
    is_dataset,
    probe_path,
    scaled_arena_name,
    scaled_arenas,
    sensitivity_settings,
    setting_config,
    simulated_arenas,
    source_analysis_settings,
    source_spatial_encoding,
)
from vpce.encoding.variants import DENSE
from vpce.validation import load_schema, load_yaml_document, validate_document
from vpce.world.arena import ArenaError, load_arena
from vpce.world.free_space import DisconnectedArenaError, check_connected, check_start
from vpce.world.headings import HEADING_ANGLES, N_HEADINGS, heading_difference_deg
from vpce.world.perturbations import (
    DEFAULT_LIGHT_ELEVATION_DEG,
    IMAGE,
    LOWERED_LIGHT,
    PERTURBATIONS,
    RENDER,
    SHARES,
    kind_of,
)
from vpce.world.probes import ProbeSetError, check_probes_fit, load_probe_set
from vpce.world.recordings import (
    RecordingError,
    image_files,
    match_images,
    read_pose_table,
    recording_poses,
    recording_spec,
    rows_named,
)
from vpce.world.scaling import scale_design


class ConfigError(ValueError):
    """A config value that cannot work; the message names the key."""


def _drop_hint(section: str, name: str) -> str:
    return f" (or drop the entry: `{section}: {{{name}: null}}` in your config file)"


def check_finite(value, key: str = "") -> None:
    """Every number finite: YAML's .inf and .nan pass a JSON schema's `number` and then
    render white images or explore nothing."""
    if isinstance(value, dict):
        for name, item in value.items():
            check_finite(item, f"{key}.{name}" if key else str(name))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            check_finite(item, f"{key}[{index}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{key}: {value} is not a finite number")


def lowest_obstacle(arena) -> tuple[str, float]:
    """(name, height) of the lowest thing the LiDAR must see: the perimeter, a wall, a landmark."""
    heights = [("the perimeter", arena.perimeter.height)]
    heights += [(f"wall {wall.name!r}", wall.height) for wall in arena.walls]
    heights += [(f"landmark {landmark.name!r}", landmark.height) for landmark in arena.landmarks]
    return min(heights, key=lambda item: item[1])


def check_config(config: dict, schema: dict | None = None) -> None:
    """Raise ConfigError naming the key of the first value that cannot work; with the
    config's `schema`, each sensitivity setting's config is validated against it too."""
    check_finite(config)
    camera, lidar = config["camera"], config["lidar"]
    if camera["near"] >= camera["far"]:
        raise ConfigError(f"camera.near ({camera['near']}) must be smaller than camera.far ({camera['far']})")
    if lidar["min_range"] >= lidar["max_range"]:
        raise ConfigError(
            f"lidar.min_range ({lidar['min_range']}) must be smaller than lidar.max_range ({lidar['max_range']})"
        )
    if lidar["min_range"] >= config["robot"]["collision_radius"]:
        raise ConfigError(
            f"lidar.min_range ({lidar['min_range']}) must be below robot.collision_radius "
            f"({config['robot']['collision_radius']}): the LiDAR must see every obstacle the robot can come near, "
            "or moves into unseen obstacles pass the feasibility test"
        )
    if config["exploration"]["step"] + config["robot"]["collision_radius"] >= lidar["max_range"]:
        raise ConfigError("exploration.step + robot.collision_radius must be below lidar.max_range")
    _check_sparsity_variants(config["analysis"]["sparsity_variants"])
    missing = [a for a in config["cells"]["arenas"] if a not in config["arenas"]]
    if missing:
        raise ConfigError(f"cells.arenas: {missing} are not explored; add them to `arenas`")
    unknown = [name for name in config.get("source_settings", {}) if name not in config["arenas"]]
    if unknown:
        raise ConfigError(
            f"source_settings: {unknown} are not in arenas {config['arenas']}"
            f"{_drop_hint('source_settings', unknown[0])}"
        )
    recordings = {name: _check_dataset(config, name, entry) for name, entry in config.get("datasets", {}).items()}
    most_formation = formation_bound(config, config["exploration"]["iterations"])
    for name, ks in extra_clusterings(config).items():
        unpaired = [k for k in ks if k not in config["cells"]["k"]]
        if unpaired:
            raise ConfigError(
                f"cells.clusterings.{name}: k = {unpaired} not in cells.k {config['cells']['k']}: a clustering is "
                "compared with the k-means cells of the same k"
            )
    for arena in config["cells"]["arenas"]:  # the other clusterings' k are k-means k (above)
        most = recordings[arena]["n_formation"] if arena in recordings else most_formation
        too_many = [k for k in config["cells"]["k"] if k > most]
        if too_many:
            limit = f"dataset {arena!r} has" if arena in recordings else "exploration.iterations can give"
            raise ConfigError(f"cells.k: {too_many} exceed the formation observations {limit} ({most})")
    for probe_name, render_in in config["probes"].items():
        recorded = [arena for arena in render_in if is_dataset(config, arena)]
        if recorded:
            raise ConfigError(
                f"probes.{probe_name}: {recorded} are datasets; probes are rendered in simulated arenas only"
                f"{_drop_hint('probes', probe_name)}"
            )
    arena_names = simulated_arenas(config, config["arenas"]) + [
        arena for arenas in config["probes"].values() for arena in arenas
    ]
    arenas = {}
    for name in dict.fromkeys(arena_names):
        key = "arenas" if name in config["arenas"] else "probes"
        path = arena_path(config, name)
        if not path.is_file():
            raise ConfigError(f"{key}: arena {name!r}: file {path} does not exist (arena_dir: {config['arena_dir']})")
        try:
            arenas[name] = load_arena(path)
        except ArenaError as error:
            raise ConfigError(f"{key}: arena {name!r}: {error}") from error
        if arenas[name].name != name:
            raise ConfigError(f"{key}: arena file {path} declares name {arenas[name].name!r}, expected {name!r}")
        _check_arena(config, key, arenas[name], str(path), table2=name in config["cells"]["arenas"])
    for probe_name, render_in in config["probes"].items():
        path = probe_path(config, probe_name)
        hint = _drop_hint("probes", probe_name)
        if not path.is_file():
            raise ConfigError(
                f"probes.{probe_name}: file {path} does not exist (probe_dir: {config['probe_dir']}){hint}"
            )
        try:
            probe_set = load_probe_set(path)
            for arena in render_in:
                check_probes_fit(probe_set, arenas[arena], config["robot"]["collision_radius"], str(path))
        except ProbeSetError as error:
            raise ConfigError(f"probes.{probe_name}: {error}{hint}") from error
    _check_models(config)
    _check_robustness(config, arenas)
    _check_scale(config)
    _check_sensitivity(config, schema)
    for key in ("published", "ca1_literature"):
        if not Path(config["report"][key]).is_file():
            raise ConfigError(f"report.{key}: file {config['report'][key]} does not exist")
    published = config["report"]["published"]
    source = f"report.published: {published}"
    document = load_yaml_document(Path(published).read_text(), source, ConfigError)
    validate_document(document, load_schema("published"), source, ConfigError)


def _check_arena(config: dict, key: str, arena, source: str, table2: bool) -> None:
    """What an explored arena must allow: one connected free space with room to start, a
    LiDAR below every obstacle, and (for the arenas Table 2 draws groups in) groups a walk
    can fill."""
    try:
        space = check_connected(arena, config["robot"]["collision_radius"], source=source)
        check_start(arena, space.radius)
    except (ArenaError, DisconnectedArenaError) as error:
        raise ConfigError(f"{key}: arena {arena.name!r}: {error}") from error
    if table2:
        _check_table2_groups(config, arena.name, space, source_spatial_encoding(config, arena.name))
    lidar = config["lidar"]
    lowest = lowest_obstacle(arena)
    if lidar["mount_height"] >= lowest[1]:
        raise ConfigError(
            f"lidar.mount_height ({lidar['mount_height']} m) must be below the lowest obstacle of arena "
            f"{arena.name!r} ({lowest[0]}, {lowest[1]} m high): the LiDAR would scan over it and the robot drive "
            "through it"
        )


def scale_sizes(config: dict) -> dict:
    """The scale study's sizes (`vpce.world.scaling.ScaledSize` by arena name), built from
    the template's file; none without `scale`."""
    section = config.get("scale")
    if not section:
        return {}
    return scale_design(
        str(arena_path(config, section["template"])),
        tuple(scaled_arenas(config).items()),
        config["exploration"]["iterations"],
        config["robot"]["collision_radius"],
    )


def _check_scale(config: dict) -> None:
    """The scale study: a simulated template, sizes that increase and name distinct new
    arenas, each a valid arena the camera sees across, methods that are extracted, a k grid
    every size's walk can fit, and the analysis that decodes them."""
    section = config.get("scale")
    if not section:
        return
    template, radii = section["template"], section["circumradii"]
    if not config["analysis"]["enabled"]:
        raise ConfigError("scale: needs analysis.enabled (the study decodes every size's cells)")
    if is_dataset(config, template):
        raise ConfigError(f"scale.template: {template!r} is a recorded dataset; the study scales a simulated arena")
    path = arena_path(config, template)
    if not path.is_file():
        raise ConfigError(f"scale.template: arena file {path} does not exist (arena_dir: {config['arena_dir']})")
    if list(radii) != sorted(set(radii)):
        raise ConfigError(f"scale.circumradii: {radii} must increase")
    names = [scaled_arena_name(template, r) for r in radii]
    if len(set(names)) < len(names):
        raise ConfigError(
            f"scale.circumradii: {radii} name the same arena twice ({names}); keep them a centimetre apart"
        )
    taken = set(config["arenas"]) | {a for arenas in config["probes"].values() for a in arenas}
    clashes = [n for n in names if n in taken or arena_path(config, n).is_file()]
    if clashes:
        raise ConfigError(
            f"scale.circumradii: the scaled arenas {clashes} have the names of arenas or files already used"
        )
    missing = [m for m in section["methods"] if m not in config["features"]["methods"]]
    if missing:
        raise ConfigError(f"scale.methods: {missing} are not in features.methods {config['features']['methods']}")
    if list(section["k"]) != sorted(set(section["k"])):
        raise ConfigError(f"scale.k: {section['k']} must increase")
    if len(set(section["error_fractions"])) < len(section["error_fractions"]):
        raise ConfigError(f"scale.error_fractions: {section['error_fractions']} repeat a fraction")
    try:
        sizes = scale_sizes(config)
    except ArenaError as error:
        raise ConfigError(f"scale.circumradii: {error}") from error
    for size in sizes.values():
        # Checked as explored: with its own iterations (Table 2's groups need enough stops).
        own = config | {"exploration": config["exploration"] | {"iterations": size.iterations}}
        _check_arena(own, "scale.circumradii", size.arena, size.name, table2=True)
        diameter = 2 * size.circumradius
        if config["camera"]["far"] <= diameter:
            raise ConfigError(
                f"camera.far ({config['camera']['far']} m) must exceed the diameter of scale arena {size.name!r} "
                f"({diameter:g} m): the far side of the arena would be clipped from the images"
            )
        most = formation_bound(config, size.iterations)
        if max(section["k"]) > most:
            raise ConfigError(
                f"scale.k: {max(section['k'])} exceeds the formation observations a walk of {size.iterations} "
                f"iterations can give in {size.name!r} ({most})"
            )


def _check_sensitivity(config: dict, schema: dict | None) -> None:
    """Every sensitivity setting: simulated sources only (a setting reruns the simulation),
    a name that is not the default's, keys the config has and may change, and a config that
    passes the schema and these checks itself."""
    settings = sensitivity_settings(config)
    if not settings:
        return
    recorded = [name for name in config["arenas"] if is_dataset(config, name)]
    if recorded:
        raise ConfigError(f"sensitivity: {recorded} are recorded datasets; the study reruns simulated arenas only")
    for name, overrides in settings.items():
        key = f"sensitivity.settings.{name}"
        if name == DEFAULT_SETTING:
            raise ConfigError(f"{key}: {DEFAULT_SETTING!r} names the run without changes; call the setting otherwise")
        if name == GROUPING_RULES:
            raise ConfigError(
                f"{key}: {GROUPING_RULES!r} names the threshold settings' rules (sensitivity_{GROUPING_RULES}_<rule>); "
                "call the setting otherwise"
            )
        fixed = [d for d in overrides if any(d == f or d.startswith(f"{f}.") for f in SETTING_FIXED)]
        if fixed:
            raise ConfigError(f"{key}: {fixed} cannot change in a setting (fixed: {', '.join(SETTING_FIXED)})")
        try:
            changed = setting_config(config, overrides, Path.cwd())
        except KeyError as error:
            raise ConfigError(f"{key}: {error.args[0]}") from None
        if schema is not None:
            validate_document(changed, schema, key, ConfigError)
        try:
            check_config(changed)
        except ConfigError as error:
            raise ConfigError(f"{key}: {error}") from None


def formation_bound(config: dict, iterations: int) -> int:
    """The most formation observations a walk of `iterations` can give (a stop an iteration,
    an image a heading, `formation_fraction` of them): the largest k it can fit."""
    return int(N_HEADINGS * iterations * config["exploration"]["formation_fraction"])


def _check_dataset(config: dict, name: str, entry: dict) -> dict:
    """A dataset's poses table and image files, checked before any job (the image files'
    contents are checked by the import job, before it decodes one); returns the number of
    formation observations it gives."""
    key = f"datasets.{name}"
    hint = _drop_hint("datasets", name)
    if name not in config["arenas"]:
        raise ConfigError(f"{key}: not in arenas {config['arenas']}; add it (and to cells.arenas){hint}")
    if arena_path(config, name).is_file():
        raise ConfigError(f"{key}: the name is also the arena file {arena_path(config, name)}; rename the dataset")
    if entry.get("arena"):
        try:
            load_arena(entry["arena"])
        except ArenaError as error:
            raise ConfigError(f"{key}.arena: {error}") from error
    analysis = source_analysis_settings(config, name)
    extent = analysis["rate_maps"]["extent_m"]
    walks = ("fitted", "held_out") if has_held_out_walk(config, name) else ("fitted",)
    for walk in walks:
        where = key if walk == "fitted" else f"{key}.held_out"
        spec = recording_spec(entry, walk)
        try:
            poses, defined = recording_poses(
                read_pose_table(spec.poses),
                spec,
                config["exploration"]["formation_fraction"],
                np.random.default_rng(0),  # the split itself is drawn by the import job
                spec.poses,
                held_out=walk == "held_out",
            )
            match_images(poses, image_files(spec.images), spec.poses, spec.images)
        except RecordingError as error:
            raise ConfigError(f"{where}: {error}") from error
        outside = (np.maximum(np.abs(poses["x"]), np.abs(poses["y"])) > extent).to_numpy()
        if outside.any():
            raise ConfigError(
                f"{where}: {spec.poses} {rows_named(np.sort(poses['row'].to_numpy()[outside]))} lie outside the "
                f"rate-map grid [-{extent}, {extent}] m (largest |x| or |y|: "
                f"{float(np.max(np.abs(poses[['x', 'y']].to_numpy()))):.2f}); centre the poses on the arena or set "
                f"source_settings.{name}.rate_map_extent_m"
            )
        n_stops = int(poses["stop"].nunique())
        if config["analysis"]["enabled"] and n_stops < config["analysis"]["stop_blocks"]:
            raise ConfigError(
                f"{where}: {n_stops} stop(s) (defined by {defined['stops']}) are fewer than analysis.stop_blocks "
                f"({config['analysis']['stop_blocks']}); give a stop column, or a smaller stop_gap_s / stop_distance_m"
            )
        if walk == "fitted":
            fitted, split_given = poses, defined["split"] == "split"
    if name in config["cells"]["arenas"]:
        _check_recorded_table2_groups(config, name, fitted, split_given)
    if split_given:
        return {"n_formation": int((fitted["split"] == "formation").sum())}
    return {"n_formation": int(round(config["exploration"]["formation_fraction"] * len(fitted)))}


def _check_recorded_table2_groups(config: dict, name: str, poses, split_given: bool) -> None:
    """Table 2 groups a recording cannot fill, refused before any job: Distant needs two
    poses `distant_min_m` apart, and Close-Same needs, for at least one reference, `group_size`
    other evaluation images within `close_max_m` and `same_max_deg` (recorded headings are
    continuous: a same_max_deg of 0 matches almost nothing). Without a split column the
    evaluation share is expected, (1 - formation_fraction) of the candidates."""
    spec = source_spatial_encoding(config, name)
    positions = poses[["x", "y"]].to_numpy()
    extent = _free_extent(np.unique(positions, axis=0))
    if extent < spec["distant_min_m"]:
        raise ConfigError(
            f"spatial_encoding.distant_min_m: {spec['distant_min_m']} m is more than any two poses of dataset "
            f"{name!r} are apart ({extent:.2f} m): the Distant groups would be empty; set "
            f"source_settings.{name}.distant_min_m"
        )
    if split_given:
        candidates, share = poses[poses["split"] == "evaluation"], 1.0
    else:
        candidates, share = poses, 1.0 - config["exploration"]["formation_fraction"]
    references = candidates.iloc[np.linspace(0, len(candidates) - 1, min(len(candidates), 500)).astype(int)]
    close = cdist(references[["x", "y"]].to_numpy(), candidates[["x", "y"]].to_numpy()) <= spec["close_max_m"]
    same = (
        heading_difference_deg(references["theta"].to_numpy(), candidates["theta"].to_numpy()) <= spec["same_max_deg"]
    )
    best = (float((close & same).sum(axis=1).max()) - 1.0) * share  # less the reference itself
    if best + 1e-9 < spec["group_size"]:
        raise ConfigError(
            f"spatial_encoding.same_max_deg: no Table 2 reference of dataset {name!r} can have {spec['group_size']} "
            f"Close-Same members (evaluation images within close_max_m {spec['close_max_m']} m and same_max_deg "
            f"{spec['same_max_deg']} deg; at best {max(best, 0.0):.1f} expected): set "
            f"source_settings.{name}.same_max_deg (recorded headings are continuous; 22.5 is half a heading bin) "
            "or close_max_m"
        )


def _check_sparsity_variants(variants: list[dict]) -> None:
    """Variant names label rows of per-variant tables: each once, and the dense cells' name
    (`vpce.encoding.variants.DENSE`, when no variant has sparsity `none`) not taken."""
    names = [variant["name"] for variant in variants]
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise ConfigError(f"analysis.sparsity_variants: names {repeated} are used more than once")
    sparse_dense = [v["name"] for v in variants if v["name"] == DENSE and v["sparsity"] != "none"]
    if sparse_dense and not any(v["sparsity"] == "none" for v in variants):
        raise ConfigError(
            f"analysis.sparsity_variants: {DENSE!r} names the dense cells when no variant has sparsity none; "
            "give this sparse variant another name"
        )


def _check_table2_groups(config: dict, arena: str, space, spec: dict) -> None:
    """Table 2 groups that a walk of the configured length cannot be expected to fill,
    refused before any job. Close-Same needs `group_size` other evaluation images at the
    reference's heading (or within `same_max_deg` of it); a walk of `iterations` moves has at
    most that many stops, each with one image per heading, evaluation with probability
    1 - formation_fraction. The distant groups need two free points `distant_min_m` apart."""
    exploration = config["exploration"]
    same_headings = int(np.sum(heading_difference_deg(HEADING_ANGLES[:1], HEADING_ANGLES) <= spec["same_max_deg"]))
    expected = exploration["iterations"] * same_headings * (1 - exploration["formation_fraction"])
    if expected + 1e-9 < spec["group_size"] + 1:
        raise ConfigError(
            f"spatial_encoding.group_size: {spec['group_size']} Close-Same members need at least "
            f"{spec['group_size'] + 1} evaluation images at the reference's {same_headings} heading(s); a walk of "
            f"exploration.iterations ({exploration['iterations']}) moves gives at most {expected:.1f} on average "
            f"in arena {arena!r} (x (1 - formation_fraction)): every Table 2 reference would be skipped"
        )
    extent = _free_extent(space.cell_centres(space.free))
    if extent < spec["distant_min_m"]:
        raise ConfigError(
            f"spatial_encoding.distant_min_m: {spec['distant_min_m']} m is more than any two free points of arena "
            f"{arena!r} are apart ({extent:.2f} m): the Distant groups would be empty"
        )


def _free_extent(points: np.ndarray) -> float:
    """The largest distance between two of `points` (free cells; all of them, so for an
    arena with `allow_disconnected` this bounds the walk's component from above)."""
    if len(points) < 2:
        return 0.0
    try:
        hull = points[ConvexHull(points).vertices]
    except QhullError:  # collinear or too few: the farthest point from an end is the other end
        end = points[np.lexsort(points.T[::-1])[0]]
        return float(np.max(np.linalg.norm(points - end, axis=1)))
    return float(np.max(cdist(hull, hull)))


def _check_model(config: dict, key: str, arena: str, method: str, k: int) -> None:
    """A (arena, method, k) reference must be one the workflow fits."""
    if arena not in config["cells"]["arenas"]:
        raise ConfigError(f"{key}: arena {arena!r} is not in cells.arenas {config['cells']['arenas']}")
    if method not in config["features"]["methods"]:
        raise ConfigError(f"{key}: method {method!r} is not in features.methods {config['features']['methods']}")
    if k not in config["cells"]["k"]:
        raise ConfigError(f"{key}: k = {k} is not in cells.k {config['cells']['k']}")


def _check_robustness(config: dict, arenas: dict) -> None:
    """The robustness section against the models and sources it perturbs: its figure's k
    is fitted, strengths increase, shares stay within 1, the lowered light stays above the
    horizon, render perturbations have a simulator, and a landmark count is a whole number
    the arena has."""
    section = config.get("robustness")
    if not section:
        return
    if section["figure_k"] not in config["cells"]["k"]:
        raise ConfigError(f"robustness.figure_k: k = {section['figure_k']} is not in cells.k {config['cells']['k']}")
    for name, strengths in section["perturbations"].items():
        key = f"robustness.perturbations.{name}"
        if list(strengths) != sorted(strengths):
            raise ConfigError(f"{key}: strengths {strengths} must increase")
        if name in SHARES and max(strengths) > 1:
            raise ConfigError(f"{key}: {max(strengths)} is a share, at most 1")
        if name in LOWERED_LIGHT and max(strengths) >= DEFAULT_LIGHT_ELEVATION_DEG:
            raise ConfigError(
                f"{key}: {max(strengths)} deg lowers the light to or below the horizon (it stands "
                f"{DEFAULT_LIGHT_ELEVATION_DEG:.1f} deg above it)"
            )
        if kind_of(name) != RENDER:
            continue
        recorded = [arena for arena in config["cells"]["arenas"] if is_dataset(config, arena)]
        if recorded:
            raise ConfigError(
                f"{key}: renders the world again, and {recorded} are recorded datasets (no simulator); "
                f"give them image perturbations only ({', '.join(n for n in PERTURBATIONS if kind_of(n) == IMAGE)})"
            )
        if name.startswith("landmark_"):
            for arena in config["cells"]["arenas"]:
                count = len(arenas[arena].landmarks)
                bad = [s for s in strengths if s != int(s) or s > count]
                if bad:
                    raise ConfigError(
                        f"{key}: {bad} are not whole numbers of landmarks up to the {count} of arena {arena!r}"
                    )


def _check_models(config: dict) -> None:
    figure = config["spatial_encoding"]["figure"]
    _check_model(config, "spatial_encoding.figure", figure["arena"], figure["method"], figure["k"])
    if not config["wall_experiments"]:  # a recording without probes: no wall figures, empty wall tables
        return
    for key in ("matrices", "before_after"):
        name = config["wall_figures"][key]["experiment"]
        if name not in config["wall_experiments"]:
            raise ConfigError(
                f"wall_figures.{key}.experiment: {name!r} is not a key of wall_experiments "
                f"{sorted(config['wall_experiments'])}"
            )
    if "after" not in config["wall_experiments"][config["wall_figures"]["before_after"]["experiment"]]:
        raise ConfigError("wall_figures.before_after.experiment: that experiment has no `after` arena")
    for name, experiment in config["wall_experiments"].items():
        try:
            _check_experiment(config, name, experiment)
        except ConfigError as error:
            raise ConfigError(f"{error}{_drop_hint('wall_experiments', name)}") from None


def _check_experiment(config: dict, name: str, experiment: dict) -> None:
    """A wall experiment's model is fitted and its probes are rendered where it reads them."""
    key = f"wall_experiments.{name}"
    _check_model(config, key, experiment["cells_arena"], experiment["method"], experiment["k"])
    for _, set_key in PROBE_FILES.values():
        probe_set = experiment[set_key]
        rendered = config["probes"].get(probe_set)
        if rendered is None:
            raise ConfigError(f"{key}.{set_key}: {probe_set!r} is not a key of probes")
        for condition in ("before", "after"):
            arena = experiment.get(condition)
            if arena is not None and arena not in rendered:
                raise ConfigError(
                    f"{key}.{condition}: probe set {probe_set!r} is not rendered in arena "
                    f"{arena!r}; add it to probes.{probe_set}"
                )
