"""Rule model_robustness: one model's code under every perturbation."""

from vpce.io import log_to_file
from vpce.steps.files import model_of
from vpce.steps.robustness import model_robustness

log_to_file(snakemake.log[0])
model_robustness(
    files=dict(snakemake.input.items()),
    perturbations=list(snakemake.params.perturbations),
    model=model_of(snakemake.wildcards),
    settings=dict(snakemake.params.settings),
    output=snakemake.output[0],
)
