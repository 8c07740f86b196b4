"""Rule paper_comparison: paper vs this run, and the claim checks."""

import pandas as pd
import yaml

from vpce.claims import check_claims, compare_table1, compare_table2, compare_wall_tests, paper_wall_tests
from vpce.io import log_to_file, write_csv

log_to_file(snakemake.log[0])
with open(snakemake.input.published) as handle:
    published = yaml.safe_load(handle)
quality = pd.read_csv(snakemake.input.quality)
spatial = pd.read_csv(snakemake.input.spatial)
wall_tests = pd.read_csv(snakemake.input.wall_tests)
write_csv(snakemake.output.table1, compare_table1(quality, published))
write_csv(snakemake.output.table2, compare_table2(spatial, published))
write_csv(snakemake.output.wall_tests, compare_wall_tests(wall_tests, published))
write_csv(snakemake.output.claims, check_claims(published, quality, spatial, wall_tests))
write_csv(snakemake.output.paper_df, paper_wall_tests(published))
