"""Rule scale_study: one seed's sizes, the k each needs, the fitted relation, the figure."""

from vpce.io import log_to_file
from vpce.steps.scale import scale_study

log_to_file(snakemake.log[0])
scale_study(
    {name: list(files) for name, files in snakemake.input.items()},
    {"split": snakemake.params.split, "error_fractions": list(snakemake.params.error_fractions)},
    dict(snakemake.output.items()),
)
