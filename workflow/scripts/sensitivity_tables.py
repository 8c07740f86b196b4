"""Rule sensitivity_tables: every claim's verdict in every setting, and its summary."""

from vpce.io import log_to_file
from vpce.steps.sensitivity import sensitivity_tables

log_to_file(snakemake.log[0])
sensitivity_tables(
    list(snakemake.input),
    list(snakemake.params.settings),
    list(snakemake.params.seeds),
    dict(snakemake.params.changes),
    dict(snakemake.output.items()),
)
