"""Rule spatial_encoding: Table 2 rows of one model."""

from vpce.io import log_to_file, write_csv
from vpce.pipeline import spatial_encoding_rows

log_to_file(snakemake.log[0])
rows = spatial_encoding_rows(
    snakemake.input.groups,
    snakemake.input.activations,
    snakemake.wildcards.arena,
    snakemake.wildcards.method,
    int(snakemake.wildcards.k),
)
write_csv(snakemake.output[0], rows)
