"""Rule summarise_claims: claims held per seed, and every seed's provenance."""

from vpce.io import log_to_file
from vpce.steps.report import summarise_claims

log_to_file(snakemake.log[0])
summarise_claims(
    list(snakemake.input.claims),
    list(snakemake.input.run_info),
    list(snakemake.params.seeds),
    snakemake.output.claims,
    snakemake.output.run_info,
)
