"""Appearance features for VPCE (paper section 3.1.1, eqs. 1 and 2).

Every extractor is pure: ``transform(images)`` takes a batch of RGB images as a numpy
array of shape ``(N, H, W, 3)``, dtype ``uint8``, and returns ``float32`` features of shape
``(N, dim)``. Each extractor exposes ``dim`` and ``metadata`` (a JSON-serialisable dict
saying exactly what was used). The library does no file I/O except loading weights.

Methods (see :func:`make_extractor`):

``"multimodal"``
    :class:`~vpce.encoding.features.multimodal.MultimodalExtractor`: HOG + RGB colour histogram +
    "spatial histogram" (eq. 2). Options ``blocks``, ``block_scaling``.
``"cnn"``
    :class:`~vpce.encoding.features.cnn.CNNExtractor`: ResNet50 (eq. 1) or EfficientNet-Lite0,
    classifier removed. Options ``backbone``, ``weights``, ``weights_path``, ``download``,
    ``download_timeout``, ``seed``, ``pool``, ``input_size``, ``precision``,
    ``batch_size``, ``device``.

The CNN module (and so torch) is imported lazily: building a multimodal extractor does not
import torch.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = [
    "METHODS",
    "CNNExtractor",
    "MultimodalExtractor",
    "WeightsUnavailableError",
    "efficientnet_lite0_classifier",
    "make_extractor",
    "validate_images",
]

METHODS = ("multimodal", "cnn")


def validate_images(images: Any) -> np.ndarray:
    """Check that ``images`` is an ``(N, H, W, 3)`` uint8 numpy array and return it.

    Raises ``TypeError`` for a non-array or a wrong dtype and ``ValueError`` for a wrong
    shape. ``N`` may be 0.
    """
    if not isinstance(images, np.ndarray):
        raise TypeError(f"images must be a numpy array, got {type(images).__name__}")
    if images.dtype != np.uint8:
        raise TypeError(f"images must have dtype uint8, got {images.dtype}")
    if images.ndim != 4 or images.shape[-1] != 3:
        raise ValueError(f"images must have shape (N, H, W, 3) (RGB), got {images.shape}")
    if images.shape[1] < 1 or images.shape[2] < 1:
        raise ValueError(f"images must have positive height and width, got {images.shape}")
    return images


def check_options(method: str, options: Mapping[str, Any] | None, allowed) -> dict:
    """Return ``options`` as a dict after checking that every key is in ``allowed``.

    Raises ``ValueError`` naming the first unknown key.
    """
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(f"options for method {method!r} must be a mapping, got {type(options).__name__}")
    allowed = tuple(allowed)
    for key in options:
        if key not in allowed:
            raise ValueError(
                f"unknown option {key!r} for feature method {method!r}; known options: {', '.join(allowed)}"
            )
    return dict(options)


def _option_names(cls) -> tuple[str, ...]:
    params = inspect.signature(cls.__init__).parameters
    return tuple(n for n, p in params.items() if n not in ("self", "threads") and p.kind is p.KEYWORD_ONLY)


def make_extractor(method: str, options: Mapping[str, Any] | None = None, threads: int = 1):
    """Build a feature extractor.

    Parameters
    ----------
    method:
        ``"multimodal"`` or ``"cnn"``.
    options:
        Method options (see the extractor classes); unknown keys raise ``ValueError``
        naming the key. ``None`` means all defaults.
    threads:
        CPU threads. For ``"cnn"`` this sets ``torch.set_num_threads`` (and the inter-op
        threads where torch still allows it). The multimodal extractor is single-threaded
        and ignores it.
    """
    if method == "multimodal":
        from .multimodal import MultimodalExtractor

        opts = check_options(method, options, _option_names(MultimodalExtractor))
        return MultimodalExtractor(**opts)
    if method == "cnn":
        from .cnn import CNNExtractor

        opts = check_options(method, options, _option_names(CNNExtractor))
        return CNNExtractor(**opts, threads=threads)
    raise ValueError(f"unknown feature method {method!r}; known methods: {', '.join(METHODS)}")


def __getattr__(name: str):  # lazy access, so that importing this package does not import torch
    if name == "MultimodalExtractor":
        from .multimodal import MultimodalExtractor

        return MultimodalExtractor
    if name in ("CNNExtractor", "WeightsUnavailableError", "efficientnet_lite0_classifier"):
        from . import cnn

        return getattr(cnn, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
