"""How much the paper's claims depend on what it leaves open: each claim's verdict in every
setting of the sensitivity study, and in how many settings it holds.

A setting is the whole pipeline rerun with a few config values changed (one parameter at
a time: the field of view, the image size, the exploration's bias weights, the Table 2
distance thresholds); the default setting is the run without changes. Per setting, claim and
scope the verdict over the seeds is `holds` (reproduced in every seed where it was testable),
`fails` (in none), `mixed` (in some), `untestable` (in no seed), or `missing` where the
setting's run does not make the claim at all.
"""

from __future__ import annotations

import pandas as pd

from vpce.analysis.replicates import summarise_claims

VERDICTS = ("holds", "mixed", "fails", "untestable", "missing")
CLAIM_KEY = ["claim", "scope"]


def setting_verdicts(claims: dict[str, list[pd.DataFrame]], seeds: list[int]) -> pd.DataFrame:
    """One row per setting and claim and scope that any setting's tables have (`claims`:
    setting -> its claims tables in `seeds` order): seeds, testable and reproduced counts
    (`vpce.analysis.replicates.summarise_claims`), and the verdict; `missing` where a
    setting's tables lack the claim (a setting that changes which models or arenas exist)."""
    tables = [summarise_claims(frames, seeds).assign(setting=setting) for setting, frames in claims.items()]
    found = pd.concat(tables, ignore_index=True)
    texts = found.drop_duplicates(CLAIM_KEY)[[*CLAIM_KEY, "text"]]
    grid = pd.DataFrame({"setting": list(claims)}).merge(texts, how="cross")
    table = grid.merge(found.drop(columns="text"), on=["setting", *CLAIM_KEY], how="left")
    missing = table["n_seeds"].isna()
    counts = ["n_seeds", "n_testable", "n_reproduced"]
    table[counts] = table[counts].fillna(0).astype(int)
    table["verdict"] = [
        "missing" if gone else verdict_of(testable, held)
        for gone, testable, held in zip(missing, table["n_testable"], table["n_reproduced"], strict=True)
    ]
    return table[["setting", "claim", "text", "scope", *counts, "verdict"]]


def verdict_of(n_testable: int, n_reproduced: int) -> str:
    if n_testable == 0:
        return "untestable"
    if n_reproduced == n_testable:
        return "holds"
    return "fails" if n_reproduced == 0 else "mixed"


def claim_sensitivity(verdicts: pd.DataFrame, default_setting: str) -> pd.DataFrame:
    """One row per claim and scope: its verdict in the run without changes
    (`default_setting`), how many of the other settings give each verdict, the settings
    where it does not hold, and a sentence."""
    rows = []
    for key, group in verdicts.groupby(CLAIM_KEY, sort=False, dropna=False):
        by_setting = dict(zip(group["setting"], group["verdict"], strict=True))
        default = by_setting.pop(default_setting)
        counts = {verdict: sum(v == verdict for v in by_setting.values()) for verdict in VERDICTS}
        row = {
            **dict(zip(CLAIM_KEY, key, strict=True)),
            "text": group["text"].iloc[0],
            "default": default,
            "n_settings": len(by_setting),
            **{f"n_{verdict}": count for verdict, count in counts.items()},
            "not_holding_in": ", ".join(name for name, v in by_setting.items() if v in ("fails", "mixed")),
        }
        row["statement"] = sensitivity_statement(row)
        rows.append(row)
    return pd.DataFrame(rows)


def sensitivity_statement(row: dict) -> str:
    """The verdict of one claim across settings, in words."""
    testable = row["n_settings"] - row["n_untestable"] - row["n_missing"]
    default = {
        "holds": "holds",
        "fails": "fails",
        "mixed": "holds in some seeds",
        "untestable": "is untestable",
        "missing": "is not made",
    }[row["default"]]
    text = f"{default} by default; holds in {row['n_holds']} of {testable} testable settings"
    if row["not_holding_in"]:
        text += f" (not in {row['not_holding_in']})"
    if row["n_missing"]:
        text += f"; not made in {row['n_missing']}"
    return text
