rule draw_groups:
    """Paper 4.3: seeded references from the evaluation split and their four groups."""
    input:
        f"{RUN}/{{arena}}/observations.parquet",
    output:
        f"{RUN}/{{arena}}/experiments/spatial_groups.parquet",
    log:
        f"{RUN_LOGS}/draw_groups/{{arena}}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        spec=lambda wildcards: source_spatial_encoding(config, wildcards.arena),
        seed=lambda wildcards: int(wildcards.seed),
        stream_name=lambda wildcards: stream_name(config, wildcards.arena),
    script:
        "../scripts/draw_groups.py"


rule spatial_encoding:
    """Paper Table 2 for each model of one arena: similarity of activation patterns by
    grouping (one job for the arena's models, as each takes about a job's start-up)."""
    input:
        groups=f"{RUN}/{{arena}}/experiments/spatial_groups.parquet",
        activations=arena_model_files(
            f"{RUN}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet"
        ),
    output:
        arena_model_files(
            f"{RUN}/{{arena}}/experiments/spatial_encoding/{{method}}_k{{k}}.csv"
        ),
    log:
        f"{RUN_LOGS}/spatial_encoding/{{arena}}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        models=arena_models(),
    script:
        "../scripts/spatial_encoding.py"


rule spatial_encoding_table:
    """Paper Table 2, every model: arena, method and k (including k = 500), and clustering."""
    input:
        model_files(
            f"{RUN}/{{arena}}/experiments/spatial_encoding/{{method}}_k{{k}}.csv"
        ),
    output:
        report(
            f"{RUN}/tables/spatial_encoding.csv",
            caption="../report/spatial_encoding.rst",
            category="Spatial encoding (Table 2)",
        ),
    log:
        f"{RUN_LOGS}/spatial_encoding_table.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/concat_tables.py"


rule grouping_figure:
    """Paper grouping figure: one reference's four groups on the arena and their 5x5 matrices."""
    input:
        groups=lambda w: model_file(
            w, SPATIAL_FIGURE, "experiments/spatial_groups.parquet"
        ),
        activations=lambda w: model_file(
            w, SPATIAL_FIGURE, "activations/{method}_k{k}/evaluation.parquet"
        ),
        observations=lambda w: model_file(w, SPATIAL_FIGURE, "observations.parquet"),
        arena=figure_arena_file,
    output:
        report(
            f"{RUN}/figures/spatial_grouping.png",
            caption="../report/spatial_grouping.rst",
            category="Spatial encoding (Table 2)",
        ),
    log:
        f"{RUN_LOGS}/grouping_figure.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/grouping_figure.py"


if WALL_EXPERIMENTS:

    rule wall_experiment:
        """Paper 4.4-4.5: same- vs opposite-side similarity of probe activations, t-tests,
        for every wall experiment (one job per seed, as each takes about a job's start-up).
        """
        input:
            unpack(all_wall_experiment_inputs),
        output:
            values=expand(
                f"{RUN}/experiments/walls/{{experiment}}.values.parquet",
                experiment=WALL_EXPERIMENTS,
                allow_missing=True,
            ),
            tests=expand(
                f"{RUN}/experiments/walls/{{experiment}}.tests.csv",
                experiment=WALL_EXPERIMENTS,
                allow_missing=True,
            ),
        log:
            f"{RUN_LOGS}/wall_experiment.log",
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        params:
            seed=lambda wildcards: int(wildcards.seed),
            experiments=config["wall_experiments"],
        script:
            "../scripts/wall_experiment.py"


rule wall_tests_table:
    """All wall experiments' tests in one table, the paper's t, p and implied d beside them."""
    input:
        tests=expand(
            f"{RUN}/experiments/walls/{{experiment}}.tests.csv",
            experiment=WALL_EXPERIMENTS,
            allow_missing=True,
        ),
        published=config["report"]["published"],
    output:
        report(
            f"{RUN}/tables/wall_tests.csv",
            caption="../report/wall_tests.rst",
            category="Walls and environmental change",
        ),
    log:
        f"{RUN_LOGS}/wall_tests_table.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/wall_tests_table.py"


rule wall_figures:
    """Probe positions, similarity matrices and box plots of the wall experiments."""
    input:
        unpack(wall_figure_inputs),
    output:
        positions=report(
            f"{RUN}/figures/walls/probe_positions.png",
            caption="../report/wall_positions.rst",
            category="Walls and environmental change",
        ),
        matrices=report(
            f"{RUN}/figures/walls/walls_matrices.png",
            caption="../report/wall_matrices.rst",
            category="Walls and environmental change",
        ),
        removal=report(
            f"{RUN}/figures/walls/removal_matrices.png",
            caption="../report/wall_removal.rst",
            category="Walls and environmental change",
        ),
        boxplots=report(
            f"{RUN}/figures/walls/boxplots.png",
            caption="../report/wall_boxplots.rst",
            category="Walls and environmental change",
        ),
    log:
        f"{RUN_LOGS}/wall_figures.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        experiments=config["wall_experiments"],
        figures=config["wall_figures"],
    script:
        "../scripts/wall_figures.py"
