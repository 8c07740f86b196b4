"""benchmarks/job_seconds.py reads a Snakemake log right: job times, threads, free cores."""

from __future__ import annotations

import importlib.util
import tempfile
from pathlib import Path

from conftest import REPO

SPEC = importlib.util.spec_from_file_location("job_seconds", REPO / "benchmarks/job_seconds.py")
job_seconds = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(job_seconds)

LOG = """Provided cores: 2
[Sun Dec 13 19:00:00 2026]
rule simulate:
    jobid: 1
    threads: 1
[Sun Dec 13 19:00:00 2026]
rule extract_features:
    jobid: 2
    threads: 2
[Sun Dec 13 19:00:04 2026]
Finished jobid: 2 (Rule: extract_features)
[Sun Dec 13 19:00:10 2026]
Finished jobid: 1 (Rule: simulate)
[Sun Dec 13 19:00:10 2026]
rule all:
    jobid: 0
[Sun Dec 13 19:00:11 2026]
Finished jobid: 0 (Rule: all)
"""


def test_jobs_threads_and_the_seconds_with_a_free_core(tmp_path):
    log = tmp_path / "run.snakemake.log"
    log.write_text(LOG)
    jobs, wall, cores = job_seconds.job_times(log)
    assert (wall, cores) == (11.0, 2)
    assert jobs.set_index("rule")["seconds"].to_dict() == {"extract_features": 4.0, "simulate": 10.0, "all": 1.0}
    assert jobs.set_index("rule")["threads"].to_dict() == {"extract_features": 2, "simulate": 1, "all": 1}
    # seconds 0-3: 3 threads busy; 4-9: 1 (a free core); 10: 1 (the target rule).
    assert job_seconds.seconds_with_a_free_core(jobs, wall, cores) == 6 + 1


def test_the_suites_jobs_count_a_copied_log_once():
    """benchmarks/suite_jobs.py: a DAG test's copy of the shared run carries its log, which
    counts once, under the shared run's path; the copy's own run counts as a run of its own,
    and so does another run's log of the same name but other content. The made-up logs lie
    outside the test run's directory, which the benchmark reads afterwards: in `tmp_path`
    they counted as 9 of its jobs."""
    spec = importlib.util.spec_from_file_location("suite_jobs", REPO / "benchmarks/suite_jobs.py")
    suite_jobs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(suite_jobs)
    with tempfile.TemporaryDirectory() as scratch:
        _count_made_up_logs(suite_jobs, Path(scratch))


def _count_made_up_logs(suite_jobs, root: Path) -> None:
    for workdir in ("smoke", "popen-gw0/copy0/run"):
        logs = root / workdir / ".snakemake/log"
        logs.mkdir(parents=True)
        (logs / "2026-12-13T190000.000000.snakemake.log").write_text(LOG)
    own = LOG.replace("rule simulate:", "rule fit_cells:").replace("(Rule: simulate)", "(Rule: fit_cells)")
    (root / "popen-gw0/copy0/run/.snakemake/log/2026-12-13T190100.000000.snakemake.log").write_text(own)
    (root / "popen-gw0/other/.snakemake/log").mkdir(parents=True)  # another run, the same log name
    other = own.replace("19:00:", "19:30:")
    (root / "popen-gw0/other/.snakemake/log/2026-12-13T190000.000000.snakemake.log").write_text(other)
    runs, rules, copies = suite_jobs.suite_jobs(root)
    assert copies == 1 and runs["jobs"].tolist() == [3, 3, 3]
    assert runs["run"].str.startswith("smoke (").sum() == 1, runs["run"]  # the shared run's own path
    assert rules.set_index("rule")["jobs"].to_dict() == {"all": 3, "extract_features": 3, "fit_cells": 2, "simulate": 1}
    assert runs["job_seconds"].sum() == 3 * 15.0
