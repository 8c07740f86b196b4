rule fit_cells:
    """k-means place cells on the formation split, with the Table 1 metrics (paper 3.1.2, 4.2);
    or the cells of another clustering (`cells.clusterings`), its label in the k wildcard.
    The same job encodes the evaluation split (paper eqs. 4-5) with the cells it wrote: every
    model needs those activations, and a job of their own paid its start-up for a second
    read of the same features.
    """
    input:
        features=f"{RUN}/{{arena}}/features/{{method}}.parquet",
        observations=f"{RUN}/{{arena}}/observations.parquet",
    output:
        cells=f"{RUN}/{{arena}}/cells/{{method}}_k{{k}}.parquet",
        quality=f"{RUN}/{{arena}}/cells/{{method}}_k{{k}}.quality.json",
        evaluation=f"{RUN}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet",
    log:
        f"{RUN_LOGS}/fit_cells/{{arena}}.{{method}}_k{{k}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/fit_cells/{{arena}}.{{method}}_k{{k}}.tsv"
    threads: config["cells"]["threads"]
    resources:
        mem_mb=3000,
        runtime=30,
    params:
        options=fit_options(config),
        random_state=fit_random_state,
    script:
        "../scripts/fit_cells.py"


if PROBE_ENCODINGS:

    rule encode_probes:
        """Activations of every probe render a wall experiment reads, by the experiment's cells
        (formed in `cells_arena`, not refitted to the probes)."""
        input:
            cells=[
                f"{RUN}/{cells_arena}/cells/{method}_k{k}.parquet"
                for cells_arena, method, k, *_ in PROBE_ENCODINGS
            ],
            features=[
                probe_render(arena, probe_set, method)
                for _, method, _, arena, probe_set in PROBE_ENCODINGS
            ],
        output:
            [probe_activations(*encoding) for encoding in PROBE_ENCODINGS],
        log:
            f"{RUN_LOGS}/encode_probes.log",
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        script:
            "../scripts/encode_probes.py"


rule clustering_quality:
    """Table 1: silhouette, Davies-Bouldin and Calinski-Harabasz per arena, method and k."""
    input:
        model_files(f"{RUN}/{{arena}}/cells/{{method}}_k{{k}}.quality.json"),
    output:
        table=report(
            f"{RUN}/tables/clustering_quality.csv",
            caption="../report/clustering_quality_table.rst",
            category="Clustering quality (Table 1)",
        ),
        figure=report(
            f"{RUN}/figures/clustering_quality.png",
            caption="../report/clustering_quality_figure.rst",
            category="Clustering quality (Table 1)",
        ),
    log:
        f"{RUN_LOGS}/clustering_quality.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/clustering_quality.py"


rule compare_clusterings:
    """Clusterings beyond k-means beside it (`cells.clusterings`): Tables 1 and 2, place
    fields and decoding, per model at each k they were fitted at."""
    input:
        unpack(clustering_comparison_inputs),
    output:
        table=report(
            f"{RUN}/tables/clusterings.csv",
            caption="../report/clusterings_table.rst",
            category="Clusterings beyond k-means",
        ),
        figure=report(
            f"{RUN}/figures/clusterings.png",
            caption="../report/clusterings_figure.rst",
            category="Clusterings beyond k-means",
        ),
    log:
        f"{RUN_LOGS}/compare_clusterings.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dense_variant=dense_variant_name(config["analysis"]["sparsity_variants"]),
    script:
        "../scripts/compare_clusterings.py"


rule model_figures:
    """Paper Figs. activation example and pipeline, drawn from one model's real outputs."""
    input:
        arena=figure_arena_file,
        observations=lambda w: model_file(w, SPATIAL_FIGURE, "observations.parquet"),
        features=lambda w: model_file(w, SPATIAL_FIGURE, "features/{method}.parquet"),
        cells=lambda w: model_file(w, SPATIAL_FIGURE, "cells/{method}_k{k}.parquet"),
        activations=lambda w: model_file(
            w, SPATIAL_FIGURE, "activations/{method}_k{k}/evaluation.parquet"
        ),
    output:
        activation=report(
            f"{RUN}/figures/activation_example.png",
            caption="../report/activation_example.rst",
            category="The model",
        ),
        pipeline=report(
            f"{RUN}/figures/pipeline.png",
            caption="../report/pipeline.rst",
            category="The model",
        ),
    log:
        f"{RUN_LOGS}/model_figures.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    params:
        model=SPATIAL_FIGURE,
    script:
        "../scripts/model_figures.py"
