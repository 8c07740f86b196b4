"""Rule perturb: the query poses under one perturbation, at each of its strengths."""

from vpce.io import log_to_file
from vpce.steps.robustness import perturb

log_to_file(snakemake.log[0])
perturb(
    walk_file=snakemake.input.walk,
    arena_file=snakemake.input.arena or None,
    perturbation=snakemake.wildcards.perturbation,
    params=dict(snakemake.params.settings),
    output=snakemake.output[0],
)
