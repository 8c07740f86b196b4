"""Rules encode_evaluation / encode_probes: place-cell activations of observations."""

from vpce.io import log_to_file, write_table
from vpce.pipeline import encode, evaluation_obs_ids

log_to_file(snakemake.log[0])
observations = snakemake.input.get("observations")
keep = evaluation_obs_ids(observations) if observations else None
write_table(snakemake.output[0], encode(snakemake.input.cells, snakemake.input.features, keep))
