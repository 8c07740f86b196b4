"""Rule spatial_encoding: Table 2 rows of one model."""

from vpce.io import log_to_file
from vpce.steps.experiments import spatial_encoding_table

log_to_file(snakemake.log[0])
model = {"arena": snakemake.wildcards.arena, "method": snakemake.wildcards.method, "k": int(snakemake.wildcards.k)}
spatial_encoding_table(snakemake.input.groups, snakemake.input.activations, model, snakemake.output[0])
