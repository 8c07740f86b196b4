"""The step layer's hazards: per-model files say which model they are of, and analyses of
variants never change the shared fitted cells."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vpce.analysis.decoding import DecoderSpec
from vpce.analysis.model import ModelData
from vpce.analysis.sparsity import sparsity_rows, variant_cells
from vpce.encoding.place_cells import VisualPlaceCells
from vpce.io import frame_table, read_metadata, write_table
from vpce.steps.analysis import place_field_summaries


def model_data(n=80, dim=6, k=4, seed=0) -> ModelData:
    rng = np.random.default_rng(seed)
    poses = pd.DataFrame(
        {
            "obs_id": np.arange(n),
            "x": rng.uniform(-2, 2, n),
            "y": rng.uniform(-2, 2, n),
            "heading": rng.integers(0, 8, n),
            "split": np.where(np.arange(n) % 5 == 0, "evaluation", "formation"),
        }
    )
    poses["theta"] = poses["heading"] * np.pi / 4
    features = rng.normal(size=(n, dim))
    cells = VisualPlaceCells(n_cells=k, random_state=0).fit(features[poses["split"] == "formation"])
    return ModelData(poses=poses, features=features, cells=cells)


def test_a_variant_is_a_copy():
    data = model_data()
    before = data.cells.get_params()
    variant = variant_cells(data.cells, {"name": "kwta", "sparsity": "kwta", "sparsity_k": 2})
    assert variant.get_params()["sparsity"] == "kwta" and variant is not data.cells
    assert data.cells.get_params() == before
    np.testing.assert_array_equal(variant.cluster_centers_, data.cells.cluster_centers_)


def test_a_failing_variant_leaves_the_shared_cells_as_they_were():
    """The old code set the variant's parameters on the shared estimator and restored them
    only after the loop: a failure in between left k-WTA cells behind."""
    data = model_data()
    before = data.cells.get_params()
    dense = data.activations.copy()
    broken_groups = pd.DataFrame({"reference": [0]})  # not a groups table: Table 2 fails
    with pytest.raises(ValueError, match="groups lacks column"):
        sparsity_rows(
            data,
            [{"name": "kwta", "sparsity": "kwta", "sparsity_k": 2}],
            broken_groups,
            DecoderSpec(),
            {},
            np.random.default_rng(0),
        )
    assert data.cells.get_params() == before
    np.testing.assert_array_equal(data.cells.transform(data.features), dense)


def place_fields_file(tmp_path, model: dict, n_cells: int, with_model=True):
    cells = pd.DataFrame(
        {
            "cell": np.arange(n_cells),
            "si_significant": True,
            "spatial_information": 1.0,
            "sparsity": 0.5,
            "selectivity": 2.0,
            "coherence": 0.5,
            "n_fields": 1,
            "total_field_area_m2": 0.4,
            "heading_selectivity": 0.1,
        }
    )
    path = tmp_path / f"{model['arena']}.{model['method']}_k{model['k']}.place_fields.parquet"
    metadata = {"kind": "place_fields", "model": {**model, "seed": 1}} if with_model else {"kind": "place_fields"}
    write_table(path, frame_table(cells, metadata))
    return str(path)


def test_place_field_tables_are_labelled_from_the_files_not_their_order(tmp_path):
    models = [{"arena": "open", "method": "cnn", "k": 3}, {"arena": "walls", "method": "cnn", "k": 5}]
    paths = [place_fields_file(tmp_path, model, model["k"]) for model in models]
    for order in (paths, paths[::-1]):
        per_cell, summary = place_field_summaries(order)
        assert dict(zip(summary["arena"], summary["n_cells"])) == {"open": 3, "walls": 5}
        assert per_cell.groupby("arena").size().to_dict() == {"open": 3, "walls": 5}


def test_a_place_field_file_without_its_model_is_refused(tmp_path):
    path = place_fields_file(tmp_path, {"arena": "open", "method": "cnn", "k": 3}, 3, with_model=False)
    with pytest.raises(ValueError, match="does not say which model"):
        place_field_summaries([path])


def test_frame_table_keeps_pandas_metadata_and_adds_the_projects(tmp_path):
    path = tmp_path / "t.parquet"
    write_table(path, frame_table(pd.DataFrame({"a": [1, 2]}), {"kind": "test"}))
    assert read_metadata(path) == {"kind": "test"}
    assert pd.read_parquet(path)["a"].tolist() == [1, 2]


def test_table2_groups_no_reference_can_fill_fail_their_job_with_the_reason(tmp_path):
    """Evaluation images all far apart: no reference has a Close member, so the job that
    draws the groups fails naming the groupings, not a later Table 2 job."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from vpce.steps.experiments import spatial_groups

    n = 16
    frame = pd.DataFrame(
        {
            "obs_id": np.arange(n),
            "stop": np.arange(n),
            "x": np.arange(n) * 3.0,
            "y": np.zeros(n),
            "theta": np.zeros(n),
            "heading": np.zeros(n, dtype=np.int64),
            "split": ["evaluation"] * n,
        }
    )
    path = tmp_path / "observations.parquet"
    pq.write_table(pa.Table.from_pandas(frame, preserve_index=False), path)
    spec = {"n_references": 8, "group_size": 2, "close_max_m": 0.5, "distant_min_m": 2.0}
    with pytest.raises(ValueError, match=r"arena 'open': none of 8 Table 2 references .*'Close-Same': 8"):
        spatial_groups(str(path), {**spec, "same_max_deg": 0.0, "different_min_deg": 90.0}, 1, "open", "open")


def test_the_error_that_ends_a_job_is_in_its_log(tmp_path):
    """Snakemake says "check log file(s) for error details": the traceback must be there."""
    import subprocess
    import sys

    log = tmp_path / "job.log"
    script = f"from vpce.io import log_to_file\nlog_to_file({str(log)!r})\nraise ValueError('k = 7 is too many')\n"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == 1 and "k = 7 is too many" in result.stderr  # still reported as before
    text = log.read_text()
    assert "the job failed" in text and "Traceback" in text and "ValueError: k = 7 is too many" in text
