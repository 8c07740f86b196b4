"""Rule scale_arena: one size's arena file, the template's plan at its circumradius."""

from vpce.io import log_to_file
from vpce.steps.scale import scale_arena

log_to_file(snakemake.log[0])
scale_arena(
    snakemake.input.template,
    snakemake.params.circumradius,
    snakemake.wildcards.arena,
    snakemake.params.passage_m,
    snakemake.output[0],
)
