"""Rule wall_figures: probe positions, side matrices and box plots of the wall experiments."""

from vpce.figures import probe_positions_figure, save_figure, side_boxplots_figure, side_matrices_figure
from vpce.io import log_to_file
from vpce.pipeline import wall_figure_data

log_to_file(snakemake.log[0])
data = wall_figure_data(dict(snakemake.input.items()), snakemake.params.experiments, snakemake.params.figures)
save_figure(probe_positions_figure(data["positions"]), snakemake.output.positions)
save_figure(side_matrices_figure(data["matrices"]), snakemake.output.matrices)
save_figure(side_matrices_figure(data["before_after"]), snakemake.output.removal)
save_figure(side_boxplots_figure(data["values"]), snakemake.output.boxplots)
