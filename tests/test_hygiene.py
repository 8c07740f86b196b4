"""Workflow hygiene: snakefmt formatting and Snakemake's linter (with the documented exception)."""

from __future__ import annotations

import subprocess

from conftest import REPO, SMOKE_CONFIG, SNAKEMAKE

# The lock file is the environment (README): no rule has a per-rule conda env or container.
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."}


def test_snakefmt_clean():
    snakefmt = SNAKEMAKE.with_name("snakefmt")
    result = subprocess.run([str(snakefmt), "--check", "Snakefile", "workflow"], cwd=REPO, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_lint_has_only_the_documented_findings():
    result = subprocess.run(
        [str(SNAKEMAKE), "--lint", "--configfile", str(SMOKE_CONFIG)], cwd=REPO, capture_output=True, text=True
    )
    findings = {line.strip()[2:].rstrip(":") for line in (result.stdout + result.stderr).splitlines() if line.strip().startswith("* ")}
    assert findings <= ACCEPTED_LINTS, findings - ACCEPTED_LINTS
