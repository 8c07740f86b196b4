"""Rule place_field_gallery: rate maps of the best, median and worst cells of one model."""

import pyarrow.parquet as pq

from vpce.analysis import load_model
from vpce.arena import load_arena
from vpce.figures import place_field_gallery, save_figure
from vpce.io import log_to_file
from vpce.place_fields import RateMapSpec, rate_maps

log_to_file(snakemake.log[0])
data = load_model(snakemake.input.observations, snakemake.input.features, snakemake.input.cells)
spec = RateMapSpec(**snakemake.params.rate_maps)
maps, _ = rate_maps(data.poses["x"].to_numpy(), data.poses["y"].to_numpy(), data.cells.transform(data.features), spec)
cells = pq.read_table(snakemake.input.place_fields).to_pandas()
model = snakemake.params.model
title = f"{model['arena']} arena, {model['method']} features, k = {model['k']}"
save_figure(place_field_gallery(load_arena(snakemake.input.arena), maps, spec, cells, title), snakemake.output[0])
