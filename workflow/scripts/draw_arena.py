"""Rule draw_arena: top view of one arena."""

from vpce.arena import load_arena
from vpce.figures import arena_figure, save_figure
from vpce.io import log_to_file

log_to_file(snakemake.log[0])
save_figure(arena_figure(load_arena(snakemake.input.arena)), snakemake.output[0])
