"""Rules simulate / simulate_held_out: explore one arena and render its observations to Parquet."""

from vpce.io import log_to_file
from vpce.steps.simulation import simulate

log_to_file(snakemake.log[0])
params = dict(snakemake.params)
simulate(snakemake.input.arena, params, snakemake.output[0], walk=params.pop("walk", "fitted"))
