"""Rule summarise_claims: claims held per seed, and every seed's provenance."""

import pandas as pd

from vpce.io import log_to_file, write_csv
from vpce.replicates import stack_seeds, summarise_claims

log_to_file(snakemake.log[0])
seeds = list(snakemake.params.seeds)
write_csv(snakemake.output.claims, summarise_claims([pd.read_csv(p) for p in snakemake.input.claims], seeds))
write_csv(snakemake.output.run_info, stack_seeds([pd.read_csv(p) for p in snakemake.input.run_info], seeds))
