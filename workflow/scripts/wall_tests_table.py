"""Rule wall_tests_table: every wall experiment's tests, the paper's t, p and implied d beside them."""

import pandas as pd
import yaml

from vpce.claims import with_paper_effects
from vpce.io import log_to_file, write_csv

log_to_file(snakemake.log[0])
with open(snakemake.input.published) as handle:
    published = yaml.safe_load(handle)
tests = pd.concat([pd.read_csv(path) for path in snakemake.input.tests], ignore_index=True)
write_csv(snakemake.output[0], with_paper_effects(tests, published))
