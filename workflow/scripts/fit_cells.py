"""Rule fit_cells: k-means place cells on the formation split, their Table 1 metrics and
the activations of the evaluation split."""

from vpce.io import log_to_file
from vpce.steps.cells import fit_cells
from vpce.steps.files import model_of

log_to_file(snakemake.log[0])
fit_cells(
    features_file=snakemake.input.features,
    observations_file=snakemake.input.observations,
    model=model_of(snakemake.wildcards),
    options=dict(snakemake.params.options),
    random_state=snakemake.params.random_state,
    cells_output=snakemake.output.cells,
    quality_output=snakemake.output.quality,
    evaluation_output=snakemake.output.evaluation,
)
