"""Rule clustering_claims: paired decoding tests of the clusterings beyond k-means."""

from vpce.io import log_to_file
from vpce.steps.analysis import clustering_claims

log_to_file(snakemake.log[0])
clustering_claims(
    dict(snakemake.input.items()),
    snakemake.params.labels,
    snakemake.params.seed,
    snakemake.params.decoders,
    snakemake.params.stream_names,
    snakemake.output[0],
)
