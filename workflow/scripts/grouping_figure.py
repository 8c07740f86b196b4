"""Rule grouping_figure: the paper's grouping figure for the configured model."""

from vpce.arena import load_arena
from vpce.figures import grouping_figure, save_figure
from vpce.io import log_to_file
from vpce.pipeline import grouping_figure_data

log_to_file(snakemake.log[0])
reference, group_poses, matrices = grouping_figure_data(
    snakemake.input.groups, snakemake.input.activations, snakemake.input.observations
)
save_figure(grouping_figure(load_arena(snakemake.input.arena), reference, group_poses, matrices), snakemake.output[0])
