"""`vpce encode` checks its arguments before any work and never writes over an input."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vpce.cli import main
from vpce.encoding.place_cells import VisualPlaceCells, cells_to_table
from vpce.io import frame_table, write_table


@pytest.fixture
def files(tmp_path):
    cells = VisualPlaceCells(n_cells=2, random_state=0).fit(np.random.default_rng(0).normal(size=(20, 3)))
    cells_file = tmp_path / "cells.parquet"
    write_table(cells_file, cells_to_table(cells, {"kind": "cells", "observations": {"width": 16, "height": 16}}))
    features_file = tmp_path / "features.parquet"
    write_table(features_file, frame_table(pd.DataFrame({"obs_id": [0]}), {"kind": "features"}))
    plain = tmp_path / "plain.parquet"
    write_table(plain, frame_table(pd.DataFrame({"a": [0]}), {}).replace_schema_metadata(None))
    image = tmp_path / "image.png"
    image.write_bytes(b"not read before the checks")
    return {"cells": cells_file, "features": features_file, "plain": plain, "image": image, "dir": tmp_path}


def refusal(capsys, *argv) -> str:
    with pytest.raises(SystemExit) as stop:
        main(["encode", *map(str, argv)])
    assert stop.value.code == 2
    return capsys.readouterr().err


def test_output_over_an_input_is_refused_and_the_input_kept(files, capsys):
    before = files["cells"].read_bytes()
    message = refusal(capsys, "--cells", files["cells"], files["image"], "-o", files["cells"])
    assert "is an input" in message and str(files["cells"]) in message
    assert files["cells"].read_bytes() == before
    assert "is an input" in refusal(capsys, "--cells", files["cells"], files["image"], "-o", files["image"])


@pytest.mark.parametrize("kind, expected", [("features", "this is features"), ("plain", "not a vpce Parquet file")])
def test_the_wrong_kind_of_parquet_is_named(files, capsys, kind, expected):
    message = refusal(capsys, "--cells", files[kind], files["image"], "-o", files["dir"] / "out.parquet")
    assert "kind 'cells'" in message and expected in message and len(message) < 600


def test_bad_threads_and_a_directory_output_are_refused(files, capsys):
    out = files["dir"] / "out.parquet"
    assert "--threads 0" in refusal(capsys, "--cells", files["cells"], files["image"], "-o", out, "--threads", "0")
    assert "is a directory" in refusal(capsys, "--cells", files["cells"], files["image"], "-o", files["dir"])
    assert not out.exists()


@pytest.mark.parametrize("recorded, given, expected", [(2, None, 2), (2, 1, 1), (None, None, 1)])
def test_encode_runs_the_cnn_on_the_threads_its_features_were_computed_with(recorded, given, expected):
    """float32 convolutions sum in an order set by the thread count, so `vpce encode`
    reproduces the workflow's activations only on its thread count (the smoke run's
    `test_vpce_encode_reproduces_the_workflow` fails by 1.3e-6 at one thread on a host
    without bf16); `--threads` overrides it."""
    from vpce.cli import recorded_extractor

    extractor = {"backbone": "efficientnet_lite0", "precision": "fp32"}
    if recorded is not None:
        extractor["threads"] = recorded
    options = {"backbone": "auto", "weights": "imagenet", "weights_path": None, "pool": "avg", "precision": "auto"}
    metadata = {"features": {"method": "cnn", "options": options | {"batch_size": 32}, "extractor": extractor}}
    assert recorded_extractor(metadata, given).metadata["threads"] == expected


@pytest.mark.parametrize("recorded, expected", [("onnxruntime", "onnxruntime"), ("torch", "torch"), (None, "torch")])
def test_encode_runs_the_cnn_in_the_runtime_its_features_were_computed_in(recorded, expected):
    """The two runtimes' features differ by rounding, so `vpce encode` runs the recorded one;
    a features file from before ONNX Runtime records none and was computed in torch."""
    from vpce.cli import recorded_extractor

    extractor = {"backbone": "efficientnet_lite0", "precision": "fp32", "threads": 1}
    if recorded is not None:
        extractor["runtime"] = recorded
    options = {"backbone": "auto", "weights": "imagenet", "pool": "avg", "precision": "auto", "input_size": 32}
    metadata = {"features": {"method": "cnn", "options": options, "extractor": extractor}}
    assert recorded_extractor(metadata, None).runtime == expected


def test_encode_runs_onnx_runtime_features_on_the_cpu_where_a_gpu_is_free(monkeypatch):
    """`device: auto` would pick a free GPU, where ONNX Runtime does not run: the cells'
    features were computed on the CPU, so they are encoded there."""
    import vpce.encoding.features as features
    from vpce.cli import recorded_extractor

    built = []
    monkeypatch.setattr(features, "make_extractor", lambda method, options, threads: built.append(options))
    extractor = {"backbone": "efficientnet_lite0", "precision": "fp32", "threads": 1}
    options = {"backbone": "auto", "precision": "auto", "device": "auto"}
    for runtime, device in (("onnxruntime", "cpu"), ("torch", "auto")):
        metadata = {"features": {"method": "cnn", "options": options, "extractor": extractor | {"runtime": runtime}}}
        recorded_extractor(metadata, None)
        assert built[-1]["runtime"] == runtime and built[-1]["device"] == device
