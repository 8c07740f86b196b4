"""Rule simulate: explore one arena and render its observations to Parquet."""

from vpce.io import log_to_file
from vpce.steps.simulation import simulate

log_to_file(snakemake.log[0])
simulate(snakemake.input.arena, dict(snakemake.params), snakemake.output[0])
