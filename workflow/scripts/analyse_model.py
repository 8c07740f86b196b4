"""Rule analyse_model: place-field statistics, decoding with baselines and sparsity of one model."""

from vpce.io import log_to_file
from vpce.steps.analysis import analyse_model
from vpce.steps.files import model_of

log_to_file(snakemake.log[0])
analyse_model(
    files=dict(snakemake.input.items()),
    model=model_of(snakemake.wildcards),
    settings=snakemake.params.analysis,
    experiments=snakemake.params.experiments,
    stream_name=snakemake.params.stream_name,
    outputs=dict(snakemake.output.items()),
)
