"""Rule spatial_encoding_table: concatenate per-job CSV tables."""

from vpce.io import log_to_file
from vpce.steps.experiments import concat_tables

log_to_file(snakemake.log[0])
concat_tables(list(snakemake.input), snakemake.output[0])
