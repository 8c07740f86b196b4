"""Rule arena_views: an arena from above with the exploration path and one stop's images."""

from vpce.arena import load_arena
from vpce.figures import arena_view_figure, save_figure
from vpce.io import log_to_file
from vpce.pipeline import arena_view_data

log_to_file(snakemake.log[0])
stops, images, pose = arena_view_data(snakemake.input.observations)
save_figure(arena_view_figure(load_arena(snakemake.input.arena), stops, images, pose), snakemake.output[0])
