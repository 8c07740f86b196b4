"""Rule render_probes: render one probe set in one arena to Parquet."""

from vpce.io import log_to_file
from vpce.steps.simulation import render_probes

log_to_file(snakemake.log[0])
render_probes(snakemake.input.arena, snakemake.input.probes, dict(snakemake.params), snakemake.output[0])
