rule simulate:
    """Explore one arena (paper Algorithm 1) and render every stop at 8 headings."""
    input:
        arena=arena_file,
    output:
        f"{RUN}/{{arena}}/observations.parquet",
    log:
        f"{RUN_LOGS}/simulate/{{arena}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/simulate/{{arena}}.tsv"
    wildcard_constraints:
        arena=one_of(SIMULATED),
    threads: config["render"]["threads"]
    resources:
        mem_mb=render_memory_mb,
        runtime=20,
    params:
        seed=lambda wildcards: int(wildcards.seed),
        camera=config["camera"],
        lidar=config["lidar"],
        robot=config["robot"],
        exploration=exploration_settings,
        batch_size=config["render"]["batch_size"],
    script:
        "../scripts/simulate.py"


rule simulate_held_out:
    """An independent walk of an arena whose cells are formed: the queries of held-out decoding."""
    input:
        arena=arena_file,
    output:
        f"{RUN}/{{arena}}/held_out/observations.parquet",
    log:
        f"{RUN_LOGS}/simulate_held_out/{{arena}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/simulate_held_out/{{arena}}.tsv"
    wildcard_constraints:
        arena=one_of(SIMULATED),
    threads: config["render"]["threads"]
    resources:
        mem_mb=render_memory_mb,
        runtime=20,
    params:
        seed=lambda wildcards: int(wildcards.seed),
        camera=config["camera"],
        lidar=config["lidar"],
        robot=config["robot"],
        exploration=exploration_settings,
        batch_size=config["render"]["batch_size"],
        walk="held_out",
    script:
        "../scripts/simulate.py"


rule import_dataset:
    """A recording (images and poses) as the observations of a source, in place of `simulate`."""
    input:
        unpack(dataset_inputs("fitted")),
    output:
        f"{RUN}/{{arena}}/observations.parquet",
    log:
        f"{RUN_LOGS}/import_dataset/{{arena}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/import_dataset/{{arena}}.tsv"
    wildcard_constraints:
        arena=one_of(DATASETS),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        **DATASET_IMPORT_SETTINGS,
        entry=lambda wildcards: config["datasets"][wildcards.arena],
        seed=lambda wildcards: int(wildcards.seed),
        stream_name=lambda wildcards: stream_name(config, wildcards.arena),
        walk="fitted",
    script:
        "../scripts/import_dataset.py"


rule import_held_out_dataset:
    """A dataset's second recording (`held_out`): the queries of held-out decoding."""
    input:
        unpack(dataset_inputs("held_out")),
    output:
        f"{RUN}/{{arena}}/held_out/observations.parquet",
    log:
        f"{RUN_LOGS}/import_held_out_dataset/{{arena}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/import_held_out_dataset/{{arena}}.tsv"
    wildcard_constraints:
        arena=one_of(DATASETS),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        **DATASET_IMPORT_SETTINGS,
        entry=lambda wildcards: config["datasets"][wildcards.arena],
        seed=lambda wildcards: int(wildcards.seed),
        stream_name=lambda wildcards: stream_name(config, wildcards.arena),
        walk="held_out",
    script:
        "../scripts/import_dataset.py"


if PROBE_RENDERS:

    rule render_probes:
        """Render every probe set a wall experiment reads, at its positions and 8
        headings in its arena (paper 4.4-4.5): one job, as each is a job's start-up.
        """
        input:
            arenas=[source_arena_file(config, arena) for arena, _ in PROBE_RENDERS],
            probes=[probe_path(config, probe_set) for _, probe_set in PROBE_RENDERS],
        output:
            [probe_render(arena, probe_set) for arena, probe_set in PROBE_RENDERS],
        log:
            f"{LOGS}/render_probes.log",
        benchmark:
            f"{BENCHMARKS}/render_probes.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            camera=config["camera"],
            lidar=config["lidar"],
            robot=config["robot"],
            batch_size=config["render"]["batch_size"],
        script:
            "../scripts/render_probes.py"


if DRAWN_ARENAS:

    rule draw_arena:
        """Top view of every arena with an arena file: perimeter, walls and landmarks in
        their colours (one job, as each drawing takes about a job's start-up)."""
        input:
            arenas=[source_arena_file(config, arena) for arena in DRAWN_ARENAS],
        output:
            [
                report(
                    f"{RESULTS}/figures/arenas/{arena}.png",
                    caption="../report/arena.rst",
                    category="Arenas",
                    labels={"arena": arena},
                )
                for arena in DRAWN_ARENAS
            ],
        log:
            f"{LOGS}/draw_arena.log",
        threads: 1
        resources:
            mem_mb=500,
            runtime=5,
        script:
            "../scripts/draw_arena.py"


rule arena_views:
    """Paper Fig. environments: each arena from above with its exploration path and camera images."""
    input:
        arena=arena_file,
        observations=f"{RUN}/{{arena}}/observations.parquet",
    output:
        report(
            f"{RUN}/figures/arena_views/{{arena}}.png",
            caption="../report/arena_views.rst",
            category="Arenas",
            labels={"arena": "{arena}", "figure": "views"},
        ),
    log:
        f"{RUN_LOGS}/arena_views/{{arena}}.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/arena_views.py"


rule coverage:
    """Free space of each explored arena, the share the exploration reached, the stops."""
    input:
        observations=expand(
            f"{RUN}/{{arena}}/observations.parquet",
            arena=config["arenas"],
            allow_missing=True,
        ),
        arenas=[
            f
            for f in map(lambda a: source_arena_file(config, a), config["arenas"])
            if f
        ],
    output:
        table=report(
            f"{RUN}/tables/coverage.csv",
            caption="../report/coverage.rst",
            category="Arenas",
        ),
        figure=report(
            f"{RUN}/figures/coverage.png",
            caption="../report/coverage.rst",
            category="Arenas",
        ),
    log:
        f"{RUN_LOGS}/coverage.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        # Aligned with `observations`: each source's arena file, or none (a dataset without outline).
        arena_files=[source_arena_file(config, a) for a in config["arenas"]],
    script:
        "../scripts/coverage.py"
