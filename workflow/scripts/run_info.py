"""Rule run_info: provenance of this run from the outputs' own metadata."""

from vpce.io import log_to_file
from vpce.steps.report import run_info

log_to_file(snakemake.log[0])
run_info(list(snakemake.input.observations), list(snakemake.input.features), snakemake.params.seed, snakemake.output[0])
