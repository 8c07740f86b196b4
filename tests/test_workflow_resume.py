"""A second seed added to a finished run, killed inside a heavy rule and resumed."""

from __future__ import annotations

import subprocess

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import across_seed_tables, copy_of_smoke_run, make_workdir, run_snakemake, seed_dir, snakemake_command

pytestmark = [pytest.mark.workflow, pytest.mark.xdist_group("dag_b")]


def start_killed_run(workdir, wait_for):
    """Start Snakemake in `workdir`, SIGKILL its process group a second after a file matching
    `wait_for` (a glob under workdir) appears, i.e. inside that job; return the file."""
    import os
    import signal
    import time

    command, env = snakemake_command(workdir)
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True, env=env
    )
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and not (found := list(workdir.glob(wait_for))):
        time.sleep(0.2)
    assert found, f"{wait_for} never appeared"
    time.sleep(1.0)  # inside the job
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    return found[0]


def test_a_second_seed_killed_in_a_heavy_rule_resumes_and_joins_the_across_seed_tables(smoke_run, tmp_path):
    """A second seed added to a copy of the smoke run (the shared run stays as it was) and
    SIGKILLed inside its first CNN job, then started again: the run finishes, leaves no
    temporary file, and every across-seed table holds both seeds. The killed arena's branch
    of that seed (its walk, both feature files, every model's cells, activations and Table 2
    rows, its groups and its arena view) is byte-identical to an uninterrupted run of the
    same files from an empty results/: the proof that a resumed run and a fresh one with
    the same config and seed give the same Parquet, CSV and PNG bytes. (The old separate
    kill-and-resume run of the whole DAG cost one more smoke DAG.)

    The two-seed run has `analysis.enabled: false`: the place-field analysis and its
    held-out walks (21 of the 56 jobs that adding the second seed runs) are not what a
    resume proves, and the run then checks the workflow without them: both seeds' claims
    lose their place-cell rows."""
    workdir = copy_of_smoke_run(smoke_run, tmp_path / "two_seeds")
    config = smoke_run[1]
    single = pd.read_csv(workdir / "results/tables/clustering_quality.csv")
    assert (single["n_seeds"] == 1).all() and single["silhouette_ci95_low"].isna().all()
    per_seed = pd.read_csv(seed_dir(workdir, config) / "tables/clustering_quality.csv")
    assert np.allclose(single["silhouette"], per_seed["silhouette"])
    seeds = [config["seeds"][0], config["seeds"][0] + 1]
    two_seeds = dict(config, seeds=seeds, analysis=dict(config["analysis"], enabled=False))
    (workdir / "config.yaml").write_text(yaml.safe_dump(two_seeds, sort_keys=False))
    second = workdir / f"results/seed{seeds[1]}"

    killed_log = start_killed_run(workdir, f"results/seed{seeds[1]}/logs/extract_features/*.cnn.log")
    assert not (second / "tables/claims.csv").exists(), "the run finished before it could be killed"
    run_snakemake(workdir, "--unlock")
    run_snakemake(workdir, "--rerun-incomplete")
    assert not list((workdir / "results").rglob(".*.tmp-*"))
    finished = run_snakemake(workdir, "-n")
    assert "Nothing to be done" in finished.stdout + finished.stderr
    assert not list(second.glob("*/held_out")) and not (second / "tables/place_fields.csv").exists()

    arena = killed_log.name.split(".")[0]
    branch = f"results/seed{seeds[1]}/{arena}"
    files = [f"{branch}/observations.parquet", f"{branch}/experiments/spatial_groups.parquet"]
    files.append(f"results/seed{seeds[1]}/figures/arena_views/{arena}.png")
    for method in config["features"]["methods"]:
        files.append(f"{branch}/features/{method}.parquet")
        for k in config["cells"]["k"]:
            files += [
                f"{branch}/cells/{method}_k{k}.parquet",
                f"{branch}/activations/{method}_k{k}/evaluation.parquet",
                f"{branch}/experiments/spatial_encoding/{method}_k{k}.csv",
            ]
    uninterrupted = make_workdir(tmp_path / "uninterrupted", two_seeds)
    run_snakemake(uninterrupted, *files)
    different = [name for name in files if (workdir / name).read_bytes() != (uninterrupted / name).read_bytes()]
    assert not different, different

    summary = pd.read_csv(workdir / "results/tables/clustering_quality.csv")
    assert (summary["n_seeds"] == 2).all()
    summarised = across_seed_tables(workdir, second / "tables")
    assert len(summarised) >= 8, list(summarised)
    for name, table in summarised.items():
        assert (table["n_seeds"] == 2).all(), name
    other = pd.read_csv(second / "tables/clustering_quality.csv")
    both = np.vstack([per_seed["silhouette"], other["silhouette"]])
    np.testing.assert_allclose(summary["silhouette"], both.mean(axis=0), rtol=1e-5)
    assert (summary["silhouette_ci95_low"] <= summary["silhouette"]).all()
    assert (summary["silhouette"] <= summary["silhouette_ci95_high"]).all()
    claims = pd.read_csv(workdir / "results/tables/claims.csv")
    assert (claims["n_seeds"] == 2).all() and (claims["n_reproduced"] <= claims["n_testable"]).all()
    assert "cells_are_place_cells" not in set(claims["claim"])
    first_claims = pd.read_csv(seed_dir(workdir, config) / "tables/claims.csv")
    shared_claims = pd.read_csv(seed_dir(smoke_run[0], config) / "tables/claims.csv")
    assert set(first_claims["claim"]) == set(shared_claims["claim"]) - {"cells_are_place_cells"}
    assert not np.array_equal(per_seed["silhouette"], other["silhouette"]), "seeds must be independent replicates"
