"""Rule render_probes: every probe render of the run, each to its Parquet file."""

from vpce.io import log_to_file
from vpce.steps.simulation import render_probe_sets

log_to_file(snakemake.log[0])
render_probe_sets(
    list(zip(snakemake.input.arenas, snakemake.input.probes, snakemake.output, strict=True)),
    dict(snakemake.params),
)
