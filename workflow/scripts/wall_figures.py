"""Rule wall_figures: probe positions, side matrices and box plots of the wall experiments."""

from vpce.io import log_to_file
from vpce.steps.experiments import wall_figures

log_to_file(snakemake.log[0])
wall_figures(
    dict(snakemake.input.items()),
    snakemake.params.experiments,
    snakemake.params.figures,
    dict(snakemake.output.items()),
)
