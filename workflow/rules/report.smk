rule paper_comparison:
    """Paper vs this run: Tables 1 and 2, every t-test, and a verdict for each claim."""
    input:
        **PAPER_COMPARISON_SOURCES,
        spatial=f"{RUN}/tables/spatial_encoding.csv",
    output:
        table1=report(
            f"{RUN}/tables/paper_vs_run_table1.csv",
            caption="../report/paper_vs_run.rst",
            category="Paper vs this run",
        ),
        table2=report(
            f"{RUN}/tables/paper_vs_run_table2.csv",
            caption="../report/paper_vs_run.rst",
            category="Paper vs this run",
        ),
        wall_tests=report(
            f"{RUN}/tables/paper_vs_run_wall_tests.csv",
            caption="../report/paper_vs_run.rst",
            category="Paper vs this run",
        ),
        paper_df=report(
            f"{RUN}/tables/paper_df_inference.csv",
            caption="../report/paper_df_inference.rst",
            category="Paper vs this run",
        ),
        claims=report(
            f"{RUN}/tables/claims.csv",
            caption="../report/claims.rst",
            category="Paper vs this run",
        ),
    log:
        f"{RUN_LOGS}/paper_comparison.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        place_cell_criteria=config["analysis"]["place_cell_criteria"],
    script:
        "../scripts/paper_comparison.py"


rule run_info:
    """What this run used: backbone, weights, precision, seeds, arena files, versions."""
    input:
        observations=expand(
            f"{RUN}/{{arena}}/observations.parquet",
            arena=config["arenas"],
            allow_missing=True,
        ),
        features=expand(
            f"{RUN}/{{arena}}/features/{{method}}.parquet",
            arena=FIT_ARENAS,
            method=METHODS,
            allow_missing=True,
        ),
    output:
        report(
            f"{RUN}/tables/run_info.csv",
            caption="../report/run_info.rst",
            category="About this run",
        ),
    log:
        f"{RUN_LOGS}/run_info.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        seed=lambda wildcards: int(wildcards.seed),
    script:
        "../scripts/run_info.py"


rule summarise_replicates:
    """Across seeds: every per-seed table, each measurement as mean and 95 % CI (p-values,
    intervals and the paper's numbers as `vpce.analysis.replicates` says), in one job
    (each table takes a fraction of a second; a job per table cost an interpreter start).
    """
    input:
        **{
            name: expand(f"{RESULTS}/seed{{seed}}/tables/{name}.csv", seed=SEEDS)
            for name in summary_keys()
        },
    output:
        **{
            name: report(
                f"{RESULTS}/tables/{name}.csv",
                caption="../report/replicates.rst",
                category="Across seeds",
                labels={"table": name},
            )
            for name in summary_keys()
        },
    log:
        f"{LOGS}/summarise_replicates.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key_columns=summary_keys(),
        seeds=SEEDS,
    script:
        "../scripts/summarise_replicates.py"


# Only with an opt-in study that makes claims of its own.
if study_claim_keys():

    rule summarise_study_claims:
        """Across seeds: the clustering claims' verdicts counted, and the robustness claims'
        breaking strengths, for the opt-in studies configured."""
        input:
            **{
                name: expand(f"{RESULTS}/seed{{seed}}/tables/{name}.csv", seed=SEEDS)
                for name in study_claim_keys()
            },
        output:
            **{
                name: report(
                    f"{RESULTS}/tables/{name}.csv",
                    caption=f"../report/{name}_across_seeds.rst",
                    category="Across seeds",
                )
                for name in study_claim_keys()
            },
        log:
            f"{LOGS}/summarise_study_claims.log",
        threads: 1
        resources:
            mem_mb=500,
            runtime=5,
        params:
            key_columns=study_claim_keys(),
            seeds=SEEDS,
        script:
            "../scripts/summarise_study_claims.py"


rule summarise_claims:
    """Across seeds: in how many seeds each claim of the paper holds; provenance of each seed."""
    input:
        claims=expand(f"{RESULTS}/seed{{seed}}/tables/claims.csv", seed=SEEDS),
        run_info=expand(f"{RESULTS}/seed{{seed}}/tables/run_info.csv", seed=SEEDS),
    output:
        claims=report(
            f"{RESULTS}/tables/claims.csv",
            caption="../report/claims_across_seeds.rst",
            category="Across seeds",
        ),
        run_info=report(
            f"{RESULTS}/tables/run_info.csv",
            caption="../report/run_info.rst",
            category="Across seeds",
        ),
    log:
        f"{LOGS}/summarise_claims.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        seeds=SEEDS,
    script:
        "../scripts/summarise_claims.py"
