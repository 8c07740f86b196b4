"""Shared fixtures: the repository's shipped resources and a scratch Snakemake working directory."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
SMOKE_CONFIG = REPO / "tests" / "smoke" / "config.yaml"
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
# The two worker processes run DAG tests side by side, each Snakemake on 2 cores, so the
# cores are oversubscribed by design. OpenMP threads (torch's, scikit-learn's) that spin
# while they wait would take the CPU the other worker needs; waiting passively changes
# only what an idle thread does, not how the work is split, so no result changes. Set
# before torch loads, and inherited by every Snakemake run the tests start
# (`benchmarks/bench_wait_policy.py` measures what it saves).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def pytest_collection_modifyitems(items):
    """The workflow tests first: they are the longest work units of the worker processes
    (pyproject.toml), so they must start at once, not be dealt out last."""
    items.sort(key=lambda item: item.get_closest_marker("workflow") is None)


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """Each test file to one worker process (its module fixtures built once), except the
    workflow tests, which go to the group their file names (`xdist_group`). The two groups
    take about as long; file by file, xdist would deal the workflow files out by their
    number of tests, and the longest ones, of one test each, gathered on one worker."""
    from xdist.scheduler import LoadGroupScheduling

    class FilesAndGroups(LoadGroupScheduling):
        def _split_scope(self, nodeid: str) -> str:
            if nodeid.rfind("@") > nodeid.rfind("]"):
                return nodeid.split("@")[-1]
            return nodeid.split("::", 1)[0]

    return FilesAndGroups(config, log)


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


def snakemake_command(workdir: Path, *args: str) -> tuple[list[str], dict]:
    """(command, environment) of Snakemake on the repository's workflow in `workdir`, with its
    config.yaml, on 2 cores."""
    command = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir)]
    command += ["--configfile", str(workdir / "config.yaml"), "--cores", "2", *args]
    return command, {**os.environ, "PYTHONHASHSEED": "0"}


def run_snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    command, env = snakemake_command(workdir, *args)
    result = subprocess.run(command, capture_output=True, text=True, env=env)
    if check and result.returncode != 0:
        raise AssertionError(f"snakemake failed ({result.returncode}):\n{result.stdout}\n{result.stderr}")
    return result


@pytest.fixture
def workdir_factory(tmp_path):
    def factory(config: dict, name: str = "work") -> Path:
        return make_workdir(tmp_path / name, config)

    return factory


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory):
    """(working directory, config) of the smoke config run from empty, once for the whole
    test run: the first worker process that asks builds it under a lock, in the directory
    this run's workers share, and the others wait for it. Read it, or copy it
    (`copy_of_smoke_run`) to run Snakemake in it: other workers copy it meanwhile."""
    from filelock import FileLock

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the run's own directory, above each worker's
    workdir, done = root / "smoke", root / "smoke.done"
    with FileLock(str(root / "smoke.lock")):
        if not done.exists():
            shutil.rmtree(workdir, ignore_errors=True)  # a build that failed in another worker
            run_snakemake(make_workdir(workdir, load_smoke_config()))
            done.touch()
    return workdir, load_smoke_config()


def across_seed_tables(workdir: Path, seed_tables: Path) -> dict:
    """{name: table} of the across-seed tables (results/tables/, with `n_seeds`) that
    summarise the CSV tables of one seed's `seed_tables` directory."""
    import pandas as pd

    tables = {}
    for per_seed in sorted(seed_tables.glob("*.csv")):
        across = workdir / "results/tables" / per_seed.name
        if across.exists() and "n_seeds" in (table := pd.read_csv(across)).columns:
            tables[per_seed.stem] = table
    return tables


def seed_dir(workdir, config):
    """The branch of the smoke run's (only) seed."""
    return workdir / "results" / f"seed{config['seeds'][0]}"


def jobs_run(log: str) -> Counter:
    """How many jobs of each rule a Snakemake log says finished."""
    return Counter(line.split("(Rule: ")[1].rstrip(")") for line in log.splitlines() if "(Rule: " in line)


def rules_run(result) -> set[str]:
    """The rules of the jobs a Snakemake run finished, read from its log."""
    return set(jobs_run(result.stdout + result.stderr))


def newest_log(workdir: Path) -> str:
    """The text of the newest Snakemake log of `workdir`."""
    return max((workdir / ".snakemake/log").glob("*.snakemake.log")).read_text()


def copy_of_smoke_run(smoke_run, path, config=None):
    """A copy of the shared smoke run (copy2 keeps mtimes: nothing reruns unless the config
    changes), with `config` as its config.yaml when given; the shared run stays as it was."""
    shutil.copytree(smoke_run[0], path, symlinks=True)
    if config is not None:
        (path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def rerun_with(smoke_run, path, **sections):
    """A copy of the shared smoke run with `sections` added to its config, run again:
    (the copy, its config, the rules whose jobs ran)."""
    config = dict(smoke_run[1], **sections)
    copy = copy_of_smoke_run(smoke_run, path, config)
    return copy, config, rules_run(run_snakemake(copy))


# Per-seed tables of the models, compared row for row between a simulated arena and its
# recording (tables/coverage.csv differs in what only a simulation knows: refused moves).
ROUND_TRIP_TABLES = ["clustering_quality", "spatial_encoding", "place_fields", "decoding", "sparsity", "place_cells"]
