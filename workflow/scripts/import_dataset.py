"""Rules import_dataset / import_held_out_dataset: a recording into an observations file."""

from vpce.io import log_to_file
from vpce.steps.datasets import import_dataset

log_to_file(snakemake.log[0])
params = dict(snakemake.params)
import_dataset(
    snakemake.wildcards.arena,
    params.pop("entry"),
    snakemake.input.arena or None,
    params,
    snakemake.output[0],
    walk=params.pop("walk"),
)
