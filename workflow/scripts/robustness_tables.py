"""Rule robustness_tables: every model's robustness, where each breaks, and the figure."""

from vpce.io import log_to_file
from vpce.steps.robustness import robustness_tables

log_to_file(snakemake.log[0])
robustness_tables(list(snakemake.input), snakemake.params.figure_k, dict(snakemake.output.items()))
