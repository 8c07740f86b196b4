"""Steps of `rules/sensitivity.smk`: every setting's claims side by side, and in how many
settings each claim holds (`vpce.analysis.sensitivity`)."""

from __future__ import annotations

import pandas as pd

from vpce.analysis.sensitivity import claim_sensitivity, setting_verdicts
from vpce.config import DEFAULT_SETTING
from vpce.io import write_csv


def sensitivity_tables(
    claim_files: list[str], settings: list[str], seeds: list[int], changes: dict, outputs: dict
) -> None:
    """`claim_files`: every setting's claims tables, setting by setting (in `settings`
    order, the default run's named `DEFAULT_SETTING`), seed by seed within one;
    `changes`: setting -> its config values. Writes the verdict of every claim in every
    setting, the per-claim summary and the figure."""
    from vpce.figures import save_figure, sensitivity_figure

    if len(claim_files) != len(settings) * len(seeds):
        raise ValueError(f"{len(claim_files)} claims tables for {len(settings)} settings x {len(seeds)} seeds")
    tables = [pd.read_csv(path) for path in claim_files]
    claims = {name: tables[i * len(seeds) : (i + 1) * len(seeds)] for i, name in enumerate(settings)}
    verdicts = setting_verdicts(claims, seeds)
    described = {DEFAULT_SETTING: "none", **{name: describe(values) for name, values in changes.items()}}
    verdicts.insert(1, "changes", verdicts["setting"].map(described))
    write_csv(outputs["table"], verdicts)
    write_csv(outputs["summary"], claim_sensitivity(verdicts, DEFAULT_SETTING))
    save_figure(sensitivity_figure(verdicts, settings), outputs["figure"])


def describe(values: dict) -> str:
    """A setting's config values as `key=value; key=value`."""
    return "; ".join(f"{key}={value}" for key, value in values.items())
