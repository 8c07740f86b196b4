"""Rule draw_arena: top view of one arena."""

from vpce.io import log_to_file
from vpce.steps.simulation import draw_arena

log_to_file(snakemake.log[0])
draw_arena(snakemake.input.arena, snakemake.output[0])
