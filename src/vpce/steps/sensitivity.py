"""Steps of `rules/sensitivity.smk`: every setting's claims side by side, and in how many
settings each claim holds (`vpce.analysis.sensitivity`)."""

from __future__ import annotations

import pandas as pd

from vpce.analysis.sensitivity import claim_sensitivity, setting_verdicts
from vpce.config import DEFAULT_SETTING
from vpce.io import write_csv


def sensitivity_tables(claim_files: dict[str, list[str]], seeds: list[int], changes: dict, outputs: dict) -> None:
    """`claim_files`: setting -> its claims tables in `seeds` order (the default run's under
    `DEFAULT_SETTING`); `changes`: setting -> its config values; writes the verdict of every
    claim in every setting, the per-claim summary and the figure."""
    from vpce.figures import save_figure, sensitivity_figure

    claims = pd.concat(
        [
            pd.read_csv(path).assign(setting=setting, seed=seed)
            for setting, files in claim_files.items()
            for path, seed in zip(files, seeds, strict=True)
        ],
        ignore_index=True,
    )
    verdicts = setting_verdicts(claims)
    described = {DEFAULT_SETTING: "none", **{name: describe(values) for name, values in changes.items()}}
    verdicts.insert(1, "changes", verdicts["setting"].map(described))
    write_csv(outputs["table"], verdicts)
    write_csv(outputs["summary"], claim_sensitivity(verdicts, DEFAULT_SETTING))
    save_figure(sensitivity_figure(verdicts, list(claim_files)), outputs["figure"])


def describe(values: dict) -> str:
    """A setting's config values as `key=value; key=value`."""
    return "; ".join(f"{key}={value}" for key, value in values.items())
