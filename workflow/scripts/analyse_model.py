"""Rule analyse_model: place-field statistics, decoding with baselines and sparsity of one model."""

from vpce.io import log_to_file
from vpce.steps.analysis import analyse_model

log_to_file(snakemake.log[0])
analyse_model(
    files=dict(snakemake.input.items()),
    model={"arena": snakemake.wildcards.arena, "method": snakemake.wildcards.method, "k": int(snakemake.wildcards.k)},
    settings=snakemake.params.analysis,
    seed=snakemake.params.seed,
    experiments=snakemake.params.experiments,
    outputs=dict(snakemake.output.items()),
)
