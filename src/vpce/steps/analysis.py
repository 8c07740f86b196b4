"""Steps of `rules/analysis.smk`: per model, place-field statistics, decoding against
baselines and sparsity; remapping across wall changes; the tables over every model."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from vpce.analysis.decoding import (
    DecoderSpec,
    Split,
    decoding_with_baselines,
    evaluate_split,
    held_out_walk_split,
    per_image_split,
    pool_walks,
    query_position_errors,
    random_centroid_control,
    stop_blocks_split,
)
from vpce.analysis.ideal_cells import ideal_place_cells, width_of_field
from vpce.analysis.place_cell_classification import PlaceCellCriteria, ca1_comparison, classification_table
from vpce.analysis.place_fields import (
    RateMapSpec,
    cell_statistics,
    ensemble_summary,
    field_statistics,
    rate_maps,
    sparsity,
    spatial_information,
)
from vpce.analysis.remapping import REMAPPING_COLUMNS
from vpce.analysis.remapping import remapping as remapping_table
from vpce.config import parse_model_label
from vpce.encoding.clusterings import KMEANS
from vpce.io import frame_table, read_aligned_vectors, read_metadata, read_vectors, write_csv, write_table
from vpce.seeds import stream
from vpce.steps.files import (
    files_under,
    kmeans_rows,
    load_model,
    model_columns,
    model_key_columns,
    probe_activations,
    read_cells,
    read_model,
    read_poses,
    read_yaml,
    with_clustering_column,
)
from vpce.world.arena import optional_arena


def decoder_spec(settings: dict) -> DecoderSpec:
    return DecoderSpec(**{**settings, "recall_radii_m": tuple(settings["recall_radii_m"])})


def model_rng(model: dict, purpose: str, stream_name: str):
    """A model's stream for `purpose`, keyed by its source's `stream_name` (its arena's name
    unless a dataset says otherwise), method and k."""
    return stream(model["seed"], purpose, stream_name, model["method"], str(model["k"]))


def place_field_table(data, settings: dict, rng, activations=None) -> pd.DataFrame:
    """Per-cell rate-map statistics over every observation of the arena (both splits), of
    the model's dense activations or of `activations` (a sparsity variant's)."""
    poses = data.poses
    return cell_statistics(
        poses["x"].to_numpy(),
        poses["y"].to_numpy(),
        poses["heading"].to_numpy(),
        poses["obs_id"].to_numpy(),
        data.activations if activations is None else activations,
        RateMapSpec(**settings["rate_maps"]),
        n_shuffles=settings["n_shuffles"],
        rng=rng,
        threshold_fraction=settings["field_threshold_fraction"],
        min_bins=settings["field_min_bins"],
        shuffle_mode=settings["shuffle_mode"],
        convention=settings["conventions"],
    )


def analyse_model(files: dict, model: dict, settings: dict, experiments: dict, stream_name: str, outputs: dict) -> None:
    """One model (`model`: arena, method, k, seed): its place fields, decoding and sparsity tables.

    `files` holds the model's observations, features, cells and spatial groups, and the
    inference probes and their features of each wall experiment in `experiments`
    (keys `<name>.probes`, `<name>.features`).
    """
    from vpce.analysis.sparsity import sparsity_rows  # scikit-learn and scipy.stats: this job's only

    decoder = decoder_spec(settings["decoder"])
    data = load_model(files["observations"], files["features"], files["cells"])
    cells = place_field_table(data, settings, model_rng(model, "shuffles", stream_name))
    write_table(
        outputs["place_fields"],
        frame_table(
            cells,
            {
                "kind": "place_fields",
                "model": model,
                "conventions": settings["conventions"],
                "rate_maps": settings["rate_maps"],
            },
        ),
    )
    write_table(
        outputs["variant_fields"],
        frame_table(
            variant_field_table(data, model, settings, stream_name), {"kind": "variant_fields", "model": model}
        ),
    )

    held_out = read_held_out_walk(files) if "held_out_features" in files else None
    splits = decoding_splits(data.poses, settings, len(held_out[1]) if held_out else 0)
    decoding = pd.DataFrame(
        decoding_with_baselines(
            data,
            splits,
            decoder,
            model_rng(model, "decoding", stream_name),
            {split.name: model_rng(model, f"decoding_chance:{split.name}", stream_name) for split in splits},
            held_out,
        )
    )
    write_csv(outputs["decoding"], decoding.assign(**model_columns(model)))

    wall_probes = {}
    for name in experiments:
        probes = read_poses(files[f"{name}.probes"], ["obs_id", "stop", "x", "y", "heading", "side"])
        _, probe_features = read_vectors(files[f"{name}.features"], "feature")
        wall_probes[name] = (probes, probe_features)
    groups = pq.read_table(files["groups"]).to_pandas()
    sparsity = pd.DataFrame(
        sparsity_rows(
            data,
            settings["sparsity_variants"],
            groups,
            decoder,
            wall_probes,
            model_rng(model, "sparsity_permutation", stream_name),
        )
    )
    write_csv(outputs["sparsity"], sparsity.assign(**model_columns(model)))


def variant_field_table(data, model: dict, settings: dict, stream_name: str) -> pd.DataFrame:
    """Per-cell rate-map statistics of every sparse variant's activations (columns
    `variant` and `mechanism`, its `sparsity` option, first), each variant its own shuffle stream; the place-cell
    criteria are applied to them, and to the dense cells', by `analysis_tables`."""
    from vpce.analysis.sparsity import variant_cells

    tables = []
    for variant in settings["sparsity_variants"]:
        if variant["sparsity"] != "none":
            activations = variant_cells(data.cells, variant).apply_sparsity(data.activations)
            cells = place_field_table(
                data, settings, model_rng(model, f"shuffles:{variant['name']}", stream_name), activations
            )
            cells.insert(0, "mechanism", variant["sparsity"])
            cells.insert(0, "variant", variant["name"])
            tables.append(cells)
    return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=["variant", "mechanism"])


def read_held_out_walk(files: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(features, xy, heading) of the held-out walk, aligned by obs_id."""
    poses = read_poses(files["held_out_observations"], ["obs_id", "x", "y", "heading", "split"])
    features = read_aligned_vectors(files["held_out_features"], "feature", poses, files["held_out_observations"])
    return features, poses[["x", "y"]].to_numpy(), poses["heading"].to_numpy()


def decoding_splits(poses: pd.DataFrame, settings: dict, n_held_out: int) -> list[Split]:
    """The paper's per-image split, blocks of consecutive stops, and the held-out walk when
    there is one (its rows follow the fitted walk's)."""
    splits = [per_image_split(poses["split"]), stop_blocks_split(poses["stop"], settings["stop_blocks"])]
    if n_held_out:
        splits.append(held_out_walk_split(len(poses), n_held_out))
    return splits


def decode_raw_features(files: dict, settings: dict, source: dict, output: str) -> None:
    """The decoder on the raw features, for every split: what the place-cell code keeps or
    loses. `source`: the arena and method, recorded in the rows."""
    poses = read_poses(files["observations"], ["obs_id", "stop", "x", "y", "heading", "split"])
    features = read_aligned_vectors(files["features"], "feature", poses, files["observations"])
    held_out = read_held_out_walk(files) if "held_out_features" in files else None
    features, xy, heading = pool_walks(features, poses[["x", "y"]].to_numpy(), poses["heading"].to_numpy(), held_out)
    spec = decoder_spec(settings["decoder"])
    rows = [
        {"split": split.name, "decoder": "raw_features", **evaluate_split(features, xy, heading, split, spec)}
        for split in decoding_splits(poses, settings, len(held_out[1]) if held_out else 0)
    ]
    write_csv(output, pd.DataFrame(rows).assign(**source))


# What a remapping row rests on besides the experiment: the model whose cells encode both
# conditions and the probe set they are rendered at, read from the files' own metadata.
REMAPPING_SOURCE = ["experiment", "cells_arena", "method", "k", "probe_set"]


def remapping(experiment: str, files: dict, output: str) -> None:
    before_probes, _, before = probe_activations(files["before_probes"], files["before_activations"])
    after_probes, _, after = probe_activations(files["after_probes"], files["after_activations"])
    table = remapping_table(before_probes, before, after_probes, after)
    model, probe_set = read_model(files["before_activations"]), read_metadata(files["before_probes"])["probe_set"]
    source = [experiment, model["arena"], model["method"], model["k"], probe_set]
    for position, (column, value) in enumerate(zip(REMAPPING_SOURCE, source, strict=True)):
        table.insert(position, column, value)
    write_csv(output, table)


def place_field_summaries(place_field_files: list[str]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every model's per-cell statistics in one table, and a summary row per model; each
    file is labelled by the model its own metadata names."""
    models = [model_columns(read_model(path)) for path in place_field_files]
    if len({tuple(model.values()) for model in models}) < len(models):
        raise ValueError(f"place-field files of the same model: {models}")
    per_cell = with_clustering_column(
        pd.concat(
            [
                pq.read_table(path).to_pandas().assign(**model)
                for path, model in zip(place_field_files, models, strict=True)
            ],
            ignore_index=True,
        )
    )
    key = model_key_columns(per_cell)
    summary = pd.DataFrame(
        [
            {**dict(zip(key, values, strict=True)), **ensemble_summary(rows)}
            for values, rows in per_cell.groupby(key, sort=False)
        ]
    )
    return per_cell, summary


def analysis_tables(inputs: dict, outputs: dict, place_cell_criteria: dict, dense_variant: str) -> None:
    """The beyond-the-paper tables over every model, and their figures. Each per-model file
    says which model it is of (its metadata, or its arena, method and k columns). The
    place-cell criteria (`analysis.place_cell_criteria`) are applied here, so that changing
    one reruns this job only; the dense cells are named `dense_variant`."""
    from vpce.figures import decoding_figure, place_field_statistics_figure, save_figure

    per_cell, summary = place_field_summaries(inputs["place_fields"])
    write_csv(outputs["place_fields"], summary)
    variants = [
        pq.read_table(path).to_pandas().assign(**model_columns(read_model(path))) for path in inputs["variant_fields"]
    ]
    place_cells = classification_table(
        per_cell,
        with_clustering_column(pd.concat(variants, ignore_index=True)),
        PlaceCellCriteria(**place_cell_criteria),
        dense_variant,
        model_key_columns(per_cell),
    )
    write_csv(outputs["place_cells"], place_cells)
    decoding = pd.concat([pd.read_csv(p) for p in [*inputs["decoding"], *inputs["raw"]]], ignore_index=True)
    decoding = with_clustering_column(decoding)
    write_csv(outputs["decoding"], decoding)
    sparsity = with_clustering_column(pd.concat([pd.read_csv(p) for p in inputs["sparsity"]], ignore_index=True))
    write_csv(outputs["sparsity"], sparsity)
    facts = read_yaml(inputs["literature"])["facts"]
    write_csv(outputs["place_cells_vs_ca1"], ca1_comparison(place_cells, facts, model_key_columns(place_cells)))
    remapping_tables = [pd.read_csv(p) for p in inputs["remapping"]]
    no_change = pd.DataFrame(columns=[*REMAPPING_SOURCE, *REMAPPING_COLUMNS])  # header only, for the summaries
    write_csv(outputs["remapping"], pd.concat(remapping_tables, ignore_index=True) if remapping_tables else no_change)
    # The figures run over k: the k-means models' (other clusterings have their own figure).
    save_figure(place_field_statistics_figure(kmeans_rows(per_cell)), outputs["statistics_figure"])
    save_figure(decoding_figure(kmeans_rows(decoding)), outputs["decoding_figure"])


def place_field_gallery(arena_file: str | None, files: dict, settings: dict, model: dict, outputs: dict) -> None:
    """Rate maps of the best, median and worst cells of one model, by spatial information;
    and the best cell beside an ideal RatInABox place cell at its peak, of the width that
    gives the same field area, sampled on the same walk through the same pipeline."""
    from vpce.figures import ideal_comparison_figure, save_figure
    from vpce.figures import place_field_gallery as gallery_figure

    data = load_model(files["observations"], files["features"], files["cells"])
    spec = RateMapSpec(**settings["rate_maps"])
    x, y = data.poses["x"].to_numpy(), data.poses["y"].to_numpy()
    maps, occupancy = rate_maps(x, y, data.activations, spec)
    cells = pq.read_table(files["place_fields"]).to_pandas()
    arena = optional_arena(arena_file)
    title = f"{model['arena']} arena, {model['method']} features, k = {model['k']}"
    save_figure(gallery_figure(arena, maps, spec, cells, title), outputs["gallery"])

    # The ideal cell's environment: the arena's perimeter, or for a recording without an
    # arena file the smallest box around its walk.
    if arena is not None:
        boundary = arena.perimeter.vertices()
    else:
        (x0, y0), (x1, y1) = np.min(np.column_stack([x, y]), axis=0), np.max(np.column_stack([x, y]), axis=0)
        boundary = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    best = cells.sort_values("spatial_information", ascending=False, na_position="last").iloc[0]
    threshold = settings["field_threshold_fraction"]
    area = max(float(best["largest_field_area_m2"]), spec.bin_size_m**2)
    width = width_of_field(area, threshold)
    ideal = ideal_place_cells(np.column_stack([x, y]), [[best["peak_x_m"], best["peak_y_m"]]], width, boundary)
    ideal_maps, _ = rate_maps(x, y, ideal, spec)

    def label(name, information, sparseness, largest_field_m2):
        return f"{name}\nSI {information:.3f} bits, sparsity {sparseness:.2f}, largest field {largest_field_m2:.2f} m2"

    ideal_fields = field_statistics(ideal_maps, spec, threshold, settings["field_min_bins"])
    ideal_label = label(
        f"ideal place cell (RatInABox), width {width:.2f} m",
        spatial_information(ideal_maps, occupancy, settings["conventions"])[0],
        sparsity(ideal_maps, occupancy)[0],
        float(ideal_fields["largest_field_area_m2"].iloc[0]),
    )
    cell = int(best["cell"])  # its statistics are the place-field table's
    cell_label = label(
        f"VPCE cell {cell} (highest SI)",
        best["spatial_information"],
        best["sparsity"],
        float(best["largest_field_area_m2"]),
    )
    panels = [(ideal_label, ideal_maps[0]), (cell_label, maps[cell])]
    save_figure(ideal_comparison_figure(arena, panels, spec, title), outputs["ideal_comparison"])


def clustering_claims(
    files: dict, labels: list[str], seed: int, decoders: dict, stream_names: dict, output: str
) -> None:
    """Every other clustering against the k-means cells of its k, and every compared model
    against the random-centroid control, on the decoder's queries of the held-out walk (the
    per-image split without one): paired tests over the query walk's stops
    (`vpce.analysis.clusterings`). `files`: per arena and method (`<arena>.<method>.`) its
    walk's `observations` and `features`, its held-out walk's when there is one, and the
    cells of each model label; `decoders` and `stream_names` per arena."""
    from vpce.analysis.clusterings import clustering_claims as claims_table

    sources = sorted({key.rsplit(".", 1)[0] for key in files if key.endswith(".observations")})
    rows = []
    for source in sources:
        arena, method = source.split(".")
        walk = files_under(files, source)
        model = {"seed": seed, "method": method}
        for row in _source_claims(walk, labels, decoder_spec(decoders[arena]), model, stream_names[arena]):
            rows.append({"arena": arena, "method": method} | row)
    write_csv(output, claims_table(pd.DataFrame(rows)))


def _source_claims(walk: dict, labels: list[str], decoder, model: dict, stream_name: str):
    """One arena and method's paired tests, k by k (`model`: its seed and method)."""
    from vpce.analysis.clusterings import paired_decoding_test

    poses = read_poses(walk["observations"], ["obs_id", "stop", "x", "y", "heading", "split"])
    features = read_aligned_vectors(walk["features"], "feature", poses, walk["observations"])
    pool, pool_xy, pool_heading, stops, split = _query_design(walk, poses, features)
    formation = features[poses["split"].to_numpy() == "formation"]

    def errors_of(cells):
        return query_position_errors(cells.transform(pool), pool_xy, pool_heading, split, decoder)

    for k in sorted({parse_model_label(label)[0] for label in labels}):
        kmeans_cells = read_cells(walk[str(k)])
        errors, queries = errors_of(kmeans_cells)
        by_code = {KMEANS: errors}
        for label in labels:
            label_k, clustering = parse_model_label(label)
            if label_k == k and clustering != KMEANS:
                by_code[clustering] = errors_of(read_cells(walk[label]))[0]
        # The control as analyse_model draws it: its first draw of the stream keyed by k.
        rng = model_rng(model | {"k": k}, "decoding", stream_name)
        control_errors = errors_of(random_centroid_control(kmeans_cells, formation, rng))[0]
        for clustering, code_errors in by_code.items():
            baselines = [("random_centroids", control_errors)]
            if clustering != KMEANS:
                baselines.insert(0, (KMEANS, errors))
            for baseline, baseline_errors in baselines:
                test = paired_decoding_test(code_errors, baseline_errors, stops[queries])
                yield {"k": k, "clustering": clustering, "baseline": baseline, "split": split.name} | test


def _query_design(walk: dict, poses: pd.DataFrame, features: np.ndarray):
    """The decoder's pool (features, xy, heading: the fitted walk, then the held-out walk's
    rows when there is one), each pool row's stop, and the split whose queries are tested."""
    xy, heading, stops = poses[["x", "y"]].to_numpy(), poses["heading"].to_numpy(), poses["stop"].to_numpy()
    if "held_out_observations" not in walk:
        return features, xy, heading, stops, per_image_split(poses["split"])
    held_out = read_held_out_walk(walk)
    # Stop numbers of the two walks overlap; the split's queries are all of the held-out walk.
    stops = np.concatenate([stops, read_poses(walk["held_out_observations"], ["stop"])["stop"].to_numpy()])
    return (*pool_walks(features, xy, heading, held_out), stops, held_out_walk_split(len(poses), len(held_out[1])))
