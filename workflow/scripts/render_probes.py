"""Rule render_probes: render one probe set in one arena to Parquet."""

from vpce.io import log_to_file, write_parquet_batches
from vpce.pipeline import render_probe_observations

log_to_file(snakemake.log[0])
schema, batches = render_probe_observations(
    arena_file=snakemake.input.arena,
    probe_file=snakemake.input.probes,
    params=dict(snakemake.params),
)
write_parquet_batches(snakemake.output[0], schema, batches)
