"""Rule summarise_study_claims: the opt-in studies' claims across seeds."""

from vpce.io import log_to_file
from vpce.steps.report import summarise_study_claims

log_to_file(snakemake.log[0])
summarise_study_claims(
    {name: list(paths) for name, paths in snakemake.input.items()},
    snakemake.params.key_columns,
    list(snakemake.params.seeds),
    dict(snakemake.output.items()),
)
