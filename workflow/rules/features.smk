rule extract_features:
    """Feature vectors of one arena's observations with one method (paper 3.1.1)."""
    input:
        f"{RUN}/{{arena}}/observations.parquet",
    output:
        f"{RUN}/{{arena}}/features/{{method}}.parquet",
    log:
        f"{RUN_LOGS}/extract_features/{{arena}}.{{method}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/extract_features/{{arena}}.{{method}}.tsv"
    threads: feature_threads
    resources:
        mem_mb=3000,
        runtime=30,
    params:
        options=lambda wildcards: config["features"][wildcards.method],
        read_batch_size=config["features"]["read_batch_size"],
    script:
        "../scripts/extract_features.py"


rule extract_held_out_features:
    """Feature vectors of the held-out walk of an arena."""
    input:
        f"{RUN}/{{arena}}/held_out/observations.parquet",
    output:
        f"{RUN}/{{arena}}/held_out/features/{{method}}.parquet",
    log:
        f"{RUN_LOGS}/extract_held_out_features/{{arena}}.{{method}}.log",
    benchmark:
        f"{RUN_BENCHMARKS}/extract_held_out_features/{{arena}}.{{method}}.tsv"
    threads: feature_threads
    resources:
        mem_mb=3000,
        runtime=30,
    params:
        options=lambda wildcards: config["features"][wildcards.method],
        read_batch_size=config["features"]["read_batch_size"],
    script:
        "../scripts/extract_features.py"


if PROBE_FEATURES:

    rule extract_probe_features:
        """Feature vectors of every probe render, by each method a wall experiment uses it with."""
        input:
            [probe_render(arena, probe_set) for arena, probe_set, _ in PROBE_FEATURES],
        output:
            [probe_render(*features) for features in PROBE_FEATURES],
        log:
            f"{LOGS}/extract_probe_features.log",
        benchmark:
            f"{BENCHMARKS}/extract_probe_features.tsv"
        threads: max(extraction_threads(method) for *_, method in PROBE_FEATURES)
        resources:
            mem_mb=3000,
            runtime=10,
        params:
            methods=[method for *_, method in PROBE_FEATURES],
            options={
                method: config["features"][method] for *_, method in PROBE_FEATURES
            },
            read_batch_size=config["features"]["read_batch_size"],
        script:
            "../scripts/extract_feature_sets.py"
