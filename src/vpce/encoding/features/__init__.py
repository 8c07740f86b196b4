"""Appearance features for VPCE (paper section 3.1.1, eqs. 1 and 2).

Every extractor is pure: ``transform(images)`` takes a batch of RGB images as a numpy
array of shape ``(N, H, W, 3)``, dtype ``uint8``, and returns ``float32`` features of shape
``(N, dim)``. Each extractor exposes ``dim`` and ``metadata`` (a JSON-serialisable dict
saying exactly what was used). The library does no file I/O except loading weights.

Methods (see :func:`make_extractor`):

``"multimodal"``
    :class:`~vpce.encoding.features.multimodal.MultimodalExtractor`: HOG + RGB colour
    histogram + "spatial histogram" (eq. 2). Options ``blocks``, ``block_scaling``.
``"cnn"``
    :class:`~vpce.encoding.features.cnn.CNNExtractor`: ResNet50 (eq. 1) or
    EfficientNet-Lite0, classifier removed. Options: the fields of
    :class:`~vpce.encoding.features.cnn.options.CNNOptions`.

The CNN package (and so torch) is imported lazily: building a multimodal extractor does
not import torch.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

from .images import validate_images

__all__ = ["METHODS", "make_extractor", "method_threads", "option_names", "validate_images"]

METHODS = ("multimodal", "cnn")


def method_threads(method: str, threads: int) -> int:
    """The threads a method's extraction uses of the `threads` it is given: the CNN uses
    them all; the multimodal extractor is single-threaded."""
    if method not in METHODS:
        raise ValueError(f"feature method must be one of {METHODS}, got {method!r}")
    return threads if method == "cnn" else 1


def option_names(method: str) -> tuple[str, ...]:
    """The options a feature method takes (the config's `features.<method>` keys)."""
    if method == "multimodal":
        from .multimodal import MultimodalExtractor

        params = inspect.signature(MultimodalExtractor.__init__).parameters
        return tuple(n for n, p in params.items() if n != "self" and p.kind is p.KEYWORD_ONLY)
    if method == "cnn":
        from .cnn.options import OPTION_NAMES

        return OPTION_NAMES
    raise ValueError(f"unknown feature method {method!r}; known methods: {', '.join(METHODS)}")


def check_options(method: str, options: Mapping[str, Any] | None) -> dict:
    """``options`` as a dict after checking that every key is one of the method's.

    Raises ``ValueError`` naming the first unknown key.
    """
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(f"options for method {method!r} must be a mapping, got {type(options).__name__}")
    allowed = option_names(method)
    for key in options:
        if key not in allowed:
            raise ValueError(
                f"unknown option {key!r} for feature method {method!r}; known options: {', '.join(allowed)}"
            )
    return dict(options)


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
        threads where torch still allows it) and ONNX Runtime's intra-op threads. The
        multimodal extractor is single-threaded and ignores it.
    """
    opts = check_options(method, options)
    if method == "multimodal":
        from .multimodal import MultimodalExtractor

        return MultimodalExtractor(**opts)
    from .cnn import CNNExtractor

    return CNNExtractor(**opts, threads=threads)
