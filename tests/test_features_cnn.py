"""Tests for the CNN features (paper eq. 1): weights really loaded, options, determinism.

Kept small for a 2-core machine: every model is built once per module and the ResNet50
checks run at a small input size.
"""

from __future__ import annotations

import json
import logging
import socket
import time

import cv2
import numpy as np
import pytest
import skimage.data
import torch
import torchvision

from vpce.encoding.features import make_extractor
from vpce.encoding.features.cnn import (
    CNNExtractor,
    WeightsUnavailableError,
    bf16_supported,
    efficientnet_lite0_classifier,
    resnet50_cache_path,
)

THREADS = 2
NATURAL = ("astronaut", "chelsea", "coffee", "rocket")


def _natural(size=224, names=NATURAL):
    return np.stack([cv2.resize(getattr(skimage.data, n)(), (size, size), interpolation=cv2.INTER_AREA) for n in names])


@pytest.fixture(scope="module")
def natural():
    return _natural()


@pytest.fixture(scope="module")
def effnet_fp32():
    return CNNExtractor(backbone="efficientnet_lite0", precision="fp32", device="cpu", threads=THREADS)


@pytest.fixture(scope="module")
def effnet_classifier():
    return efficientnet_lite0_classifier()


@pytest.fixture()
def empty_torch_home(tmp_path, monkeypatch):
    home = tmp_path / "torch_home"
    home.mkdir()
    monkeypatch.setenv("TORCH_HOME", str(home))
    assert str(resnet50_cache_path()).startswith(str(home))
    return home


# --------------------------------------------------------------------------------------
# EfficientNet-Lite0: real ImageNet weights


def test_efficientnet_lite0_pretrained_classifies_cat_and_espresso(effnet_fp32, effnet_classifier):
    # Not 224x224, so that preprocess resizes.
    imgs = [skimage.data.chelsea(), skimage.data.coffee()]
    imgs = np.stack([cv2.resize(i, (300, 240), interpolation=cv2.INTER_AREA) for i in imgs])
    with torch.inference_mode():
        logits = effnet_classifier(effnet_fp32.preprocess(imgs))
    top = logits.argmax(1).tolist()
    assert 281 <= top[0] <= 285, top  # tabby / tiger / Persian / Siamese / Egyptian cat
    assert top[1] == 967, top  # espresso


def test_efficientnet_features_are_the_pooled_trunk_without_head(effnet_fp32, effnet_classifier, natural):
    feats = effnet_fp32.transform(natural)
    assert feats.shape == (len(natural), 1280) and feats.dtype == np.float32
    assert effnet_fp32.dim == 1280
    # The removed FC applied to the features gives the full classifier's logits.
    with torch.inference_mode():
        logits = effnet_classifier(effnet_fp32.preprocess(natural))
        from_feats = effnet_classifier._fc(torch.from_numpy(feats))
    assert torch.allclose(from_feats, logits, rtol=1e-3, atol=1e-3)
    assert not any(isinstance(m, torch.nn.Linear) for m in effnet_fp32.model.modules())
    assert not effnet_fp32.model.training
    assert not any(p.requires_grad for p in effnet_fp32.model.parameters())


def test_efficientnet_metadata(effnet_fp32):
    md = effnet_fp32.metadata
    assert json.loads(json.dumps(md)) == md
    for key in (
        "method",
        "backbone",
        "weights",
        "weights_source",
        "precision",
        "pool",
        "input_size",
        "device",
        "torch_version",
        "efficientnet_lite_pytorch_version",
        "dim",
    ):
        assert key in md
    assert md["method"] == "cnn" and md["backbone"] == "efficientnet_lite0"
    assert md["weights"] == "imagenet" and md["weights_source"] == "package"
    assert md["precision"] == "fp32" and md["pool"] == "avg" and md["input_size"] == 224
    assert md["device"] == "cpu" and md["dim"] == 1280
    assert md["torch_version"] == torch.__version__ and "torchvision_version" not in md  # not used


def test_efficientnet_features_leave_torchvision_unimported(empty_torch_home):
    """torchvision's import alone took 3 s here (it loads torch._dynamo), half of a smoke
    CNN job, and only the ResNet50 path uses it: `auto` (the default) looks for its weights,
    finds none and runs EfficientNet-Lite0 without importing it."""
    import os
    import subprocess
    import sys

    probe = (
        "import sys, numpy as np; from vpce.encoding.features import make_extractor; "
        "options = {'input_size': 32, 'precision': 'fp32', 'device': 'cpu', 'download': False}; "
        "e = make_extractor('cnn', options, threads=1); "
        "e.transform(np.zeros((2, 32, 32, 3), np.uint8)); e.metadata; "
        "print('torch' in sys.modules, 'torchvision' in sys.modules)"
    )
    environment = {**os.environ, "TORCH_HOME": str(empty_torch_home)}
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=environment)
    assert result.stdout.split() == ["True", "False"], result.stdout
    assert "backbone auto -> efficientnet_lite0" in result.stderr


def test_deterministic_output(effnet_fp32, natural):
    a = effnet_fp32.transform(natural)
    b = effnet_fp32.transform(natural.copy())
    assert a.tobytes() == b.tobytes()


def test_preprocess_resizes_and_normalises(effnet_fp32, natural):
    x = effnet_fp32.preprocess(natural[:2])
    assert x.shape == (2, 3, 224, 224) and x.dtype == torch.float32
    assert x.is_contiguous(memory_format=torch.channels_last)
    mean = np.array([0.485, 0.456, 0.406], np.float32)
    std = np.array([0.229, 0.224, 0.225], np.float32)
    ref = ((natural[:2].astype(np.float32) / 255 - mean) / std).transpose(0, 3, 1, 2)
    assert np.allclose(x.numpy(), ref, atol=1e-5)  # 224x224 input: no resize
    big = np.stack([cv2.resize(i, (320, 256), interpolation=cv2.INTER_LINEAR) for i in natural[:2]])
    resized = np.stack([cv2.resize(i, (224, 224), interpolation=cv2.INTER_AREA) for i in big])
    assert torch.equal(effnet_fp32.preprocess(big), effnet_fp32.preprocess(resized))
    with pytest.raises(TypeError):
        effnet_fp32.transform(natural.astype(np.float32))
    assert effnet_fp32.transform(natural[:0]).shape == (0, 1280)


@pytest.mark.skipif(not bf16_supported("cpu"), reason="no native bf16 on this CPU (amx_bf16 / avx512_bf16)")
def test_bf16_close_to_fp32(effnet_fp32, natural):
    ext = CNNExtractor(backbone="efficientnet_lite0", precision="bf16", device="cpu", threads=THREADS)
    assert ext.metadata["precision"] == "bf16"
    auto = CNNExtractor(backbone="efficientnet_lite0", precision="auto", device="cpu", threads=THREADS)
    assert auto.metadata["precision"] == "bf16"
    b = ext.transform(natural)
    assert b.dtype == np.float32
    assert b.tobytes() == ext.transform(natural).tobytes()  # deterministic in bf16 too
    f = effnet_fp32.transform(natural)
    cos = np.sum(f * b, axis=1) / (np.linalg.norm(f, axis=1) * np.linalg.norm(b, axis=1))
    assert cos.min() > 0.99, cos
    assert not np.array_equal(f, b)  # bf16 really ran


# --------------------------------------------------------------------------------------
# Runtimes: ONNX Runtime for fp32 on the CPU, torch otherwise


def test_fp32_on_the_cpu_runs_in_onnx_runtime_within_rounding_of_torch(effnet_fp32, natural):
    """The default fp32 CPU extractor is ONNX Runtime's; torch's eager network, the same
    weights, gives the same features up to rounding (not bit for bit: ONNX Runtime really ran)."""
    assert effnet_fp32.runtime == "onnxruntime"
    md = effnet_fp32.metadata
    assert md["runtime"] == "onnxruntime" and md["runtime_requested"] == "auto"
    assert md["onnxruntime_version"] and md["memory_format"] == "NCHW"
    eager = CNNExtractor(
        backbone="efficientnet_lite0", precision="fp32", device="cpu", threads=THREADS, runtime="torch"
    )
    assert eager.metadata["runtime"] == "torch" and eager.metadata["onnxruntime_version"] is None
    ours, torchs = effnet_fp32.transform(natural), eager.transform(natural)
    assert ours.dtype == np.float32 and ours.shape == torchs.shape
    assert not np.array_equal(ours, torchs)
    np.testing.assert_allclose(ours, torchs, rtol=0, atol=1e-4)
    cosine = np.sum(ours * torchs, axis=1) / (np.linalg.norm(ours, axis=1) * np.linalg.norm(torchs, axis=1))
    assert cosine.min() > 1 - 1e-6, cosine


def test_onnx_runtime_features_do_not_change_with_threads_or_batch_size(effnet_fp32, natural):
    one_thread = CNNExtractor(backbone="efficientnet_lite0", precision="fp32", device="cpu", threads=1, batch_size=3)
    assert one_thread.runtime == "onnxruntime"
    assert one_thread.transform(natural).tobytes() == effnet_fp32.transform(natural).tobytes()


def test_the_runtime_benchmark_runs_and_finds_onnx_runtime_thread_invariant(repo):
    import subprocess
    import sys

    script = repo / "benchmarks/bench_cnn_runtime.py"
    command = [sys.executable, str(script), "--n", "6", "--input-size", "32", "--batch", "4", "--rounds", "2"]
    out = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    assert out.count("images/s torch") == 2, out
    assert "the same bytes every round True, with 1 thread True" in out, out


@pytest.mark.parametrize("options", [{"precision": "bf16"}, {"device": "cuda"}, {"precision": "bf16", "device": "cpu"}])
def test_onnx_runtime_where_it_cannot_run_is_refused_before_any_weights_are_looked_for(options, monkeypatch):
    import vpce.encoding.features.cnn.extractor as extractor_module

    def no_weights(*args, **kwargs):
        raise AssertionError("the weights were looked for")

    monkeypatch.setattr(extractor_module, "choose_backbone", no_weights)
    with pytest.raises(ValueError, match="option 'runtime' is 'onnxruntime'"):
        make_extractor("cnn", {"runtime": "onnxruntime", **options})


def test_an_extractor_built_and_run_under_inference_mode_exports_and_pools_none_alike(natural):
    """An extractor built and run inside a caller's `torch.inference_mode()` exports and runs,
    and the flattened map (`pool="none"`) runs in ONNX Runtime as in torch."""
    small = np.stack([cv2.resize(image, (32, 32), interpolation=cv2.INTER_AREA) for image in natural])
    options = {"backbone": "efficientnet_lite0", "precision": "fp32", "device": "cpu", "input_size": 32, "pool": "none"}
    with torch.inference_mode():
        ours = CNNExtractor(threads=1, **options)
        features = ours.transform(small)
    assert ours.runtime == "onnxruntime" and features.shape == (len(small), ours.dim)
    eager = CNNExtractor(threads=1, runtime="torch", **options).transform(small)
    np.testing.assert_allclose(features, eager, rtol=0, atol=1e-4)


@pytest.mark.parametrize(
    "requested, device, precision, expected",
    [
        ("auto", "cpu", "fp32", "onnxruntime"),
        ("auto", "cpu", "bf16", "torch"),
        ("auto", "cuda", "fp32", "torch"),
        ("torch", "cpu", "fp32", "torch"),
        ("onnxruntime", "cpu", "fp32", "onnxruntime"),
        ("onnxruntime", "cuda", "fp32", None),
        ("onnxruntime", "cpu", "bf16", None),
    ],
)
def test_runtime_auto_is_onnx_runtime_for_fp32_on_the_cpu_and_a_forced_one_elsewhere_is_refused(
    requested, device, precision, expected
):
    from vpce.encoding.features.cnn.runtime import resolve_runtime

    if expected is None:
        with pytest.raises(ValueError, match="option 'runtime' is 'onnxruntime'"):
            resolve_runtime(requested, torch.device(device), precision)
    else:
        assert resolve_runtime(requested, torch.device(device), precision) == expected


# --------------------------------------------------------------------------------------
# ResNet50


def test_resnet50_weights_path_is_loaded(tmp_path, empty_torch_home, natural):
    torch.manual_seed(1234)
    ref_model = torchvision.models.resnet50(weights=None)
    path = tmp_path / "resnet50_random.pth"
    torch.save(ref_model.state_dict(), path)
    ext = CNNExtractor(
        backbone="resnet50",
        weights_path=str(path),
        precision="fp32",
        input_size=64,
        download=False,
        device="cpu",
        threads=THREADS,
    )
    md = ext.metadata
    assert md["backbone"] == "resnet50" and md["weights_source"] == "path" and md["weights"] == "imagenet"
    assert md["weights_file"] == path.name and len(md["weights_sha256"]) == 64
    assert md["torchvision_version"] == torchvision.__version__
    assert ext.dim == 2048
    feats = ext.transform(natural)
    ref_model.fc = torch.nn.Identity()
    with torch.inference_mode():
        ref = ref_model.eval()(ext.preprocess(natural).contiguous()).numpy()
    assert feats.shape == (len(natural), 2048)
    rel = np.linalg.norm(feats - ref, axis=1) / np.linalg.norm(ref, axis=1)
    assert rel.max() < 1e-4, rel  # only float rounding (channels_last vs contiguous kernels)
    # A different (seeded random) initialisation gives different features: the file was used.
    other = CNNExtractor(
        backbone="resnet50",
        weights="random",
        seed=0,
        precision="fp32",
        input_size=64,
        device="cpu",
        threads=THREADS,
    )
    assert not np.allclose(other.transform(natural), feats, rtol=1e-2)


def test_the_resnet50_weights_url_is_torchvisions():
    from vpce.encoding.features.cnn.weights import RESNET50_IMAGENET_URL

    assert RESNET50_IMAGENET_URL == torchvision.models.ResNet50_Weights.IMAGENET1K_V2.url
    assert resnet50_cache_path().name == "resnet50-11ad3fa6.pth"


def test_resnet50_missing_weights_raise_documented_error(tmp_path, empty_torch_home):
    missing = tmp_path / "nowhere" / "resnet50.pth"
    t0 = time.perf_counter()
    with pytest.raises(WeightsUnavailableError) as info:
        CNNExtractor(backbone="resnet50", weights_path=str(missing), download=False, device="cpu", threads=THREADS)
    assert time.perf_counter() - t0 < 5
    msg = str(info.value)
    assert str(resnet50_cache_path()) in msg
    assert str(empty_torch_home) in msg
    assert "weights_path" in msg and str(missing) in msg
    assert "resnet50-11ad3fa6.pth" in msg


def test_resnet50_download_fails_fast_when_dns_hangs(empty_torch_home, monkeypatch):
    def hanging_getaddrinfo(*args, **kwargs):
        time.sleep(30)

    monkeypatch.setattr(socket, "getaddrinfo", hanging_getaddrinfo)
    t0 = time.perf_counter()
    with pytest.raises(WeightsUnavailableError, match="download failed"):
        CNNExtractor(backbone="resnet50", download=True, download_timeout=0.5, device="cpu", threads=THREADS)
    assert time.perf_counter() - t0 < 5


def test_auto_backbone_falls_back_to_efficientnet(empty_torch_home, caplog):
    with caplog.at_level(logging.INFO, logger="vpce.features"):
        ext = make_extractor("cnn", {"download": False, "precision": "fp32", "device": "cpu"}, threads=THREADS)
    assert ext.backbone == "efficientnet_lite0" and ext.dim == 1280
    assert "ResNet50 ImageNet weights unavailable" in ext.metadata["backbone_reason"]
    assert any("efficientnet_lite0" in r.getMessage() and r.name == "vpce.features" for r in caplog.records)


def test_auto_backbone_prefers_resnet50_from_cache(empty_torch_home):
    cache = resnet50_cache_path()
    cache.parent.mkdir(parents=True)
    torch.manual_seed(7)
    torch.save(torchvision.models.resnet50(weights=None).state_dict(), cache)
    ext = CNNExtractor(download=False, precision="fp32", input_size=64, device="cpu", threads=THREADS)
    md = ext.metadata
    assert md["backbone"] == "resnet50" and md["weights_source"] == "cache" and md["weights_file"] == cache.name


def test_resnet50_random_is_seeded_and_pool_none_dim():
    imgs = _natural(64)
    rng_state = torch.get_rng_state()
    a = CNNExtractor(
        backbone="resnet50",
        weights="random",
        seed=3,
        precision="fp32",
        input_size=64,
        pool="none",
        device="cpu",
        threads=THREADS,
    )
    assert torch.equal(rng_state, torch.get_rng_state())  # global RNG untouched
    assert a.dim == 2048 * 2 * 2
    md = a.metadata
    assert md["weights"] == "random" and md["weights_source"] == "seed" and md["seed"] == 3
    assert md["pool"] == "none"
    b = CNNExtractor(
        backbone="resnet50",
        weights="random",
        seed=3,
        precision="fp32",
        input_size=64,
        pool="none",
        device="cpu",
        threads=THREADS,
    )
    c = CNNExtractor(
        backbone="resnet50",
        weights="random",
        seed=4,
        precision="fp32",
        input_size=64,
        pool="none",
        device="cpu",
        threads=THREADS,
    )
    fa = a.transform(imgs)
    assert fa.shape == (len(imgs), 8192)
    assert fa.tobytes() == b.transform(imgs).tobytes()
    assert not np.allclose(fa, c.transform(imgs))
    # pool="none" flattens layer4 in (C, H, W) order; its spatial mean is the pooled vector.
    pooled = CNNExtractor(
        backbone="resnet50",
        weights="random",
        seed=3,
        precision="fp32",
        input_size=64,
        device="cpu",
        threads=THREADS,
    ).transform(imgs)
    assert np.allclose(fa.reshape(len(imgs), 2048, 4).mean(-1), pooled, rtol=1e-4, atol=1e-6)


def test_resnet50_pool_none_at_224_is_100352_d():
    ext = CNNExtractor(
        backbone="resnet50", weights="random", pool="none", precision="fp32", device="cpu", threads=THREADS
    )
    assert ext.dim == 2048 * 7 * 7 == 100352


# --------------------------------------------------------------------------------------
# Options


@pytest.mark.parametrize(
    "options, key",
    [
        ({"bogus": 1}, "bogus"),
        ({"backbone": "vgg16"}, "backbone"),
        ({"weights": "places365"}, "weights"),
        ({"pool": "max"}, "pool"),
        ({"precision": "fp16"}, "precision"),
        ({"batch_size": 0}, "batch_size"),
        ({"input_size": "224"}, "input_size"),
        ({"download": "no"}, "download"),
        ({"tune_malloc": 1}, "tune_malloc"),
        ({"device": "tpu"}, "device"),
        ({"weights_path": 3}, "weights_path"),
        ({"download_timeout": 0}, "download_timeout"),
        ({"runtime": "tensorrt"}, "runtime"),
    ],
)
def test_bad_options_raise_value_error_naming_the_key(options, key):
    with pytest.raises(ValueError, match=key):
        make_extractor("cnn", options)


def test_corrupt_weights_file_is_an_error_not_a_fallback(tmp_path, empty_torch_home):
    bad = tmp_path / "truncated.pth"
    bad.write_bytes(b"not a torch file")
    for backbone in ("resnet50", "auto"):
        with pytest.raises(ValueError, match="cannot load the weights file"):
            CNNExtractor(backbone=backbone, weights_path=str(bad), download=False, device="cpu", threads=THREADS)


def test_fp32_turns_tf32_off_and_restores_the_flags():
    """On CUDA, `precision: fp32` must be full float32: torch lets cuDNN use TF32 by default."""
    from vpce.encoding.features.cnn.runtime import no_tf32

    cudnn, matmul = torch.backends.cudnn, torch.backends.cuda.matmul
    saved = (cudnn.allow_tf32, matmul.allow_tf32)
    try:
        cudnn.allow_tf32, matmul.allow_tf32 = True, True
        with no_tf32():
            assert not cudnn.allow_tf32 and not matmul.allow_tf32
        assert cudnn.allow_tf32 and matmul.allow_tf32
    finally:
        cudnn.allow_tf32, matmul.allow_tf32 = saved
