"""Rule encode_probes: place-cell activations of a probe set."""

from vpce.io import log_to_file
from vpce.steps.cells import encode

log_to_file(snakemake.log[0])
encode(snakemake.input.cells, snakemake.input.features, None, snakemake.output[0])
