"""The CNN extractor's options: their names, defaults, allowed values and checks, in one place.

The config schema (`features.cnn` in `workflow/schemas/config.schema.yaml`) and the key
table of `config/README.md` list the same keys and choices; a test holds them together.
Importing this module does not import torch.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

CHOICES = {
    "backbone": ("auto", "resnet50", "efficientnet_lite0"),
    "weights": ("imagenet", "random"),
    "pool": ("avg", "none"),
    "precision": ("auto", "fp32", "bf16"),
    "device": ("auto", "cpu", "cuda"),
    "runtime": ("auto", "torch", "onnxruntime"),
}
INTEGER_MINIMUM = {"seed": 0, "input_size": 32, "batch_size": 1}
BOOLEANS = ("download", "tune_malloc")
# ONNX Runtime runs the network in fp32 on the CPU: the precision and device it can take.
ONNXRUNTIME_PRECISIONS = ("auto", "fp32")
ONNXRUNTIME_DEVICES = ("auto", "cpu")
DEFAULT_DOWNLOAD_TIMEOUT = 10.0


@dataclass(frozen=True)
class CNNOptions:
    """backbone: ``auto`` (ResNet50 when its ImageNet weights can be had, else
        EfficientNet-Lite0) | ``resnet50`` | ``efficientnet_lite0``.
    weights: ``imagenet`` | ``random`` (a seeded control).
    weights_path: a ResNet50 state-dict file, tried before torchvision's cache (ignored for
        EfficientNet-Lite0 and random weights).
    download: let torchvision download missing ResNet50 weights.
    download_timeout: seconds for the DNS look-up and each socket operation of a download.
    seed: seed of the random initialisation for ``weights="random"``.
    pool: ``avg`` (the pooled vector) | ``none`` (the flattened final map, (C, H, W) order).
    input_size: side of the square network input.
    precision: ``auto`` (bf16 where native, else fp32) | ``fp32`` | ``bf16``.
    batch_size: images per forward pass.
    device: ``auto`` (CUDA when available, else CPU) | ``cpu`` | ``cuda``.
    runtime: ``auto`` (ONNX Runtime for fp32 on the CPU, else torch) | ``torch`` |
        ``onnxruntime`` (fp32 on the CPU only).
    tune_malloc: on the CPU, keep glibc from unmapping the activations of every forward
        pass (`vpce.encoding.features.cnn.runtime.tune_cpu_allocator`; process-wide).
    """

    backbone: str = "auto"
    weights: str = "imagenet"
    weights_path: str | os.PathLike | None = None
    download: bool = True
    download_timeout: float = DEFAULT_DOWNLOAD_TIMEOUT
    seed: int = 0
    pool: str = "avg"
    input_size: int = 224
    precision: str = "auto"
    batch_size: int = 32
    device: str = "auto"
    runtime: str = "auto"
    tune_malloc: bool = True

    def __post_init__(self):
        for key, allowed in CHOICES.items():
            value = getattr(self, key)
            if value not in allowed:
                raise ValueError(f"option {key!r} must be one of {', '.join(allowed)}; got {value!r}")
        for key in BOOLEANS:
            value = getattr(self, key)
            if not isinstance(value, bool):
                raise ValueError(f"option {key!r} must be true or false, got {value!r}")
        timeout = self.download_timeout
        if isinstance(timeout, bool) or not (isinstance(timeout, (int, float)) and timeout > 0):
            raise ValueError(f"option 'download_timeout' must be a positive number, got {timeout!r}")
        for key, low in INTEGER_MINIMUM.items():
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ValueError(f"option {key!r} must be an integer >= {low}, got {value!r}")
        if self.runtime == "onnxruntime" and (
            self.precision not in ONNXRUNTIME_PRECISIONS or self.device not in ONNXRUNTIME_DEVICES
        ):
            raise ValueError(
                f"option 'runtime' is 'onnxruntime', which runs fp32 on the CPU, but 'precision' is "
                f"{self.precision!r} and 'device' {self.device!r}: set 'runtime' to torch or auto"
            )
        if self.weights_path == "":
            object.__setattr__(self, "weights_path", None)
        if self.weights_path is not None and not isinstance(self.weights_path, (str, os.PathLike)):
            raise ValueError(f"option 'weights_path' must be a path, got {self.weights_path!r}")


OPTION_NAMES = tuple(field.name for field in dataclasses.fields(CNNOptions))
