"""Rule coverage: how much of each explored arena's free space the robot reached."""

from vpce.io import log_to_file
from vpce.steps.simulation import coverage

log_to_file(snakemake.log[0])
coverage(
    list(snakemake.params.arena_files),
    list(snakemake.input.observations),
    snakemake.output.table,
    snakemake.output.figure,
)
