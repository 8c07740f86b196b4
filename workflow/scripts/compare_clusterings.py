"""Rule compare_clusterings: the clusterings beyond k-means beside it, a table and its figure."""

from vpce.io import log_to_file
from vpce.steps.cells import compare_clusterings

log_to_file(snakemake.log[0])
compare_clusterings(
    dict(snakemake.input.items()),
    snakemake.params.dense_variant,
    snakemake.output.table,
    snakemake.output.figure,
)
