"""Rule spatial_encoding: Table 2 rows of one model."""

from vpce.io import log_to_file
from vpce.steps.experiments import spatial_encoding_table
from vpce.steps.files import model_of

log_to_file(snakemake.log[0])
spatial_encoding_table(
    snakemake.input.groups, snakemake.input.activations, model_of(snakemake.wildcards), snakemake.output[0]
)
