"""Workflow hygiene: snakefmt formatting and Snakemake's linter (with the documented exception)."""

from __future__ import annotations

import re
import subprocess

from conftest import REPO, SMOKE_CONFIG, SNAKEMAKE

# The lock file is the environment (README): no rule has a per-rule conda env or container.
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."}


def test_snakefmt_clean():
    snakefmt = SNAKEMAKE.with_name("snakefmt")
    result = subprocess.run(
        [str(snakefmt), "--check", "Snakefile", "workflow"], cwd=REPO, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_ruff_lint_and_format_clean():
    """The Python code passes ruff's linter and formatter, configured in pyproject.toml."""
    ruff = SNAKEMAKE.with_name("ruff")
    config = (REPO / "pyproject.toml").read_text()
    assert "[tool.ruff.lint]" in config and "select" in config
    for command in (["check", "--no-cache", "."], ["format", "--check", "--no-cache", "."]):
        result = subprocess.run([str(ruff), *command], cwd=REPO, capture_output=True, text=True)
        assert result.returncode == 0, result.stdout + result.stderr


def test_lint_has_only_the_documented_findings():
    """The linter ran over every rule with a script, and found only the documented lint."""
    result = subprocess.run(
        [str(SNAKEMAKE), "--lint", "--configfile", str(SMOKE_CONFIG)], cwd=REPO, capture_output=True, text=True
    )
    output = result.stdout + result.stderr
    findings = {line.strip()[2:].rstrip(":") for line in output.splitlines() if line.strip().startswith("* ")}
    linted = set(re.findall(r"^Lints for rule (\w+) ", output, re.M))
    listed = subprocess.run(
        [str(SNAKEMAKE), "--list-rules", "--configfile", str(SMOKE_CONFIG)], cwd=REPO, capture_output=True, text=True
    ).stdout.split()
    rules_with_scripts = set()  # those the smoke config defines (some rules only exist with an opt-in study)
    for path in (REPO / "workflow/rules").glob("*.smk"):
        for block in re.split(r"^\s*rule ", path.read_text(), flags=re.M)[1:]:
            if "script:" in block and block.split(":", 1)[0] in listed:
                rules_with_scripts.add(block.split(":", 1)[0])
    assert findings == ACCEPTED_LINTS, (findings, output[-2000:])
    assert linted == rules_with_scripts, linted ^ rules_with_scripts
    assert result.returncode == 1, "snakemake --lint exits 1 when it reports lints"


def test_project_files_stand_alone():
    """A user's clone has no ../shared: no project file cites it."""
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    sibling = "/".join(["shared", ""])  # spelled so that this file does not cite it
    citing = [
        name
        for name in tracked
        if name != "environment.lock"
        and (REPO / name).is_file()
        and sibling in (REPO / name).read_text(errors="replace")
    ]
    assert not citing, citing


def test_the_readme_names_the_rules_with_benchmarks():
    readme = (REPO / "README.md").read_text()
    row = next(line for line in readme.splitlines() if line.startswith("| `logs/<rule>/...log`, `benchmarks/"))
    named = set(re.findall(r"`(\w+)`", row.split("heavy rules only:")[1]))
    benchmarked = set()
    for path in (REPO / "workflow/rules").glob("*.smk"):
        for block in re.split(r"^\s*rule ", path.read_text(), flags=re.M)[1:]:
            if "    benchmark:" in block:
                benchmarked.add(block.split(":", 1)[0])
    assert named == benchmarked


def test_config_key_table_is_one_table():
    """A blank line inside a Markdown table ends it: the keys after it render as text."""
    lines = (REPO / "config/README.md").read_text().splitlines()
    rows = [i for i, line in enumerate(lines) if line.startswith("| `")]
    assert rows and all(lines[i].startswith("|") for i in range(rows[0], rows[-1] + 1))


def test_the_lock_holds_one_opencv_and_the_readme_installs_it_as_locked():
    lock = (REPO / "environment.lock").read_text()
    pins = re.findall(r"^([A-Za-z0-9_.-]+)==", lock, re.M)
    assert "opencv-python-headless" in pins and "opencv-python" not in pins
    assert "--override overrides.txt" in lock.splitlines()[1]
    readme = (REPO / "README.md").read_text()
    assert readme.count("pip install --no-deps --require-hashes -r environment.lock") == 2
    assert "pip install --no-deps --require-hashes -r environment.lock" in (REPO / ".ci/run").read_text()
