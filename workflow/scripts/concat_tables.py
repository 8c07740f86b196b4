"""Rule spatial_encoding_table: concatenate per-job CSV tables."""

import pandas as pd

from vpce.io import log_to_file, write_csv

log_to_file(snakemake.log[0])
write_csv(snakemake.output[0], pd.concat([pd.read_csv(path) for path in snakemake.input], ignore_index=True))
