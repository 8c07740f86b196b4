"""The feature step over Parquet: streaming batches, alignment, and errors that name the image."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from vpce.io import ImageDecodeError, encode_rgb_png, read_metadata, read_vectors, write_parquet_batches
from vpce.steps.features import feature_batches


def _images_file(path, images, corrupt=None):
    data = [encode_rgb_png(im) for im in images]
    if corrupt is not None:
        data[corrupt] = b"\x89PNG broken"
    table = pa.table(
        {"obs_id": pa.array(np.arange(10, 10 + len(images)), pa.int64()), "rgb_png": pa.array(data, pa.binary())}
    )
    pq.write_table(table, path)
    return path


@pytest.fixture
def images():
    rng = np.random.default_rng(0)
    return rng.integers(0, 256, size=(7, 48, 48, 3), dtype=np.uint8)


def test_features_stream_in_batches_and_line_up(tmp_path, images):
    source = _images_file(tmp_path / "images.parquet", images)
    schema, batches = feature_batches(str(source), "multimodal", {}, threads=1, batch_size=3)
    write_parquet_batches(tmp_path / "features.parquet", schema, batches)
    obs_ids, features = read_vectors(tmp_path / "features.parquet", "feature")
    assert obs_ids.tolist() == list(range(10, 17))
    assert features.shape == (7, 7364)
    assert pq.ParquetFile(tmp_path / "features.parquet").metadata.num_row_groups == 3
    assert read_metadata(tmp_path / "features.parquet")["extractor"]["dim"] == 7364
    assert pq.read_schema(tmp_path / "features.parquet").field("feature").type == pa.list_(pa.float32(), 7364)


def test_corrupt_image_names_obs_id_and_file_and_leaves_nothing(tmp_path, images):
    source = _images_file(tmp_path / "images.parquet", images, corrupt=5)
    schema, batches = feature_batches(str(source), "multimodal", {}, threads=1, batch_size=3)
    target = tmp_path / "features.parquet"
    with pytest.raises(ImageDecodeError, match=r"images.parquet: obs_id 15: image bytes are not a decodable PNG"):
        write_parquet_batches(target, schema, batches)
    assert not target.exists()
    assert not list(tmp_path.glob(".features.parquet.tmp-*"))


def test_missing_image_is_named(tmp_path, images):
    source = tmp_path / "images.parquet"
    pq.write_table(pa.table({"obs_id": pa.array([3], pa.int64()), "rgb_png": pa.array([None], pa.binary())}), source)
    _, batches = feature_batches(str(source), "multimodal", {}, threads=1, batch_size=3)
    with pytest.raises(ImageDecodeError, match="obs_id 3: image is missing"):
        next(batches)


def test_a_merged_extraction_job_gives_each_method_the_threads_it_uses(tmp_path, images, monkeypatch):
    """One job extracting both methods on its 2 threads: the CNN gets both, the
    single-threaded multimodal extractor one; an unknown method is refused by name."""
    import vpce.steps.features as steps
    from vpce.encoding.features import method_threads

    given = []

    class Recorder:
        dim, metadata = 2, {}

        def transform(self, batch):
            return np.zeros((len(batch), 2), np.float32)

    def make_extractor(method, options, threads):
        given.append((method, threads))
        return Recorder()

    monkeypatch.setattr(steps, "make_extractor", make_extractor)
    source = _images_file(tmp_path / "images.parquet", images)
    files = [(str(source), method, str(tmp_path / f"{method}.parquet")) for method in ("multimodal", "cnn")]
    steps.extract_each(files, {"multimodal": {}, "cnn": {}}, threads=2, batch_size=4)
    assert given == [("multimodal", 1), ("cnn", 2)]
    assert read_vectors(tmp_path / "cnn.parquet", "feature")[1].shape == (len(images), 2)
    with pytest.raises(ValueError, match="'hog'"):
        method_threads("hog", 2)
