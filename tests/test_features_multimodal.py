"""Tests for the multimodal features (paper eq. 2) and the feature factory."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from vpce.encoding.features import make_extractor
from vpce.encoding.features.multimodal import BLOCK_DIMS, MultimodalExtractor, hog_descriptors


def _images(n=3, h=96, w=120, seed=0):
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, size=(n, h, w, 3), dtype=np.uint8)


def _analytic_window():
    """A deterministic 128x64 grey test pattern (integer arithmetic only)."""
    y, x = np.mgrid[0:128, 0:64]
    return (((x * 7 + y * 13) ^ (x * y)) & 255).astype(np.uint8)


def test_block_dimensions():
    assert BLOCK_DIMS == {"hog": 3780, "color": 512, "spatial": 3072}
    full = make_extractor("multimodal", {})
    assert full.dim == 7364
    assert full.metadata["blocks"] == ["hog", "color", "spatial"]
    assert full.block_slices == {
        "hog": slice(0, 3780),
        "color": slice(3780, 4292),
        "spatial": slice(4292, 7364),
    }
    f = full.transform(_images())
    assert f.shape == (3, 7364) and f.dtype == np.float32
    for block, dim in BLOCK_DIMS.items():
        ext = make_extractor("multimodal", {"blocks": [block]})
        assert ext.dim == dim
        assert ext.transform(_images(1)).shape == (1, dim)


def test_pure_red_colour_histogram():
    red = np.zeros((1, 40, 50, 3), dtype=np.uint8)
    red[..., 0] = 255
    ext = make_extractor("multimodal", {"blocks": ["color"]})
    hist = ext.transform(red)[0]
    r_bin, g_bin, b_bin = 7, 0, 0  # 255 -> top bin, 0 -> bottom bin
    idx = r_bin * 64 + g_bin * 8 + b_bin
    assert hist[idx] == pytest.approx(1.0)
    assert np.count_nonzero(hist) == 1
    assert np.ravel_multi_index((r_bin, g_bin, b_bin), (8, 8, 8)) == idx


def test_colour_histogram_bins_and_unit_norm():
    ext = make_extractor("multimodal", {"blocks": ["color"]})
    imgs = _images(4)
    hist = ext.transform(imgs)
    assert np.allclose(np.linalg.norm(hist.astype(np.float64), axis=1), 1.0, atol=1e-6)
    # Same bins as an independent numpy.histogramdd over [0, 256) with 8 bins per channel.
    for k in range(len(imgs)):
        ref, _ = np.histogramdd(imgs[k].reshape(-1, 3), bins=(8, 8, 8), range=[(0, 256)] * 3)
        ref = ref.reshape(-1) / np.linalg.norm(ref)
        assert np.allclose(hist[k], ref, atol=1e-6)


def test_hog_of_flat_image_is_zero():
    flat = np.full((2, 100, 80, 3), 77, dtype=np.uint8)
    ext = make_extractor("multimodal", {"blocks": ["hog"]})
    assert not np.any(ext.transform(flat))
    assert not np.any(hog_descriptors(np.full((1, 128, 64), 200, dtype=np.uint8)))


def test_hog_matches_opencv4_reference_values():
    """Golden values of the authors' HOG (cv2.HOGDescriptor((64,128),(16,16),(8,8),(8,8),9),
    opencv-python-headless 4.14) on an analytic pattern: catches changed HOG parameters."""
    h = hog_descriptors(_analytic_window()[None])[0].astype(np.float64)
    assert h.shape == (3780,)
    idx = list(range(5, 3780, 263))
    ref = [
        0.07218654,
        0.194008,
        0.06943414,
        0.2001749,
        0.2387824,
        0.04300153,
        0.1116161,
        0.2598477,
        0.2080367,
        0.01292613,
        0.1020603,
        0.06260625,
        0.219981,
        0.02362956,
        0.09205217,
    ]
    assert np.allclose(h[idx], ref, atol=1e-6)
    assert h.sum() == pytest.approx(531.9553954644052, abs=1e-3)
    assert (h * h).sum() == pytest.approx(104.72238386123527, abs=1e-3)
    # Position-weighted sum: catches a wrong descriptor layout with the right values.
    assert (h * (np.arange(3780) % 97)).sum() == pytest.approx(25593.832966847585, abs=0.05)


def test_hog_block_is_grey_resized_window():
    imgs = _images(2, 150, 90)
    ext = make_extractor("multimodal", {"blocks": ["hog"]})
    grey = np.stack(
        [cv2.resize(cv2.cvtColor(im, cv2.COLOR_RGB2GRAY), (64, 128), interpolation=cv2.INTER_AREA) for im in imgs]
    )
    assert np.array_equal(ext.transform(imgs), hog_descriptors(grey))


def test_spatial_block_is_raw_32x32_pixels():
    ext = make_extractor("multimodal", {"blocks": ["spatial"]})
    img = _images(1, 32, 32)
    assert np.array_equal(ext.transform(img)[0], img[0].reshape(-1).astype(np.float32))
    const = np.empty((1, 64, 64, 3), dtype=np.uint8)
    const[...] = (10, 20, 30)
    assert np.array_equal(ext.transform(const)[0], np.tile(np.float32([10, 20, 30]), 32 * 32))
    assert ext.metadata["spatial"]["values"] == "raw pixel values 0-255"


def test_blocks_option_selects_slices_of_the_full_vector():
    imgs = _images(3)
    full = make_extractor("multimodal", {}).transform(imgs)
    ext = make_extractor("multimodal", {"blocks": ["hog", "spatial"]})
    part = ext.transform(imgs)
    assert ext.dim == 3780 + 3072
    assert np.array_equal(part, np.concatenate([full[:, :3780], full[:, 4292:]], axis=1))
    assert ext.metadata["block_spans"] == {"hog": [0, 3780], "spatial": [3780, 6852]}


def test_block_scaling_unit():
    imgs = _images(3)
    raw = make_extractor("multimodal", {"block_scaling": "none"}).transform(imgs)
    ext = make_extractor("multimodal", {"block_scaling": "unit"})
    unit = ext.transform(imgs)
    assert np.linalg.norm(raw[:, 4292:], axis=1).min() > 100  # the raw spatial block dominates
    for sl in ext.block_slices.values():
        norms = np.linalg.norm(unit[:, sl].astype(np.float64), axis=1)
        assert np.allclose(norms, 1.0, atol=1e-5)
        ratio = raw[:, sl] / np.linalg.norm(raw[:, sl], axis=1, keepdims=True)
        assert np.allclose(unit[:, sl], ratio, atol=1e-6)
    # An all-zero block (HOG of a flat image) stays zero instead of becoming NaN.
    flat = make_extractor("multimodal", {"block_scaling": "unit"}).transform(np.full((1, 64, 64, 3), 9, np.uint8))
    assert np.isfinite(flat).all() and not np.any(flat[0, :3780])
    assert ext.metadata["block_scaling"] == "unit"


@pytest.mark.parametrize(
    "options, key",
    [
        ({"bogus": 1}, "bogus"),
        ({"blocks": ["hog"], "blockz": 1}, "blockz"),
        ({"blocks": ["hog", "edges"]}, "blocks"),
        ({"blocks": ["spatial", "hog"]}, "blocks"),
        ({"blocks": []}, "blocks"),
        ({"blocks": "hog"}, "blocks"),
        ({"block_scaling": "max"}, "block_scaling"),
    ],
)
def test_bad_options_raise_value_error_naming_the_key(options, key):
    with pytest.raises(ValueError, match=key):
        make_extractor("multimodal", options)


def test_unknown_method():
    with pytest.raises(ValueError, match="sift"):
        make_extractor("sift", {})


def test_deterministic_and_batch_independent():
    ext = make_extractor("multimodal", {})
    imgs = _images(5)
    a = ext.transform(imgs)
    b = ext.transform(imgs.copy())
    assert a.tobytes() == b.tobytes()
    single = np.concatenate([ext.transform(imgs[i : i + 1]) for i in range(len(imgs))])
    assert single.tobytes() == a.tobytes()


def test_input_validation_and_edge_cases():
    ext = MultimodalExtractor()
    assert ext.transform(np.zeros((0, 10, 10, 3), np.uint8)).shape == (0, 7364)
    imgs = _images(2, 80, 80)
    assert np.array_equal(ext.transform(imgs[:, ::2, ::2]), ext.transform(np.ascontiguousarray(imgs[:, ::2, ::2])))
    with pytest.raises(TypeError):
        ext.transform(imgs.astype(np.float32))
    with pytest.raises(ValueError):
        ext.transform(imgs[0])
    with pytest.raises(ValueError):
        ext.transform(imgs[..., :1])


def test_metadata_is_json_and_complete():
    md = make_extractor("multimodal", {}).metadata
    again = json.loads(json.dumps(md))
    assert again == md
    assert md["method"] == "multimodal" and md["dim"] == 7364
    assert md["resize_interpolation"] == "cv2.INTER_AREA"
    assert md["hog"]["win_size"] == [64, 128] and md["hog"]["nbins"] == 9
    assert md["color"]["bins"] == [8, 8, 8]
