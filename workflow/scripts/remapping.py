"""Rule remapping: population-vector correlation and rate remapping before vs after a wall change."""

from vpce.io import log_to_file
from vpce.steps.analysis import remapping

log_to_file(snakemake.log[0])
remapping(snakemake.wildcards.experiment, dict(snakemake.input.items()), snakemake.output[0])
