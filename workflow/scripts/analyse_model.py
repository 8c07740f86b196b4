"""Rule analyse_model: place-field statistics, decoding with baselines and sparsity of one model."""

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from vpce.analysis import decoding_rows, load_model, model_rng, place_field_table, sparsity_rows
from vpce.decoding import DecoderSpec
from vpce.io import log_to_file, read_vectors, write_csv, write_table
from vpce.place_fields import RateMapSpec

log_to_file(snakemake.log[0])
arena, method, k = snakemake.wildcards.arena, snakemake.wildcards.method, int(snakemake.wildcards.k)
settings, seed = snakemake.params.analysis, snakemake.params.seed
decoder = DecoderSpec(**{**settings["decoder"], "recall_radii_m": tuple(settings["decoder"]["recall_radii_m"])})
data = load_model(snakemake.input.observations, snakemake.input.features, snakemake.input.cells)

cells = place_field_table(
    data,
    RateMapSpec(**settings["rate_maps"]),
    settings["n_shuffles"],
    settings["shuffle_mode"],
    settings["field_threshold_fraction"],
    settings["field_min_bins"],
    model_rng(seed, "shuffles", arena, method, k),
)
write_table(snakemake.output.place_fields, pa.Table.from_pandas(cells, preserve_index=False))

model = {"arena": arena, "method": method, "k": k}
decoding = pd.DataFrame(decoding_rows(data, decoder, model_rng(seed, "decoding", arena, method, k)))
write_csv(snakemake.output.decoding, decoding.assign(**model))

wall_probes = {}
for name in snakemake.params.experiments:
    probes = pq.read_table(snakemake.input[f"{name}.probes"], columns=["obs_id", "stop", "x", "y", "heading", "side"]).to_pandas()
    _, probe_features = read_vectors(snakemake.input[f"{name}.features"], "feature")
    wall_probes[name] = (probes, probe_features)
groups = pq.read_table(snakemake.input.groups).to_pandas()
sparsity = pd.DataFrame(sparsity_rows(data, settings["sparsity_variants"], groups, decoder, wall_probes,
                                      model_rng(seed, "sparsity_permutation", arena, method, k)))
write_csv(snakemake.output.sparsity, sparsity.assign(**model))
