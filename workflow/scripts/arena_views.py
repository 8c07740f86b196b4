"""Rule arena_views: an arena from above with the exploration path and one stop's images."""

from vpce.io import log_to_file
from vpce.steps.simulation import arena_views

log_to_file(snakemake.log[0])
arena_views(snakemake.input.arena or None, snakemake.input.observations, snakemake.output[0])
