"""Rule decode_raw_features: the decoder on raw features (no place cells)."""

from vpce.io import log_to_file
from vpce.steps.analysis import decode_raw_features

log_to_file(snakemake.log[0])
decode_raw_features(
    dict(snakemake.input.items()),
    snakemake.params.analysis,
    {"arena": snakemake.wildcards.arena, "method": snakemake.wildcards.method},
    snakemake.output[0],
)
