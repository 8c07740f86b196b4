"""Rule summarise_replicates: one table across seeds (mean, 95 % CI, n_seeds)."""

from vpce.io import log_to_file
from vpce.steps.report import summarise_replicates

log_to_file(snakemake.log[0])
summarise_replicates(
    list(snakemake.input), list(snakemake.params.seeds), list(snakemake.params.key_columns), snakemake.output[0]
)
