"""Rule run_info: provenance of this run from the outputs' own metadata."""

from vpce.io import log_to_file, write_csv
from vpce.pipeline import run_info

log_to_file(snakemake.log[0])
write_csv(snakemake.output[0], run_info(list(snakemake.input.observations), list(snakemake.input.features), snakemake.params.seed))
