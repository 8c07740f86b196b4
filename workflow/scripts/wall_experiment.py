"""Rule wall_experiment: same- vs opposite-side similarities and t-tests of one experiment."""

from vpce.io import log_to_file, write_csv, write_table
from vpce.pipeline import wall_experiment

import pyarrow as pa

log_to_file(snakemake.log[0])
values, tests = wall_experiment(snakemake.wildcards.experiment, dict(snakemake.input.items()), snakemake.params.seed)
write_table(snakemake.output["values"], pa.Table.from_pandas(values, preserve_index=False))
write_csv(snakemake.output.tests, tests)
