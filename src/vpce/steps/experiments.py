"""Steps of `rules/experiments.smk`: the paper's spatial-encoding groups and Table 2, the
wall experiments' similarities and tests, and their figures. The wall statistics (scipy's)
and matplotlib are imported by the steps that use them (see `vpce.steps`)."""

from __future__ import annotations

import logging

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from vpce.analysis.experiments import GroupingSpec, draw_groups, group_matrices, side_matrices, spatial_encoding
from vpce.config import PROBE_FILES, primary_condition, wall_conditions
from vpce.io import frame_table, read_metadata, write_csv, write_table
from vpce.seeds import stream
from vpce.steps.files import (
    evaluation_poses,
    files_under,
    probe_activations,
    read_activations,
    read_model,
    read_poses,
    read_yaml,
    with_clustering_column,
    with_model_columns_first,
)
from vpce.world.arena import load_arena, optional_arena
from vpce.world.headings import HEADING_STEP

log = logging.getLogger("vpce.steps.experiments")


def spatial_groups(observations_file: str, spec: dict, seed: int, arena: str, stream_name: str) -> pa.Table:
    """The paper's 200 references and their groups; the same for every method and k of an
    arena. The references are drawn from the stream keyed by `stream_name` (the arena's)."""
    groups, summary = draw_groups(
        evaluation_poses(observations_file), GroupingSpec(**spec), stream(seed, "references", stream_name)
    )
    log.info("spatial groups of %s: %s", arena, summary)
    if summary["n_references_used"] == 0:
        raise ValueError(
            f"arena {arena!r}: none of {summary['n_references_drawn']} Table 2 references has "
            f"{spec['group_size']} members in every grouping (references lacking each: "
            f"{summary['skipped_by_grouping']}); the walk is too short or the spatial_encoding thresholds too strict"
        )
    return frame_table(groups, {"kind": "spatial_groups", "arena": arena, "seed": seed, "spec": spec, **summary})


def draw_spatial_groups(
    observations_file: str, spec: dict, seed: int, arena: str, stream_name: str, output: str
) -> None:
    write_table(output, spatial_groups(observations_file, spec, seed, arena, stream_name))


def spatial_encoding_tables(groups_file: str, models: list[tuple[dict, str, str]]) -> None:
    """Table 2 rows of each (model, activations file, output) of one arena, on the arena's
    groups (`model`: its arena, method and k, and its clustering if not k-means): one job for
    its models, as each takes about a job's start-up."""
    groups = pq.read_table(groups_file).to_pandas()
    for model, activations_file, output in models:
        rows = spatial_encoding(groups, *read_activations(activations_file))
        write_csv(output, with_model_columns_first(rows, model))


def concat_tables(tables: list[str], output: str) -> None:
    """Per-model tables in one (a clustering column when any model has one)."""
    write_csv(output, with_clustering_column(pd.concat([pd.read_csv(path) for path in tables], ignore_index=True)))


def grouping_figure_data(groups_file: str, activations_file: str, observations_file: str):
    """The first used reference: its pose, its groups' poses and member-by-member matrices."""
    groups = pq.read_table(groups_file).to_pandas()
    if groups.empty:
        raise ValueError(f"{groups_file}: no reference had enough candidates for every group")
    poses = read_poses(observations_file, ["obs_id", "x", "y", "theta"]).set_index("obs_id")
    obs_ids, activations = read_activations(activations_file)
    reference = int(groups["reference"].iloc[0])
    members = groups[groups["reference"] == reference]
    group_poses = {
        grouping: poses.loc[rows["member"]].reset_index() for grouping, rows in members.groupby("grouping", sort=False)
    }
    return poses.loc[reference], group_poses, group_matrices(groups, reference, obs_ids, activations)


def grouping_figure(
    arena_file: str | None, groups_file: str, activations_file: str, observations_file: str, output: str
) -> None:
    from vpce.figures import grouping_figure as draw_grouping_figure
    from vpce.figures import save_figure

    reference, group_poses, matrices = grouping_figure_data(groups_file, activations_file, observations_file)
    model = read_model(activations_file)
    title = f"{model['arena']} arena, {model['method']} features, k = {model['k']}: one reference and its groups"
    save_figure(draw_grouping_figure(optional_arena(arena_file), reference, group_poses, matrices, title), output)


def wall_experiment(name: str, experiment: dict, files: dict, seed: int, values_output: str, tests_output: str) -> None:
    """Read one experiment's probes and activations (keys `<prefix><condition>_probes` and
    `_activations`, prefix per probe role) and write its pair values and tests."""
    from vpce.analysis.wall_statistics import PROBE_ROLES
    from vpce.analysis.wall_statistics import wall_experiment as wall_experiment_tables

    observed, probe_sets = {}, {}
    for role in PROBE_ROLES:
        prefix, _ = PROBE_FILES[role]
        observed[role] = {
            condition: probe_activations(
                files[f"{prefix}{condition}_probes"], files[f"{prefix}{condition}_activations"]
            )
            for condition in wall_conditions(experiment)
        }
        probe_sets[role] = read_metadata(files[f"{prefix}before_probes"])["probe_set"]
    cells = f"{experiment['cells_arena']}/{experiment['method']}_k{experiment['k']}"
    sources = {condition: f"{cells} in {arena}" for condition, arena in wall_conditions(experiment).items()}
    values, tests = wall_experiment_tables(name, observed, probe_sets, primary_condition(experiment), seed, sources)
    write_table(values_output, frame_table(values, {"kind": "wall_values", "experiment": name, "seed": seed}))
    write_csv(tests_output, tests)


def wall_experiments(
    experiments: dict, files: dict, seed: int, values_outputs: list[str], tests_outputs: list[str]
) -> None:
    """Every wall experiment in turn (files keyed `<experiment>.<key>`, the keys of
    `wall_experiment`): all of them in one job, as each takes about a job's start-up."""
    for name, values_output, tests_output in zip(experiments, values_outputs, tests_outputs, strict=True):
        wall_experiment(name, experiments[name], files_under(files, name), seed, values_output, tests_output)


def wall_tests_table(tests_files: list[str], published_file: str, output: str) -> None:
    """Every wall experiment's tests, with the paper's effects (`published_file`) beside them;
    a config without wall experiments gets the table's header only."""
    from vpce.analysis.claims import with_paper_effects
    from vpce.analysis.wall_statistics import EXPERIMENT_TEST_COLUMNS

    if tests_files:
        tests = pd.concat([pd.read_csv(path) for path in tests_files], ignore_index=True)
    else:
        tests = pd.DataFrame(columns=EXPERIMENT_TEST_COLUMNS)
    write_csv(output, with_paper_effects(tests, read_yaml(published_file)))


def wall_figure_data(inputs: dict, experiments: dict, figures: dict) -> dict:
    """Everything the wall figures draw, from the experiments' own files."""

    def condition_data(name, condition):
        probes, obs_ids, activations = probe_activations(
            inputs[f"{name}.{condition}_probes"], inputs[f"{name}.{condition}_activations"]
        )
        return load_arena(inputs[f"{name}.{condition}_arena"]), probes, obs_ids, activations

    positions, values = [], []
    for name, experiment in experiments.items():
        for condition in wall_conditions(experiment):
            arena, probes, _, _ = condition_data(name, condition)
            dense = read_poses(inputs[f"{name}.inference_{condition}_probes"], ["stop", "x", "y", "side"])
            sets = {experiment["probe_set"]: probes, experiment["inference_probe_set"]: dense}
            positions.append((f"{name}: {condition} ({arena.name})", arena, sets))
        experiment_values = pq.read_table(inputs[f"{name}.values"]).to_pandas()
        shown = (experiment_values["condition"] == primary_condition(experiment)) & (
            experiment_values["probe_set"] == experiment["probe_set"]
        )
        values.append(experiment_values[shown].assign(experiment=name))

    def matrix_row(name, condition, heading):
        arena, probes, obs_ids, activations = condition_data(name, condition)
        rows, matrices = side_matrices(probes, obs_ids, activations, heading)
        title = f"{name}: {condition} ({arena.name}), theta = {heading * HEADING_STEP:.2f}"
        return title, arena, rows, matrices

    matrices_spec, before_after = figures["matrices"], figures["before_after"]
    walls_name = matrices_spec["experiment"]
    walls_condition = primary_condition(experiments[walls_name])
    return {
        "positions": positions,
        "matrices": [matrix_row(walls_name, walls_condition, h) for h in matrices_spec["headings"]],
        "before_after": [
            matrix_row(before_after["experiment"], condition, before_after["heading"])
            for condition in ("before", "after")
        ],
        "values": pd.concat(values, ignore_index=True),
    }


def wall_figures(inputs: dict, experiments: dict, figures: dict, outputs: dict) -> None:
    """`outputs`: paths of the figures `positions`, `matrices`, `removal` and `boxplots`."""
    from vpce.figures import probe_positions_figure, save_figure, side_boxplots_figure, side_matrices_figure

    data = wall_figure_data(inputs, experiments, figures)
    save_figure(probe_positions_figure(data["positions"]), outputs["positions"])
    save_figure(side_matrices_figure(data["matrices"]), outputs["matrices"])
    save_figure(side_matrices_figure(data["before_after"]), outputs["removal"])
    save_figure(side_boxplots_figure(data["values"]), outputs["boxplots"])
