"""Rule scale_relation: the exponent of k needed against free area across seeds."""

from vpce.io import log_to_file
from vpce.steps.scale import scale_relation

log_to_file(snakemake.log[0])
scale_relation(
    {name: list(files) for name, files in snakemake.input.items()},
    list(snakemake.params.seeds),
    dict(snakemake.output.items()),
)
