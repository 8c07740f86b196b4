"""Rule encode_probes: place-cell activations of every probe render a wall experiment reads."""

from vpce.io import log_to_file
from vpce.steps.cells import encode_each

log_to_file(snakemake.log[0])
encode_each(list(zip(snakemake.input.cells, snakemake.input.features, snakemake.output, strict=True)))
