"""Rule draw_groups: the spatial-encoding references and groups of one arena."""

from vpce.io import log_to_file
from vpce.steps.experiments import draw_spatial_groups

log_to_file(snakemake.log[0])
draw_spatial_groups(
    snakemake.input[0],
    dict(snakemake.params.spec),
    snakemake.params.seed,
    snakemake.wildcards.arena,
    snakemake.params.stream_name,
    snakemake.output[0],
)
