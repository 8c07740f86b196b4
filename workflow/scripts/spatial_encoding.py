"""Rule spatial_encoding: Table 2 rows of each model of one arena."""

from vpce.io import log_to_file
from vpce.steps.experiments import spatial_encoding_tables
from vpce.steps.files import labelled_model

log_to_file(snakemake.log[0])
arena, seed = snakemake.wildcards.arena, snakemake.wildcards.seed
models = [labelled_model(arena, method, label, seed) for method, label in snakemake.params.models]
spatial_encoding_tables(
    snakemake.input.groups, list(zip(models, snakemake.input.activations, snakemake.output, strict=True))
)
