"""Rules extract_features / extract_held_out_features: images in Parquet -> feature vectors."""

from vpce.io import log_to_file
from vpce.steps.features import extract_features

log_to_file(snakemake.log[0])
extract_features(
    images_file=snakemake.input[0],
    method=snakemake.wildcards.method,
    options=dict(snakemake.params.options),
    threads=snakemake.threads,
    batch_size=snakemake.params.read_batch_size,
    output=snakemake.output[0],
)
