"""Rule fit_cells: k-means place cells on the formation split, plus Table 1 metrics."""

import json

from vpce.io import atomic_output, log_to_file, write_table
from vpce.pipeline import fit_cells

log_to_file(snakemake.log[0])
cells, quality = fit_cells(
    features_file=snakemake.input.features,
    observations_file=snakemake.input.observations,
    k=int(snakemake.wildcards.k),
    options=dict(snakemake.params.options),
    random_state=snakemake.params.random_state,
)
quality.update(arena=snakemake.wildcards.arena, method=snakemake.wildcards.method, k=int(snakemake.wildcards.k))
write_table(snakemake.output.cells, cells)
with atomic_output(snakemake.output.quality) as temporary:
    temporary.write_text(json.dumps(quality, sort_keys=True, indent=1))
