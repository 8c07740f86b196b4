"""Rule summarise_replicates: one table across seeds (mean, 95 % CI, n_seeds)."""

import pandas as pd

from vpce.io import log_to_file, write_csv
from vpce.replicates import summarise

log_to_file(snakemake.log[0])
frames = [pd.read_csv(path) for path in snakemake.input]
write_csv(snakemake.output[0], summarise(frames, list(snakemake.params.seeds), list(snakemake.params.key_columns)))
