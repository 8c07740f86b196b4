rule perturb:
    """The query poses of an arena under one perturbation, at each of its strengths: images
    perturbed, or the world or pose changed and rendered again (`robustness`)."""
    input:
        walk=robustness_walk,
        arena=arena_file,
    output:
        f"{RUN}/{{arena}}/robustness/{{perturbation}}.parquet",
    log:
        f"{RUN_LOGS}/perturb/{{arena}}.{{perturbation}}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        settings=perturb_settings,
    script:
        "../scripts/perturb.py"


rule extract_perturbed_features:
    """Feature vectors of a perturbed set, by the same extractor as the walk's."""
    input:
        f"{RUN}/{{arena}}/robustness/{{perturbation}}.parquet",
    output:
        f"{RUN}/{{arena}}/robustness/{{perturbation}}.{{method}}.parquet",
    log:
        f"{RUN_LOGS}/extract_perturbed_features/{{arena}}.{{perturbation}}.{{method}}.log",
    threads: feature_threads
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        options=lambda wildcards: config["features"][wildcards.method],
        read_batch_size=config["features"]["read_batch_size"],
    script:
        "../scripts/extract_features.py"


rule model_robustness:
    """One model's code under every perturbation: PV correlation, best cell, decoding
    against chance (no refit)."""
    input:
        unpack(robustness_inputs),
    output:
        f"{RUN}/{{arena}}/robustness/{{method}}_k{{k}}.csv",
    log:
        f"{RUN_LOGS}/model_robustness/{{arena}}.{{method}}_k{{k}}.log",
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        perturbations=list(ROBUSTNESS_PERTURBATIONS),
        settings=model_robustness_settings,
    script:
        "../scripts/model_robustness.py"


rule robustness_tables:
    """Every model's robustness, the strength at which each stops localising better than
    chance, and the figure of each measure against strength."""
    input:
        model_files(f"{RUN}/{{arena}}/robustness/{{method}}_k{{k}}.csv"),
    output:
        table=report(
            f"{RUN}/tables/robustness.csv",
            caption="../report/robustness_table.rst",
            category="Robustness to perturbations",
        ),
        claims=report(
            f"{RUN}/tables/robustness_claims.csv",
            caption="../report/robustness_claims.rst",
            category="Robustness to perturbations",
        ),
        figure=report(
            f"{RUN}/figures/robustness.png",
            caption="../report/robustness_figure.rst",
            category="Robustness to perturbations",
        ),
    log:
        f"{RUN_LOGS}/robustness_tables.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        figure_k=ROBUSTNESS.get("figure_k"),
    script:
        "../scripts/robustness_tables.py"
