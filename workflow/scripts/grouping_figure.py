"""Rule grouping_figure: the paper's grouping figure for the configured model."""

from vpce.io import log_to_file
from vpce.steps.experiments import grouping_figure

log_to_file(snakemake.log[0])
grouping_figure(
    snakemake.input.arena or None,
    snakemake.input.groups,
    snakemake.input.activations,
    snakemake.input.observations,
    snakemake.output[0],
)
