"""Shared fixtures: the repository's shipped resources and a scratch Snakemake working directory."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
SMOKE_CONFIG = REPO / "tests" / "smoke" / "config.yaml"
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


def load_smoke_config() -> dict:
    """A fresh copy each call: tests change it freely."""
    return yaml.safe_load(SMOKE_CONFIG.read_text())


@pytest.fixture
def smoke_config() -> dict:
    return load_smoke_config()


def make_workdir(path: Path, config: dict) -> Path:
    """A Snakemake working directory that shares the repo's resources but has its own results."""
    path.mkdir(parents=True, exist_ok=True)
    link = path / "resources"
    if not link.exists():
        link.symlink_to(REPO / "resources")
    (path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def run_snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    command = [
        str(SNAKEMAKE),
        "--snakefile",
        str(REPO / "Snakefile"),
        "--directory",
        str(workdir),
        "--configfile",
        str(workdir / "config.yaml"),
        "--cores",
        "2",
        *args,
    ]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    result = subprocess.run(command, capture_output=True, text=True, env=env)
    if check and result.returncode != 0:
        raise AssertionError(f"snakemake failed ({result.returncode}):\n{result.stdout}\n{result.stderr}")
    return result


@pytest.fixture
def workdir_factory(tmp_path):
    def factory(config: dict, name: str = "work") -> Path:
        return make_workdir(tmp_path / name, config)

    return factory
