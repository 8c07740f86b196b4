"""Rule analysis_tables: the beyond-the-paper tables over every model, and their figures."""

import pandas as pd
import pyarrow.parquet as pq

from vpce.analysis import place_field_summary
from vpce.figures import decoding_figure, place_field_statistics_figure, save_figure
from vpce.io import log_to_file, write_csv

log_to_file(snakemake.log[0])
models = snakemake.params.models
per_cell = pd.concat(
    [pq.read_table(path).to_pandas().assign(**model) for path, model in zip(snakemake.input.place_fields, models)],
    ignore_index=True,
)
summary = pd.DataFrame(
    [{**model, **place_field_summary(per_cell[(per_cell[list(model)] == pd.Series(model)).all(axis=1)])} for model in models]
)
write_csv(snakemake.output.place_fields, summary)
decoding = pd.concat([pd.read_csv(p) for p in [*snakemake.input.decoding, *snakemake.input.raw]], ignore_index=True)
write_csv(snakemake.output.decoding, decoding)
write_csv(snakemake.output.sparsity, pd.concat([pd.read_csv(p) for p in snakemake.input.sparsity], ignore_index=True))
remapping = [pd.read_csv(p) for p in snakemake.input.remapping]
write_csv(snakemake.output.remapping, pd.concat(remapping, ignore_index=True) if remapping else pd.DataFrame())
save_figure(place_field_statistics_figure(per_cell), snakemake.output.statistics_figure)
save_figure(decoding_figure(decoding), snakemake.output.decoding_figure)
