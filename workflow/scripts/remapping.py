"""Rule remapping: population-vector correlation and rate remapping before vs after a wall change."""

from vpce.analysis import remapping
from vpce.io import log_to_file, write_csv
from vpce.pipeline import probe_activations

log_to_file(snakemake.log[0])
before_probes, _, before = probe_activations(snakemake.input.before_probes, snakemake.input.before_activations)
after_probes, _, after = probe_activations(snakemake.input.after_probes, snakemake.input.after_activations)
table = remapping(before_probes, before, after_probes, after)
table.insert(0, "experiment", snakemake.wildcards.experiment)
write_csv(snakemake.output[0], table)
