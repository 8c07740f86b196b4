# The sensitivity study (opt-in `sensitivity`): each setting but a threshold setting is this
# workflow again, as a module with the setting's config, its files under
# results/sensitivity/<setting>/ and its rules named sensitivity_<setting>_<rule>. Only
# what the claims need is built there.
for SETTING in MODULE_SETTINGS:
    SETTING_RULES = f"sensitivity_{SETTING}_"

    module:
        name: SETTING
        snakefile:
            "../Snakefile"
        config:
            SENSITIVITY_CONFIGS[SETTING]
        skip_validation:
            True
        prefix:
            f"{SENSITIVITY_DIR}/{SETTING}"

    use rule * from SETTING as SETTING_RULES*


# A setting of the Table 2 thresholds only (GROUPING_SETTINGS) has the default run's walks,
# features, cells and other tables: its own files, in the same layout as a module's, are
# the groups, Table 2 and the claims, made by the default run's rules (named
# sensitivity_<GROUPING_RULES>_<rule>: vpce.config refuses a setting of that name).
if GROUPING_SETTINGS:

    use rule draw_groups as sensitivity_grouping_draw_groups with:
        output:
            f"{GROUPING_RUN}/{{arena}}/experiments/spatial_groups.parquet",
        log:
            f"{GROUPING_LOGS}/draw_groups/{{arena}}.log",
        params:
            spec=grouping_spec,

    use rule spatial_encoding as sensitivity_grouping_spatial_encoding with:
        input:
            groups=f"{GROUPING_RUN}/{{arena}}/experiments/spatial_groups.parquet",
            activations=arena_model_files(
                f"{RUN}/{{arena}}/activations/{{method}}_k{{k}}/evaluation.parquet",
                GROUPING_MODEL_LABELS,
            ),
        output:
            arena_model_files(
                f"{GROUPING_RUN}/{{arena}}/experiments/spatial_encoding/{{method}}_k{{k}}.csv",
                GROUPING_MODEL_LABELS,
            ),
        log:
            f"{GROUPING_LOGS}/spatial_encoding/{{arena}}.log",
        params:
            models=arena_models(GROUPING_MODEL_LABELS),

    use rule spatial_encoding_table as sensitivity_grouping_spatial_encoding_table with:
        input:
            grouping_table_inputs,
        output:
            f"{GROUPING_RUN}/tables/spatial_encoding.csv",
        log:
            f"{GROUPING_LOGS}/spatial_encoding_table.log",

    use rule paper_comparison as sensitivity_grouping_paper_comparison with:
        input:
            **PAPER_COMPARISON_SOURCES,
            spatial=f"{GROUPING_RUN}/tables/spatial_encoding.csv",
        output:
            table1=f"{GROUPING_RUN}/tables/paper_vs_run_table1.csv",
            table2=f"{GROUPING_RUN}/tables/paper_vs_run_table2.csv",
            wall_tests=f"{GROUPING_RUN}/tables/paper_vs_run_wall_tests.csv",
            paper_df=f"{GROUPING_RUN}/tables/paper_df_inference.csv",
            claims=f"{GROUPING_RUN}/tables/claims.csv",
        log:
            f"{GROUPING_LOGS}/paper_comparison.log",


rule sensitivity_tables:
    """Each claim's verdict in every setting, and in how many settings it holds."""
    input:
        SENSITIVITY_CLAIMS,
    output:
        table=report(
            f"{RESULTS}/tables/sensitivity.csv",
            caption="../report/sensitivity_table.rst",
            category="Sensitivity",
        ),
        summary=report(
            f"{RESULTS}/tables/sensitivity_claims.csv",
            caption="../report/sensitivity_claims.rst",
            category="Sensitivity",
        ),
        figure=report(
            f"{RESULTS}/figures/sensitivity.png",
            caption="../report/sensitivity_figure.rst",
            category="Sensitivity",
        ),
    log:
        f"{LOGS}/sensitivity_tables.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        settings=SENSITIVITY_RUNS,
        seeds=SEEDS,
        changes=SENSITIVITY_SETTINGS,
    script:
        "../scripts/sensitivity_tables.py"
