"""Rule summarise_replicates: every per-seed table across seeds (`vpce.analysis.replicates`)."""

from vpce.io import log_to_file
from vpce.steps.report import summarise_replicates

log_to_file(snakemake.log[0])
summarise_replicates(
    dict(snakemake.input.items()),
    list(snakemake.params.seeds),
    dict(snakemake.params.key_columns),
    dict(snakemake.output.items()),
)
