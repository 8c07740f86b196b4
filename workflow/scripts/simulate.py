"""Rule simulate: explore one arena and render its observations to Parquet."""

from vpce.io import log_to_file, write_parquet_batches
from vpce.pipeline import simulate_observations

log_to_file(snakemake.log[0])
schema, batches = simulate_observations(
    arena_file=snakemake.input.arena,
    params=dict(snakemake.params),
)
write_parquet_batches(snakemake.output[0], schema, batches)
