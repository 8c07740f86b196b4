"""Rule place_field_gallery: rate maps of the best, median and worst cells of one model, and
the best cell beside an ideal RatInABox place cell."""

from vpce.io import log_to_file
from vpce.steps.analysis import place_field_gallery

log_to_file(snakemake.log[0])
place_field_gallery(
    snakemake.input.arena or None,
    dict(snakemake.input.items()),
    snakemake.params.analysis,
    snakemake.params.model,
    dict(snakemake.output.items()),
)
