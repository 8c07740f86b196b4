"""Rule model_figures: the activation example and the pipeline figure of one model."""

from vpce.io import log_to_file
from vpce.steps.cells import model_figures

log_to_file(snakemake.log[0])
model_figures(
    snakemake.input.arena or None,
    dict(snakemake.input.items()),
    snakemake.params.model,
    snakemake.output.activation,
    snakemake.output.pipeline,
)
