rule fit_cells:
    """k-means place cells on the formation split, with the Table 1 metrics (paper 3.1.2, 4.2)."""
    input:
        features=f"{RESULTS}/{{arena}}/features/{{method}}.parquet",
        observations=f"{RESULTS}/{{arena}}/observations.parquet",
    output:
        cells=f"{RESULTS}/{{arena}}/cells/{{method}}_k{{k}}.parquet",
        quality=f"{RESULTS}/{{arena}}/cells/{{method}}_k{{k}}.quality.json",
    log:
        f"{LOGS}/fit_cells/{{arena}}.{{method}}_k{{k}}.log",
    benchmark:
        f"{BENCHMARKS}/fit_cells/{{arena}}.{{method}}_k{{k}}.tsv"
    threads: config["cells"]["threads"]
    resources:
        mem_mb=3000,
        runtime=30,
    params:
        options={
            key: config["cells"][key]
            for key in ("alpha", "normalize", "n_init", "max_iter", "tol")
        },
        random_state=lambda wildcards: integer_seed(
            config["seed"], "kmeans", wildcards.arena, wildcards.method, wildcards.k
        ),
    script:
        "../scripts/fit_cells.py"


rule encode_evaluation:
    """Activations of the evaluation split (paper eqs. 4-5)."""
    input:
        cells=f"{RESULTS}/{{arena}}/cells/{{method}}_k{{k}}.parquet",
        features=f"{RESULTS}/{{arena}}/features/{{method}}.parquet",
        observations=f"{RESULTS}/{{arena}}/observations.parquet",
    output:
        f"{RESULTS}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet",
    log:
        f"{LOGS}/encode_evaluation/{{arena}}.{{method}}_k{{k}}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/encode.py"


rule encode_probes:
    """Activations of a probe set rendered in `probe_arena`, by cells formed in `arena` (no refit)."""
    input:
        cells=f"{RESULTS}/{{arena}}/cells/{{method}}_k{{k}}.parquet",
        features=f"{RESULTS}/{{probe_arena}}/probes/{{probe_set}}.{{method}}.parquet",
    output:
        f"{RESULTS}/{{arena}}/activations/{{method}}_k{{k}}/probes/{{probe_arena}}.{{probe_set}}.parquet",
    log:
        f"{LOGS}/encode_probes/{{arena}}.{{method}}_k{{k}}.{{probe_arena}}.{{probe_set}}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/encode.py"


rule clustering_quality:
    """Table 1: silhouette, Davies-Bouldin and Calinski-Harabasz per arena, method and k."""
    input:
        quality_files(),
    output:
        table=report(
            f"{RESULTS}/tables/clustering_quality.csv",
            caption="../report/clustering_quality_table.rst",
            category="Clustering quality (Table 1)",
        ),
        figure=report(
            f"{RESULTS}/figures/clustering_quality.png",
            caption="../report/clustering_quality_figure.rst",
            category="Clustering quality (Table 1)",
        ),
    log:
        f"{LOGS}/clustering_quality.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/clustering_quality.py"
