# Top-level entry point: Snakemake looks here first. The workflow itself lives in
# workflow/; the default target is defined here, after the include, so it stays the
# default.


include: "workflow/Snakefile"


rule all:
    default_target: True
    input:
        all_targets(),
