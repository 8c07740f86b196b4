rule analyse_model:
    """Beyond the paper, one model: place-field statistics, decoding with baselines, sparsity."""
    input:
        unpack(analysis_inputs),
    output:
        place_fields=f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.place_fields.parquet",
        decoding=f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.decoding.csv",
        sparsity=f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.sparsity.csv",
        variant_fields=f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.variant_fields.parquet",
    log:
        f"{RUN_LOGS}/analyse_model/{{arena}}.{{method}}_k{{k}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/analyse_model/{{arena}}.{{method}}_k{{k}}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        analysis=analysis_settings,
        experiments=lambda wildcards: experiments_of_model(wildcards),
        stream_name=lambda wildcards: stream_name(config, wildcards.arena),
    script:
        "../scripts/analyse_model.py"


rule decode_raw_features:
    """The decoder on raw features, the no-place-cell baseline."""
    input:
        unpack(raw_decoding_inputs),
    output:
        f"{RUN}/{{arena}}/analysis/{{method}}_raw.decoding.csv",
    log:
        f"{RUN_LOGS}/decode_raw_features/{{arena}}.{{method}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/decode_raw_features/{{arena}}.{{method}}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    params:
        analysis=analysis_settings,
    script:
        "../scripts/decode_raw_features.py"


rule remapping:
    """Population-vector correlation and rate remapping across a wall change (same poses)."""
    input:
        unpack(wall_experiment_inputs),
    output:
        f"{RUN}/experiments/walls/{{experiment}}.remapping.csv",
    log:
        f"{RUN_LOGS}/remapping/{{experiment}}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/remapping.py"


rule analysis_tables:
    """Place-field, decoding, sparsity and remapping tables over every model, and their figures."""
    input:
        place_fields=model_files(
            f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.place_fields.parquet"
        ),
        decoding=model_files(f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.decoding.csv"),
        sparsity=model_files(f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.sparsity.csv"),
        variant_fields=model_files(
            f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.variant_fields.parquet"
        ),
        literature=config["report"]["ca1_literature"],
        raw=expand(
            f"{RUN}/{{arena}}/analysis/{{method}}_raw.decoding.csv",
            arena=[] if SETTING_RUN else FIT_ARENAS,
            method=METHODS,
            allow_missing=True,
        ),
        remapping=expand(
            f"{RUN}/experiments/walls/{{experiment}}.remapping.csv",
            experiment=[] if SETTING_RUN else CHANGE_EXPERIMENTS,
            allow_missing=True,
        ),
    output:
        place_fields=report(
            f"{RUN}/tables/place_fields.csv",
            caption="../report/place_fields_table.rst",
            category="Beyond the paper",
        ),
        decoding=report(
            f"{RUN}/tables/decoding.csv",
            caption="../report/decoding_table.rst",
            category="Beyond the paper",
        ),
        sparsity=report(
            f"{RUN}/tables/sparsity.csv",
            caption="../report/sparsity_table.rst",
            category="Beyond the paper",
        ),
        place_cells=report(
            f"{RUN}/tables/place_cells.csv",
            caption="../report/place_cells_table.rst",
            category="Beyond the paper",
        ),
        place_cells_vs_ca1=report(
            f"{RUN}/tables/place_cells_vs_ca1.csv",
            caption="../report/place_cells_vs_ca1.rst",
            category="Beyond the paper",
        ),
        remapping=report(
            f"{RUN}/tables/remapping.csv",
            caption="../report/remapping_table.rst",
            category="Beyond the paper",
        ),
        statistics_figure=report(
            f"{RUN}/figures/place_fields/statistics.png",
            caption="../report/place_field_statistics.rst",
            category="Beyond the paper",
        ),
        decoding_figure=report(
            f"{RUN}/figures/decoding.png",
            caption="../report/decoding_figure.rst",
            category="Beyond the paper",
        ),
    log:
        f"{RUN_LOGS}/analysis_tables.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        place_cell_criteria=config["analysis"]["place_cell_criteria"],
        dense_variant=dense_variant_name(config["analysis"]["sparsity_variants"]),
    script:
        "../scripts/analysis_tables.py"


rule place_field_gallery:
    """Rate maps of the best, median and worst cells by spatial information."""
    input:
        arena=figure_arena_file,
        observations=lambda w: model_file(w, SPATIAL_FIGURE, "observations.parquet"),
        features=lambda w: model_file(w, SPATIAL_FIGURE, "features/{method}.parquet"),
        cells=lambda w: model_file(w, SPATIAL_FIGURE, "cells/{method}_k{k}.parquet"),
        place_fields=lambda w: model_file(
            w, SPATIAL_FIGURE, "analysis/{method}_k{k}.place_fields.parquet"
        ),
    output:
        gallery=report(
            f"{RUN}/figures/place_fields/gallery.png",
            caption="../report/place_field_gallery.rst",
            category="Beyond the paper",
        ),
        ideal_comparison=report(
            f"{RUN}/figures/place_fields/ideal_vs_vpce.png",
            caption="../report/ideal_vs_vpce.rst",
            category="Beyond the paper",
        ),
    log:
        f"{RUN_LOGS}/place_field_gallery.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    params:
        analysis=source_analysis_settings(config, SPATIAL_FIGURE["arena"]),
        model=SPATIAL_FIGURE,
    script:
        "../scripts/place_field_gallery.py"


rule clustering_claims:
    """Each clustering against the k-means cells of its k, and each compared model
    against the random-centroid control: paired decoding tests over the query walk's stops.
    """
    input:
        unpack(clustering_claims_inputs),
    output:
        report(
            f"{RUN}/tables/clustering_claims.csv",
            caption="../report/clustering_claims.rst",
            category="Clusterings beyond k-means",
        ),
    log:
        f"{RUN_LOGS}/clustering_claims.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        labels=compared_model_labels(config),
        seed=lambda wildcards: int(wildcards.seed),
        decoders={
            arena: source_analysis_settings(config, arena)["decoder"]
            for arena in FIT_ARENAS
        },
        stream_names={arena: stream_name(config, arena) for arena in FIT_ARENAS},
    script:
        "../scripts/clustering_claims.py"
