# The sensitivity study (opt-in `sensitivity`): each setting is this workflow again, as a
# module with the setting's config, its files under results/sensitivity/<setting>/ and
# its rules named sensitivity_<setting>_<rule>. Only what the claims need is built there.
for SETTING, SETTING_CONFIG in SENSITIVITY_CONFIGS.items():
    SETTING_RULES = f"sensitivity_{SETTING}_"

    module:
        name: SETTING
        snakefile:
            "../Snakefile"
        config:
            SETTING_CONFIG
        skip_validation:
            True
        prefix:
            f"{SENSITIVITY_DIR}/{SETTING}"

    use rule * from SETTING as SETTING_RULES*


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
