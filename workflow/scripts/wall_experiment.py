"""Rule wall_experiment: same- vs opposite-side similarities and tests of every wall experiment."""

from vpce.io import log_to_file
from vpce.steps.experiments import wall_experiments

log_to_file(snakemake.log[0])
wall_experiments(
    snakemake.params.experiments,
    dict(snakemake.input.items()),
    snakemake.params.seed,
    list(snakemake.output["values"]),
    list(snakemake.output.tests),
)
