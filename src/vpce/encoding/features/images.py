"""The one input every feature extractor takes: a batch of RGB uint8 images."""

from __future__ import annotations

from typing import Any

import numpy as np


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
