"""Rules encode_evaluation / encode_probes: place-cell activations of observations."""

from vpce.io import log_to_file
from vpce.steps.cells import encode

log_to_file(snakemake.log[0])
encode(snakemake.input.cells, snakemake.input.features, snakemake.input.get("observations"), snakemake.output[0])
