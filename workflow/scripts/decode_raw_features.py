"""Rule decode_raw_features: the decoder on raw features (no place cells)."""

import pandas as pd

from vpce.analysis import raw_feature_decoding
from vpce.decoding import DecoderSpec
from vpce.io import log_to_file, write_csv

log_to_file(snakemake.log[0])
settings = snakemake.params.decoder
spec = DecoderSpec(**{**settings, "recall_radii_m": tuple(settings["recall_radii_m"])})
row = raw_feature_decoding(snakemake.input.observations, snakemake.input.features, spec)
write_csv(snakemake.output[0], pd.DataFrame([row]).assign(arena=snakemake.wildcards.arena, method=snakemake.wildcards.method))
