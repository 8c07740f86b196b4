"""Rule perturb: the query poses under every perturbation, at each of its strengths."""

from vpce.io import log_to_file
from vpce.steps.robustness import perturb_each

log_to_file(snakemake.log[0])
perturb_each(
    walk_file=snakemake.input.walk,
    arena_file=snakemake.input.arena or None,
    perturbations=list(zip(snakemake.params.perturbations, snakemake.output, strict=True)),
    settings={name: dict(settings) for name, settings in snakemake.params.settings.items()},
)
