from vpce.config import (
    MODEL_LABEL_PATTERN,
    PROBE_FILES,
    arena_path,
    compared_model_labels,
    extra_clusterings,
    fit_options,
    has_held_out_walk,
    is_dataset,
    model_config_sha256,
    model_labels,
    parse_model_label,
    DEFAULT_SETTING,
    GENERATED_ARENA_DIR,
    SENSITIVITY_DIR,
    SETTING_KEY,
    primary_condition,
    reuses_default_run,
    probe_encodings,
    probe_features,
    probe_path,
    probe_renders,
    scaled_arenas,
    sensitivity_settings,
    setting_config,
    simulated_arenas,
    source_analysis_settings,
    source_arena_file,
    source_spatial_encoding,
    stream_name,
    wall_conditions,
)
from vpce.encoding.features import method_threads
from vpce.encoding.variants import dense_variant_name
from vpce.config_checks import scale_sizes
from vpce.seeds import integer_seed
from vpce.world.recordings import recording_spec

# Seed-independent outputs (probe renders and their features, arena drawings, the
# across-seed tables) live under results/; everything a seed changes lives under
# results/seed<N>/, one independent branch of the DAG per seed.
RESULTS = "results"
LOGS = f"{RESULTS}/logs"
BENCHMARKS = f"{RESULTS}/benchmarks"
RUN = f"{RESULTS}/seed{{seed}}"
RUN_LOGS = f"{RUN}/logs"
RUN_BENCHMARKS = f"{RUN}/benchmarks"
SEEDS = config["seeds"]
MODEL_CONFIG_SHA256 = model_config_sha256(config)
# The arena-scale study (opt-in `scale`): each size an arena of its own, generated from
# the template, explored with its own iterations (vpce.world.scaling).
SCALE = config.get("scale") or {}
SCALE_SIZES = scale_sizes(config)
ARENAS_IN_USE = list(
    dict.fromkeys(
        [*config["arenas"], *(a for a, _ in probe_renders(config)), *SCALE_SIZES]
    )
)
# Sources: simulated arenas (explored by `simulate`) and recorded datasets (`import_dataset`).
SIMULATED = simulated_arenas(config, ARENAS_IN_USE)
DATASETS = [name for name in config["arenas"] if is_dataset(config, name)]
# What an import reads of the rest of the config (nothing else reruns it): the split's
# share, and the robot and step that measure coverage on an arena file.
DATASET_IMPORT_SETTINGS = {
    "exploration": {
        key: config["exploration"][key] for key in ("formation_fraction", "step")
    },
    "robot": {"collision_radius": config["robot"]["collision_radius"]},
    "batch_size": config["render"]["batch_size"],
}
# Arenas with a file to draw: every simulated one, and datasets with an outline.
DRAWN_ARENAS = [a for a in ARENAS_IN_USE if source_arena_file(config, a)]
METHODS = config["features"]["methods"]
FIT_ARENAS = config["cells"]["arenas"]
# Robustness to perturbations (opt-in: `robustness` with its perturbations and strengths).
ROBUSTNESS = config.get("robustness") or {}
ROBUSTNESS_PERTURBATIONS = ROBUSTNESS.get("perturbations", {})
# The sensitivity study (opt-in `sensitivity`): each setting's config, paths made absolute
# against the working directory (rules/sensitivity.smk makes each a module, or reuses
# the default run's files for a threshold setting).
SENSITIVITY_SETTINGS = sensitivity_settings(config)
SENSITIVITY_CONFIGS = {
    name: setting_config(config, overrides, Path.cwd()) | {SETTING_KEY: name}
    for name, overrides in SENSITIVITY_SETTINGS.items()
}
# Settings of the Table 2 thresholds only reuse the default run's files up to the groups
# (rules/sensitivity.smk); every other setting is a module, the workflow again.
GROUPING_SETTINGS = [
    name
    for name, overrides in SENSITIVITY_SETTINGS.items()
    if reuses_default_run(overrides)
]
MODULE_SETTINGS = [
    name for name in SENSITIVITY_SETTINGS if name not in GROUPING_SETTINGS
]
# A sensitivity setting's module builds what its claims read: of the analysis, the place-
# cell table; not the raw-feature decoders or the remapping (no claim reads them).
SETTING_RUN = SETTING_KEY in config
if SETTING_RUN:
    # This run is a sensitivity setting's module: its files stay out of the report, which
    # is the default run's (the settings' verdicts are in its Sensitivity section).

    def report(path, **_):
        return path


# Every fitted model's label, the `k` wildcard: "100" for k-means, "100-gmm" for another.
MODEL_LABELS = model_labels(config)
CLUSTERINGS_COMPARED = bool(extra_clusterings(config))
SPATIAL_FIGURE = config["spatial_encoding"]["figure"]
WALL_EXPERIMENTS = list(config["wall_experiments"])
# What the wall experiments read of the probe sets: renders and their features (seed-
# independent), and their activations under each experiment's cells (per seed). Each is one
# job for all of them: a render, a features file or an encoding takes about a job's start-up.
PROBE_RENDERS = probe_renders(config)
PROBE_FEATURES = probe_features(config)
PROBE_ENCODINGS = probe_encodings(config)
CHANGE_EXPERIMENTS = [
    n for n, e in config["wall_experiments"].items() if primary_condition(e) == "after"
]


wildcard_constraints:
    seed="|".join(str(s) for s in SEEDS),
    arena="|".join(ARENAS_IN_USE),
    probe_arena="|".join(ARENAS_IN_USE),
    probe_set="|".join(config["probes"]) or "^$",
    method="|".join(METHODS),
    k=MODEL_LABEL_PATTERN,
    setting="|".join(GROUPING_SETTINGS) or "^$",


def run_dir(wildcards):
    return f"{RESULTS}/seed{wildcards.seed}"


def arena_file(wildcards):
    """The source's arena file, or none for a dataset without an outline."""
    return source_arena_file(config, wildcards.arena) or []


def dataset_inputs(walk):
    """An input function: what the import of a dataset's `walk` reads besides its images
    (the poses table, and the outline when given)."""

    def inputs(wildcards):
        entry = config["datasets"][wildcards.arena]
        return {
            "poses": recording_spec(entry, walk).poses,
            "arena": entry.get("arena") or [],
        }

    return inputs


def figure_arena_file(wildcards):
    return source_arena_file(config, SPATIAL_FIGURE["arena"]) or []


def analysis_settings(wildcards):
    """`analysis` for one source (its own rate-map extent, a scaled arena's scaled with its
    plan), without the place-cell thresholds, which analysis_tables applies, so that
    changing one reruns no shuffle.
    """
    settings = source_analysis_settings(config, wildcards.arena)
    size = SCALE_SIZES.get(wildcards.arena)
    if size is not None:
        extent = settings["rate_maps"]["extent_m"] * size.factor
        settings["rate_maps"] = settings["rate_maps"] | {"extent_m": round(extent, 6)}
    return settings


def exploration_settings(wildcards):
    """`exploration`, with a scaled arena's own iterations (the template's stops per m2)."""
    size = SCALE_SIZES.get(wildcards.arena)
    if size is None:
        return config["exploration"]
    return config["exploration"] | {"iterations": size.iterations}


def one_of(names):
    """A wildcard constraint matching exactly these names (none: matching nothing)."""
    return "|".join(names) or "^$"


def probe_render(arena, probe_set, method=None):
    """A probe set rendered in an arena; with `method`, its features."""
    suffix = f".{method}" if method else ""
    return f"{RESULTS}/{arena}/probes/{probe_set}{suffix}.parquet"


def probe_activations(cells_arena, method, k, arena, probe_set):
    """A probe render's features encoded by a model's cells (the seed stays a wildcard)."""
    return f"{RUN}/{cells_arena}/activations/{method}_k{k}/probes/{arena}.{probe_set}.parquet"


def render_memory_mb(wildcards, threads):
    """A walk's job: about 1 GB, and 300 MB more for each render worker beyond the first
    (each holds its own pybullet world)."""
    return 1000 + 300 * (threads - 1)


def extraction_threads(method):
    """The threads a job of `method` asks for (`vpce.encoding.features.method_threads`)."""
    return method_threads(method, config["features"]["threads"])


def feature_threads(wildcards):
    return extraction_threads(wildcards.method)


def model_files(pattern):
    """`pattern` for every fitted model of one seed (the seed stays a wildcard)."""
    return expand(
        pattern, arena=FIT_ARENAS, method=METHODS, k=MODEL_LABELS, allow_missing=True
    )


def arena_model_files(pattern, labels=MODEL_LABELS):
    """`pattern` for every model of one arena (arena and seed stay wildcards)."""
    return expand(pattern, method=METHODS, k=labels, allow_missing=True)


def arena_models(labels=MODEL_LABELS):
    """(method, model label) of every model of one arena, in `arena_model_files` order."""
    return [(method, label) for method in METHODS for label in labels]


# A threshold setting's own files (rules/sensitivity.smk), in a module's layout.
GROUPING_RUN = f"{SENSITIVITY_DIR}/{{setting}}/{RUN}"
GROUPING_LOGS = f"{SENSITIVITY_DIR}/{{setting}}/{RUN_LOGS}"
# What paper_comparison reads beside Table 2, which a threshold setting reuses as it is
# (an inheriting rule that states inputs replaces them whole; named params are merged).
PAPER_COMPARISON_SOURCES = {
    "published": config["report"]["published"],
    "quality": f"{RUN}/tables/clustering_quality.csv",
    "wall_tests": f"{RUN}/tables/wall_tests.csv",
    "place_cells": (
        f"{RUN}/tables/place_cells.csv" if config["analysis"]["enabled"] else []
    ),
}


def grouping_spec(wildcards):
    return source_spatial_encoding(
        SENSITIVITY_CONFIGS[wildcards.setting], wildcards.arena
    )


# A threshold setting's models: the default run's k-means ones (a setting has no other
# clusterings, and a threshold setting changes no `cells` key).
GROUPING_MODEL_LABELS = (
    model_labels(SENSITIVITY_CONFIGS[GROUPING_SETTINGS[0]]) if GROUPING_SETTINGS else []
)


def grouping_table_inputs(wildcards):
    """The setting's Table 2 rows of every k-means model."""
    return expand(
        f"{GROUPING_RUN}/{{arena}}/experiments/spatial_encoding/{{method}}_k{{k}}.csv",
        setting=wildcards.setting,
        seed=wildcards.seed,
        arena=FIT_ARENAS,
        method=METHODS,
        k=GROUPING_MODEL_LABELS,
    )


# Every setting's claims tables, the default run's first, each setting's seeds in order.
SENSITIVITY_RUNS = [DEFAULT_SETTING, *SENSITIVITY_SETTINGS]
SENSITIVITY_CLAIMS = [
    (f"{SENSITIVITY_DIR}/{name}/" if name != DEFAULT_SETTING else "")
    + f"{RUN.format(seed=seed)}/tables/claims.csv"
    for name in SENSITIVITY_RUNS
    for seed in SEEDS
]


def scale_model_files(pattern):
    """`pattern` for every k-means model of the scale study (the seed stays a wildcard)."""
    return expand(
        pattern,
        arena=SCALE_SIZES,
        method=SCALE.get("methods", []),
        k=SCALE.get("k", []),
        allow_missing=True,
    )


# The decoding split the scale study reads: the held-out walk where decoding has one.
SCALE_SPLIT = "held_out_walk" if config["analysis"]["held_out_walk"] else "per_image"


def robustness_design(arena):
    """(the split the query poses come from, the decoder's design): the held-out walk
    against the whole fitted walk where the source has one, else the fitted walk's
    evaluation split against its formation split."""
    if has_held_out_walk(config, arena):
        return "held_out", "held_out_walk"
    return "evaluation", "evaluation"


def robustness_query_walk(wildcards):
    """The folder of the walk the query poses come from (its observations and features/)."""
    if has_held_out_walk(config, wildcards.arena):
        return held_out_walk_dir(wildcards)
    return f"{run_dir(wildcards)}/{wildcards.arena}"


def robustness_walk(wildcards):
    return f"{robustness_query_walk(wildcards)}/observations.parquet"


def perturbed_sets(pattern, methods=None):
    """`pattern` for every perturbation, perturbation by perturbation, and within each for
    every one of `methods` when given: a perturb job's outputs, and an extraction job's
    inputs and outputs in the same order (the arena and seed stay wildcards)."""
    sets = [
        expand(pattern, perturbation=name, allow_missing=True)[0]
        for name in ROBUSTNESS_PERTURBATIONS
    ]
    if methods is None:
        return sets
    return [
        expand(path, method=method, allow_missing=True)[0]
        for path in sets
        for method in methods
    ]


def perturb_settings(wildcards):
    """What a perturb job reads of the config, per perturbation: its strengths, the query
    draw, and the camera, LiDAR and robot a render perturbation renders with."""
    shared = {
        "seed": int(wildcards.seed),
        "stream_name": stream_name(config, wildcards.arena),
        "split": robustness_design(wildcards.arena)[0],
        "n_poses": ROBUSTNESS["n_poses"],
        **{key: config[key] for key in ("camera", "lidar", "robot")},
    }
    return {
        name: dict(shared, strengths=strengths)
        for name, strengths in ROBUSTNESS_PERTURBATIONS.items()
    }


def robustness_inputs(wildcards):
    model = f"{run_dir(wildcards)}/{wildcards.arena}"
    walk = robustness_query_walk(wildcards)
    inputs = {
        "cells": f"{model}/cells/{wildcards.method}_k{wildcards.k}.parquet",
        "database_observations": f"{model}/observations.parquet",
        "database_features": f"{model}/features/{wildcards.method}.parquet",
        "query_observations": f"{walk}/observations.parquet",
        "query_features": f"{walk}/features/{wildcards.method}.parquet",
    }
    for name in ROBUSTNESS_PERTURBATIONS:
        inputs[f"{name}.observations"] = f"{model}/robustness/{name}.parquet"
        inputs[f"{name}.features"] = (
            f"{model}/robustness/{name}.{wildcards.method}.parquet"
        )
    return inputs


def model_robustness_settings(wildcards):
    return {
        "design": robustness_design(wildcards.arena)[1],
        "decoder": config["analysis"]["decoder"],
        "n_shuffles": ROBUSTNESS["n_shuffles"],
        "stream_name": stream_name(config, wildcards.arena),
    }


def clustering_comparison_inputs(wildcards):
    """The seed's Tables 1 and 2, and its place-field, place-cell and decoding tables when
    the analysis runs."""
    names = {"quality": "clustering_quality", "spatial": "spatial_encoding"}
    if config["analysis"]["enabled"]:
        names.update(
            {name: name for name in ("place_fields", "place_cells", "decoding")}
        )
    return {
        key: f"{run_dir(wildcards)}/tables/{name}.csv" for key, name in names.items()
    }


def clustering_claims_inputs(wildcards):
    """Per fitted arena and method: its walk and features, its held-out walk's, and the
    cells of every compared model."""
    run = run_dir(wildcards)
    inputs = {}
    for arena in FIT_ARENAS:
        for method in METHODS:
            key = f"{arena}.{method}"
            inputs[f"{key}.observations"] = f"{run}/{arena}/observations.parquet"
            inputs[f"{key}.features"] = f"{run}/{arena}/features/{method}.parquet"
            if has_held_out_walk(config, arena):
                walk = f"{run}/{arena}/held_out"
                inputs[f"{key}.held_out_observations"] = f"{walk}/observations.parquet"
                inputs[f"{key}.held_out_features"] = f"{walk}/features/{method}.parquet"
            for label in compared_model_labels(config):
                inputs[f"{key}.{label}"] = (
                    f"{run}/{arena}/cells/{method}_k{label}.parquet"
                )
    return inputs


def fit_random_state(wildcards):
    """A fit's seed: k-means keeps its stream ("kmeans"); another clustering has its own."""
    k, clustering = parse_model_label(wildcards.k)
    return integer_seed(
        int(wildcards.seed),
        clustering,
        stream_name(config, wildcards.arena),
        wildcards.method,
        str(k),
    )


def model_file(wildcards, model, suffix):
    """A file of a model (arena, method, k) of this seed, e.g. its cells."""
    return f"{run_dir(wildcards)}/{model['arena']}/{suffix.format(**model)}"


def wall_files(wildcards, name):
    """Probe poses and activations per condition: the paper's probe set (keys
    `<condition>_probes`, `_activations`), the inference set (`inference_...`)."""
    experiment = config["wall_experiments"][name]
    files = {}
    for prefix, key in PROBE_FILES.values():
        probe_set = experiment[key]
        for condition, arena in wall_conditions(experiment).items():
            files[f"{prefix}{condition}_probes"] = probe_render(arena, probe_set)
            model = [experiment[key] for key in ("cells_arena", "method", "k")]
            files[f"{prefix}{condition}_activations"] = probe_activations(
                *model, arena, probe_set
            ).format(seed=wildcards.seed)
    return files


def wall_experiment_inputs(wildcards):
    return wall_files(wildcards, wildcards.experiment)


def all_wall_experiment_inputs(wildcards):
    """Every wall experiment's probe files, keyed `<experiment>.<key>`."""
    return {
        f"{name}.{key}": path
        for name in WALL_EXPERIMENTS
        for key, path in wall_files(wildcards, name).items()
    }


def wall_figure_inputs(wildcards):
    inputs = all_wall_experiment_inputs(wildcards)
    for name in WALL_EXPERIMENTS:
        inputs[f"{name}.values"] = (
            f"{run_dir(wildcards)}/experiments/walls/{name}.values.parquet"
        )
        experiment = config["wall_experiments"][name]
        for condition, arena in wall_conditions(experiment).items():
            inputs[f"{name}.{condition}_arena"] = source_arena_file(config, arena)
    return inputs


def experiments_of_model(wildcards):
    """Wall experiments formed with this model, and the arena of their primary condition."""
    return {
        name: e[primary_condition(e)]
        for name, e in config["wall_experiments"].items()
        if (e["cells_arena"], e["method"], str(e["k"]))
        == (wildcards.arena, wildcards.method, wildcards.k)
    }


def held_out_walk_dir(wildcards):
    """Where a source's held-out walk lives (its observations and features/)."""
    return f"{run_dir(wildcards)}/{wildcards.arena}/held_out"


def held_out_inputs(wildcards):
    """The held-out walk of this model's arena, when the config asks for it."""
    if not has_held_out_walk(config, wildcards.arena):
        return {}
    walk = held_out_walk_dir(wildcards)
    return {
        "held_out_observations": f"{walk}/observations.parquet",
        "held_out_features": f"{walk}/features/{wildcards.method}.parquet",
    }


def raw_decoding_inputs(wildcards):
    model = f"{run_dir(wildcards)}/{wildcards.arena}"
    return {
        "observations": f"{model}/observations.parquet",
        "features": f"{model}/features/{wildcards.method}.parquet",
        **held_out_inputs(wildcards),
    }


def analysis_inputs(wildcards):
    model = f"{run_dir(wildcards)}/{wildcards.arena}"
    inputs = {
        "observations": f"{model}/observations.parquet",
        "features": f"{model}/features/{wildcards.method}.parquet",
        "cells": f"{model}/cells/{wildcards.method}_k{wildcards.k}.parquet",
        "groups": f"{model}/experiments/spatial_groups.parquet",
    }
    inputs.update(held_out_inputs(wildcards))
    for name, arena in experiments_of_model(wildcards).items():
        probe_set = config["wall_experiments"][name]["inference_probe_set"]
        inputs[f"{name}.probes"] = probe_render(arena, probe_set)
        inputs[f"{name}.features"] = probe_render(arena, probe_set, wildcards.method)
    return inputs


# Tables of one seed that the replicate summary turns into mean and 95 % CI across
# seeds: name -> the columns that identify a row.
SUMMARY_KEYS = {
    "coverage": ["arena"],
    "clustering_quality": ["arena", "method", "k"],
    "spatial_encoding": ["arena", "method", "k", "grouping", "metric", "pairs"],
    "wall_tests": [
        "experiment",
        "probe_set",
        "probe_role",
        "condition",
        "primary",
        "metric",
        "test",
    ],
    "paper_vs_run_table1": ["arena", "method", "k", "metric", "paper"],
    "paper_vs_run_table2": ["arena", "method", "k", "grouping", "metric", "paper"],
    "paper_vs_run_wall_tests": [
        "experiment",
        "metric",
        "paper_t",
        "paper_p",
        "paper_implied_df",
        "paper_d",
        "condition",
        "test",
    ],
}
ANALYSIS_SUMMARY_KEYS = {
    "place_fields": ["arena", "method", "k"],
    "decoding": ["arena", "method", "k", "split", "decoder"],
    "sparsity": ["arena", "method", "k", "variant"],
    "place_cells": ["arena", "method", "k", "variant"],
    "remapping": ["experiment", "cells_arena", "method", "k", "probe_set", "side"],
}


# The tables with a row per model, which gain the clustering column (the paper's
# comparisons keep the k-means rows only).
MODEL_TABLES = (
    "clustering_quality",
    "spatial_encoding",
    "place_fields",
    "decoding",
    "sparsity",
    "place_cells",
)


def summary_keys():
    """The per-seed tables summarised across seeds and their key columns; with other
    clusterings, a model is also named by its clustering, and their comparison is one more.
    """
    keys = {**SUMMARY_KEYS}
    if config["analysis"]["enabled"]:
        keys.update(ANALYSIS_SUMMARY_KEYS)
    if CLUSTERINGS_COMPARED:
        keys = {
            name: with_clustering_key(columns) if name in MODEL_TABLES else columns
            for name, columns in keys.items()
        }
        keys["clusterings"] = model_key()
    if ROBUSTNESS_PERTURBATIONS:
        keys["robustness"] = [*model_key(), "perturbation", "strength"]
    if SCALE:
        keys["scale"] = ["arena", "method", "k"]
    return keys


def study_claim_keys():
    """The opt-in studies' per-seed claims tables summarised across seeds, and their keys."""
    keys = {}
    if CLUSTERINGS_COMPARED and config["analysis"]["enabled"]:
        keys["clustering_claims"] = [*model_key(), "baseline", "split"]
    if ROBUSTNESS_PERTURBATIONS:
        keys["robustness_claims"] = [*model_key(), "perturbation"]
    return keys


def model_key():
    """The columns that name a model in a table: its clustering too when others are fitted."""
    model = ["arena", "method", "k"]
    return with_clustering_key(model) if CLUSTERINGS_COMPARED else model


def with_clustering_key(columns):
    """A table's key columns with `clustering` after `k`."""
    at = columns.index("k") + 1
    return [*columns[:at], "clustering", *columns[at:]]


def seed_targets():
    """Everything one seed's branch produces (the seed stays a wildcard)."""
    targets = expand(
        f"{RUN}/{{arena}}/observations.parquet",
        arena=config["arenas"],
        allow_missing=True,
    )
    targets += model_files(
        f"{RUN}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet"
    )
    targets += [f"{RUN}/tables/{name}.csv" for name in summary_keys()]
    targets += [
        f"{RUN}/tables/claims.csv",
        f"{RUN}/tables/run_info.csv",
        f"{RUN}/tables/paper_df_inference.csv",
        f"{RUN}/figures/clustering_quality.png",
        f"{RUN}/figures/coverage.png",
        f"{RUN}/figures/spatial_grouping.png",
        f"{RUN}/figures/activation_example.png",
        f"{RUN}/figures/pipeline.png",
    ]
    if CLUSTERINGS_COMPARED:
        targets.append(f"{RUN}/figures/clusterings.png")
        if config["analysis"]["enabled"]:
            targets.append(f"{RUN}/tables/clustering_claims.csv")
    if ROBUSTNESS_PERTURBATIONS:
        targets += [
            f"{RUN}/tables/robustness_claims.csv",
            f"{RUN}/figures/robustness.png",
        ]
    if SCALE:
        targets += [f"{RUN}/tables/scale_fit.csv", f"{RUN}/figures/scale.png"]
    if WALL_EXPERIMENTS:
        targets += [
            f"{RUN}/figures/walls/{name}.png"
            for name in (
                "probe_positions",
                "walls_matrices",
                "removal_matrices",
                "boxplots",
            )
        ]
    targets += expand(
        f"{RUN}/figures/arena_views/{{arena}}.png",
        arena=config["arenas"],
        allow_missing=True,
    )
    if config["analysis"]["enabled"]:
        targets.append(f"{RUN}/figures/place_fields/gallery.png")
        targets.append(f"{RUN}/figures/place_fields/ideal_vs_vpce.png")
        targets.append(f"{RUN}/tables/place_cells_vs_ca1.csv")
    if config["export"]["nwb"]:
        targets += model_files(f"{RUN}/{{arena}}/nwb/{{method}}_k{{k}}.nwb")
    return targets


def all_targets():
    targets = [t for seed in SEEDS for t in expand(seed_targets(), seed=seed)]
    targets += [probe_render(arena, probe_set) for arena, probe_set in PROBE_RENDERS]
    targets += expand(f"{RESULTS}/figures/arenas/{{arena}}.png", arena=DRAWN_ARENAS)
    targets += [f"{RESULTS}/tables/{name}.csv" for name in summary_keys()]
    targets += [f"{RESULTS}/tables/claims.csv", f"{RESULTS}/tables/run_info.csv"]
    targets += [f"{RESULTS}/tables/{name}.csv" for name in study_claim_keys()]
    if SENSITIVITY_SETTINGS:
        targets += [
            f"{RESULTS}/tables/sensitivity_claims.csv",
            f"{RESULTS}/figures/sensitivity.png",
        ]
    if SCALE:
        targets += [
            f"{RESULTS}/tables/scale_relation.csv",
            f"{RESULTS}/figures/scale_relation.png",
        ]
    return targets
