"""Rule draw_arena: the top view of every drawn arena, each to its PNG."""

from vpce.io import log_to_file
from vpce.steps.simulation import draw_arenas

log_to_file(snakemake.log[0])
draw_arenas(list(zip(snakemake.input.arenas, snakemake.output, strict=True)))
