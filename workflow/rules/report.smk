rule paper_comparison:
    """Paper vs this run: Tables 1 and 2, every t-test, and a verdict for each claim."""
    input:
        published=config["report"]["published"],
        quality=f"{RESULTS}/tables/clustering_quality.csv",
        spatial=f"{RESULTS}/tables/spatial_encoding.csv",
        wall_tests=f"{RESULTS}/tables/wall_tests.csv",
    output:
        table1=report(
            f"{RESULTS}/tables/paper_vs_run_table1.csv",
            caption="../report/paper_vs_run.rst",
            category="Paper vs this run",
        ),
        table2=report(
            f"{RESULTS}/tables/paper_vs_run_table2.csv",
            caption="../report/paper_vs_run.rst",
            category="Paper vs this run",
        ),
        wall_tests=report(
            f"{RESULTS}/tables/paper_vs_run_wall_tests.csv",
            caption="../report/paper_vs_run.rst",
            category="Paper vs this run",
        ),
        claims=report(
            f"{RESULTS}/tables/claims.csv",
            caption="../report/claims.rst",
            category="Paper vs this run",
        ),
    log:
        f"{LOGS}/paper_comparison.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/paper_comparison.py"


rule run_info:
    """What this run used: backbone, weights, precision, seeds, arena files, versions."""
    input:
        observations=expand(
            f"{RESULTS}/{{arena}}/observations.parquet", arena=config["arenas"]
        ),
        features=expand(
            f"{RESULTS}/{{arena}}/features/{{method}}.parquet",
            arena=FIT_ARENAS,
            method=METHODS,
        ),
    output:
        report(
            f"{RESULTS}/tables/run_info.csv",
            caption="../report/run_info.rst",
            category="About this run",
        ),
    log:
        f"{LOGS}/run_info.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        config=config,
    script:
        "../scripts/run_info.py"
