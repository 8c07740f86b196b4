rule scale_arena:
    """One size of the arena-scale study: the template's plan at its circumradius."""
    input:
        template=lambda wildcards: str(arena_path(config, SCALE["template"])),
    output:
        f"{GENERATED_ARENA_DIR}/{{arena}}.yaml",
    log:
        f"{LOGS}/scale_arena/{{arena}}.log",
    wildcard_constraints:
        arena=one_of(SCALE_SIZES),
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        circumradius=lambda wildcards: SCALE_SIZES[wildcards.arena].circumradius,
        passage_m=2 * config["robot"]["collision_radius"],
    script:
        "../scripts/scale_arena.py"


rule scale_study:
    """How many cells each size needs: its decoding error against k, the k at which the
    error falls to each fraction of the width, and the power law over the sizes."""
    input:
        decoding=scale_model_files(
            f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.decoding.csv"
        ),
        place_fields=scale_model_files(
            f"{RUN}/{{arena}}/analysis/{{method}}_k{{k}}.place_fields.parquet"
        ),
        observations=expand(
            f"{RUN}/{{arena}}/observations.parquet",
            arena=SCALE_SIZES,
            allow_missing=True,
        ),
        arenas=[source_arena_file(config, name) for name in SCALE_SIZES],
    output:
        table=report(
            f"{RUN}/tables/scale.csv",
            caption="../report/scale_table.rst",
            category="Arena scale",
        ),
        k_needed=report(
            f"{RUN}/tables/scale_k_needed.csv",
            caption="../report/scale_k_needed.rst",
            category="Arena scale",
        ),
        relation=report(
            f"{RUN}/tables/scale_fit.csv",
            caption="../report/scale_fit.rst",
            category="Arena scale",
        ),
        figure=report(
            f"{RUN}/figures/scale.png",
            caption="../report/scale_figure.rst",
            category="Arena scale",
        ),
    log:
        f"{RUN_LOGS}/scale_study.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        split=SCALE_SPLIT,
        error_fractions=SCALE.get("error_fractions"),
    script:
        "../scripts/scale_study.py"


rule scale_relation:
    """Across seeds: the exponent of k needed against free area, with its 95 % CI."""
    input:
        table=expand(f"{RUN}/tables/scale.csv", seed=SEEDS),
        k_needed=expand(f"{RUN}/tables/scale_k_needed.csv", seed=SEEDS),
        relation=expand(f"{RUN}/tables/scale_fit.csv", seed=SEEDS),
    output:
        table=report(
            f"{RESULTS}/tables/scale_relation.csv",
            caption="../report/scale_relation.rst",
            category="Arena scale",
        ),
        figure=report(
            f"{RESULTS}/figures/scale_relation.png",
            caption="../report/scale_figure.rst",
            category="Arena scale",
        ),
    log:
        f"{LOGS}/scale_relation.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        seeds=SEEDS,
    script:
        "../scripts/scale_relation.py"
