"""How much the paper's claims depend on what it leaves open: each claim's verdict in every
setting of the sensitivity study, and in how many settings it holds.

A setting is the whole pipeline rerun with a few config values changed (one parameter at
a time: the field of view, the image size, the exploration's bias weights, the Table 2
distance thresholds); the default setting is the run without changes. Per setting, claim and scope the
verdict over the seeds is `holds` (reproduced in every seed where it was testable), `fails`
(in none), `mixed` (in some) or `untestable` (in no seed).
"""

from __future__ import annotations

import pandas as pd

VERDICTS = ("holds", "mixed", "fails", "untestable")
CLAIM_KEY = ["claim", "text", "scope"]


def setting_verdicts(claims: pd.DataFrame) -> pd.DataFrame:
    """One row per setting, claim and scope (`claims`: the claims tables of every setting and
    seed, with `setting` and `seed` columns): seeds, testable and reproduced counts, verdict."""
    reproduced = claims["reproduced"].map({True: True, False: False, "True": True, "False": False})
    claims = claims.assign(testable=reproduced.notna(), held=reproduced.fillna(False).astype(bool))
    table = claims.groupby(["setting", *CLAIM_KEY], sort=False).agg(
        n_seeds=("seed", "nunique"), n_testable=("testable", "sum"), n_reproduced=("held", "sum")
    )
    table = table.reset_index()
    table["verdict"] = [
        verdict_of(int(testable), int(held))
        for testable, held in zip(table["n_testable"], table["n_reproduced"], strict=True)
    ]
    return table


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
    for key, group in verdicts.groupby(CLAIM_KEY, sort=False):
        by_setting = dict(zip(group["setting"], group["verdict"], strict=True))
        default = by_setting.pop(default_setting, "untestable")
        counts = {verdict: sum(v == verdict for v in by_setting.values()) for verdict in VERDICTS}
        row = {
            **dict(zip(CLAIM_KEY, key, strict=True)),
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
    testable = row["n_settings"] - row["n_untestable"]
    default = {"holds": "holds", "fails": "fails", "mixed": "holds in some seeds", "untestable": "is untestable"}[
        row["default"]
    ]
    text = f"{default} by default; holds in {row['n_holds']} of {testable} testable settings"
    if row["not_holding_in"]:
        text += f" (not in {row['not_holding_in']})"
    return text
