"""Rule clustering_quality: gather the per-fit metrics into Table 1 and its figure."""

from vpce.io import log_to_file
from vpce.steps.cells import clustering_quality

log_to_file(snakemake.log[0])
clustering_quality(list(snakemake.input), snakemake.output.table, snakemake.output.figure)
