"""The DAG end to end on the smoke config: every output, column, log and benchmark."""

from __future__ import annotations

import pandas as pd
import pyarrow.parquet as pq
import pytest

from vpce.io import decode_depth_png, decode_rgb_png

from conftest import run_snakemake

pytestmark = pytest.mark.workflow

OBSERVATION_COLUMNS = ["obs_id", "stop", "x", "y", "theta", "heading", "split", "rgb_png", "depth_png"]


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory, smoke_config):
    from conftest import make_workdir

    workdir = make_workdir(tmp_path_factory.mktemp("smoke"), smoke_config)
    run_snakemake(workdir)
    return workdir, smoke_config


def test_dry_run_of_a_finished_run_has_nothing_to_do(smoke_run):
    workdir, _ = smoke_run
    result = run_snakemake(workdir, "-n")
    assert "Nothing to be done" in result.stdout + result.stderr


def test_observations(smoke_run):
    workdir, config = smoke_run
    for arena in config["arenas"]:
        path = workdir / f"results/{arena}/observations.parquet"
        frame = pq.read_table(path).to_pandas()
        assert list(frame.columns) == OBSERVATION_COLUMNS
        assert len(frame) > 0 and len(frame) % 8 == 0
        rgb = decode_rgb_png(frame["rgb_png"].iloc[0])
        depth = decode_depth_png(frame["depth_png"].iloc[0])
        assert rgb.shape == (config["camera"]["height"], config["camera"]["width"], 3)
        assert depth.shape == rgb.shape[:2] and 0 < depth.min() and depth.max() <= config["camera"]["far"] + 1e-3
        log = (workdir / f"results/logs/simulate/{arena}.log").read_text()
        assert "rendered" in log and "img/s" in log
        bench = pd.read_csv(workdir / f"results/benchmarks/simulate/{arena}.tsv", sep="\t")
        assert "max_rss" in bench.columns


def test_probes_and_arena_figures(smoke_run):
    workdir, config = smoke_run
    for probe_set, arenas in config["probes"].items():
        for arena in arenas:
            frame = pq.read_table(workdir / f"results/{arena}/probes/{probe_set}.parquet").to_pandas()
            assert "side" in frame.columns and set(frame["split"]) == {"probe"}
            assert (workdir / f"results/figures/arenas/{arena}.png").stat().st_size > 1000
