"""Rules extract_probe_features / extract_perturbed_features: several image sets in one job, each
set's feature vectors by its method."""

from vpce.io import log_to_file
from vpce.steps.features import extract_each

log_to_file(snakemake.log[0])
extract_each(
    list(zip(snakemake.input, snakemake.params.methods, snakemake.output, strict=True)),
    options={method: dict(options) for method, options in snakemake.params.options.items()},
    threads=snakemake.threads,
    batch_size=snakemake.params.read_batch_size,
)
