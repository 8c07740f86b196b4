rule perturb:
    """The query poses of an arena under every perturbation, at each of its strengths:
    images perturbed, or the world or pose changed and rendered again (`robustness`). One
    job an arena, fewer and larger jobs (README: Robustness to perturbations)."""
    input:
        walk=robustness_walk,
        arena=arena_file,
    output:
        perturbed_sets(f"{RUN}/{{arena}}/robustness/{{perturbation}}.parquet"),
    log:
        f"{RUN_LOGS}/perturb/{{arena}}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        perturbations=list(ROBUSTNESS_PERTURBATIONS),
        settings=perturb_settings,
    script:
        "../scripts/perturb.py"


rule extract_perturbed_features:
    """Feature vectors of every perturbed set of an arena, by the same extractors as the
    walk's, in one job (as the probe renders' features)."""
    input:
        perturbed_sets(f"{RUN}/{{arena}}/robustness/{{perturbation}}.parquet", METHODS),
    output:
        perturbed_sets(
            f"{RUN}/{{arena}}/robustness/{{perturbation}}.{{method}}.parquet", METHODS
        ),
    log:
        f"{RUN_LOGS}/extract_perturbed_features/{{arena}}.log",
    threads: max(extraction_threads(method) for method in METHODS)
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        methods=[method for _ in ROBUSTNESS_PERTURBATIONS for method in METHODS],
        options={method: config["features"][method] for method in METHODS},
        read_batch_size=config["features"]["read_batch_size"],
    script:
        "../scripts/extract_feature_sets.py"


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
