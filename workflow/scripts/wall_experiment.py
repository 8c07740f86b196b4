"""Rule wall_experiment: same- vs opposite-side similarities and tests of one experiment."""

from vpce.io import log_to_file
from vpce.steps.experiments import wall_experiment

log_to_file(snakemake.log[0])
wall_experiment(
    snakemake.wildcards.experiment,
    snakemake.params.experiment,
    dict(snakemake.input.items()),
    snakemake.params.seed,
    snakemake.output["values"],
    snakemake.output.tests,
)
