"""Rules simulate / simulate_held_out: explore one arena and render its observations to Parquet."""

from vpce.io import log_to_file
from vpce.steps.simulation import simulate

log_to_file(snakemake.log[0])
params = dict(snakemake.params)
walk = params.pop("walk", "fitted")
simulate(snakemake.input.arena, params, snakemake.output[0], walk=walk, processes=snakemake.threads)
