"""Rule clustering_quality: gather the per-fit metrics into Table 1 and its figure."""

import json
from pathlib import Path

from vpce.figures import clustering_quality_figure, save_figure
from vpce.io import log_to_file, write_csv
from vpce.pipeline import quality_table

log_to_file(snakemake.log[0])
table = quality_table([json.loads(Path(path).read_text()) for path in snakemake.input])
write_csv(snakemake.output.table, table)
save_figure(clustering_quality_figure(table), snakemake.output.figure)
