"""The CNN feature extractor (paper eq. 1): resize, normalise, run the trunk, return float32."""

from __future__ import annotations

import logging
from concurrent.futures import ThreadPoolExecutor
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import cv2
import numpy as np
import torch

from ..images import validate_images
from . import onnx_runtime
from .backbones import efficientnet_features, resnet50_features
from .options import CNNOptions
from .runtime import (
    allocator_tuned,
    inference_context,
    resolve_device,
    resolve_precision,
    resolve_runtime,
    set_threads,
    tune_cpu_allocator,
)
from .weights import Weights, choose_backbone

log = logging.getLogger("vpce.features")

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
INTERPOLATION = cv2.INTER_AREA
INTERPOLATION_NAME = "cv2.INTER_AREA"


class CNNExtractor:
    """CNN features (paper eq. 1). Options are keyword-only, those of :class:`CNNOptions`.

    threads: ``torch.set_num_threads`` (and inter-op threads where still allowed), ONNX
        Runtime's intra-op threads, and the number of threads resizing images; ``None``
        leaves torch's setting alone and gives ONNX Runtime torch's count.
    """

    method = "cnn"

    def __init__(self, *, threads: int | None = 1, **options):
        self.options = options = CNNOptions(**options)
        weights_path = options.weights_path
        if weights_path is not None and (options.backbone == "efficientnet_lite0" or options.weights == "random"):
            # e.g. an extractor re-created from metadata after 'auto' fell back to EfficientNet
            log.info("option 'weights_path' ignored: it is for ResNet50 ImageNet weights only")
            weights_path = None
        self.device = resolve_device(options.device)
        # Before the weights are looked for: a runtime that cannot run here is refused first.
        self.precision = resolve_precision(options.precision, self.device)
        self.runtime = resolve_runtime(options.runtime, self.device, self.precision)
        set_threads(threads)
        self.malloc_tuned = (
            tune_cpu_allocator() if (options.tune_malloc and self.device.type == "cpu") else allocator_tuned()
        )
        self._threads = max(1, int(threads)) if threads is not None else max(1, torch.get_num_threads())
        self._resize_pool: ThreadPoolExecutor | None = None

        self.backbone, found, self.backbone_reason = choose_backbone(
            options.backbone, options.weights, weights_path, options.download, float(options.download_timeout)
        )
        self._weights = Weights(None, found.source, found.file, found.sha256)
        if self.backbone == "resnet50":
            model = resnet50_features(found.state_dict, options.seed, options.pool)
        else:
            model = efficientnet_features(options.weights == "imagenet", options.seed, options.input_size, options.pool)
        del found
        self.model = model.eval().requires_grad_(False).to(self.device, memory_format=torch.channels_last)

        mean = torch.tensor(IMAGENET_MEAN, dtype=torch.float32)
        std = torch.tensor(IMAGENET_STD, dtype=torch.float32)
        # (x / 255 - mean) / std == x * scale + shift
        self._scale = (1.0 / (255.0 * std)).view(1, 3, 1, 1).to(self.device)
        self._shift = (-mean / std).view(1, 3, 1, 1).to(self.device)

        size = options.input_size
        with inference_context(self.device, self.precision):
            probe = self.model(torch.zeros(1, 3, size, size, device=self.device).to(memory_format=torch.channels_last))
        self.dim = int(probe.shape[1])
        self._session = None
        if self.runtime == "onnxruntime":
            graph = onnx_runtime.export_onnx(self.model, size)
            self._session = onnx_runtime.inference_session(graph, self._threads)
        log.info(
            "CNN features: %s (%s weights, %s), pool=%s, %d-d, %s, %s, %s",
            self.backbone,
            options.weights,
            self._weights.source,
            options.pool,
            self.dim,
            self.precision,
            self.device,
            self.runtime,
        )

    @property
    def pool(self) -> str:
        return self.options.pool

    @property
    def input_size(self) -> int:
        return self.options.input_size

    @property
    def batch_size(self) -> int:
        return self.options.batch_size

    @property
    def metadata(self) -> dict:
        md = {
            "method": self.method,
            "backbone": self.backbone,
            "backbone_reason": self.backbone_reason,
            "weights": self.options.weights,
            "weights_source": self._weights.source,
            # The file name only: with the SHA-256 it identifies the weights, and the
            # metadata stays the same wherever the environment is installed.
            "weights_file": Path(self._weights.file).name if self._weights.file else None,
            "weights_sha256": self._weights.sha256,
            "precision": self.precision,
            "precision_requested": self.options.precision,
            "pool": self.pool,
            "input_size": self.input_size,
            "resize_interpolation": INTERPOLATION_NAME,
            "normalisation": {"mean": list(IMAGENET_MEAN), "std": list(IMAGENET_STD), "input": "pixel / 255"},
            "runtime": self.runtime,
            "runtime_requested": self.options.runtime,
            "memory_format": "channels_last" if self.runtime == "torch" else "NCHW",
            "device": str(self.device),
            "device_name": torch.cuda.get_device_name(self.device) if self.device.type == "cuda" else "cpu",
            "batch_size": self.batch_size,
            "threads": self._threads,
            "malloc_tuned": self.malloc_tuned,
            "torch_version": torch.__version__,
            "onnxruntime_version": onnx_runtime.version() if self.runtime == "onnxruntime" else None,
            "dim": self.dim,
        }
        if self.options.weights == "random":
            md["seed"] = self.options.seed
        if self.backbone == "resnet50":  # the package that built the network
            import torchvision

            md["torchvision_version"] = torchvision.__version__
        if self.backbone == "efficientnet_lite0":
            try:
                md["efficientnet_lite_pytorch_version"] = version("efficientnet-lite-pytorch")
            except PackageNotFoundError:  # pragma: no cover
                md["efficientnet_lite_pytorch_version"] = None
        return md

    def preprocess(self, images: np.ndarray) -> torch.Tensor:
        """Resize and normalise a uint8 batch -> float32 NCHW tensor (channels_last) on the device."""
        images = validate_images(images)
        n, h, w, _ = images.shape
        s = self.input_size
        if (h, w) == (s, s):
            batch = np.ascontiguousarray(images)
        else:
            batch = np.empty((n, s, s, 3), dtype=np.uint8)

            def resize(lo: int, hi: int) -> None:
                for i in range(lo, hi):
                    batch[i] = cv2.resize(images[i], (s, s), interpolation=INTERPOLATION)

            workers = min(self._threads, n)
            if workers > 1:  # cv2.resize releases the GIL
                if self._resize_pool is None:
                    self._resize_pool = ThreadPoolExecutor(self._threads, thread_name_prefix="vpce-resize")
                bounds = np.linspace(0, n, workers + 1).astype(int)
                chunks = zip(bounds[:-1], bounds[1:], strict=True)
                for fut in [self._resize_pool.submit(resize, lo, hi) for lo, hi in chunks]:
                    fut.result()
            else:
                resize(0, n)
        x = torch.from_numpy(batch).to(self.device, non_blocking=False)
        # NHWC -> NCHW view: exactly the channels_last layout, no copy.
        x = x.permute(0, 3, 1, 2).to(torch.float32)
        x = torch.addcmul(self._shift, x, self._scale)
        return x.contiguous(memory_format=torch.channels_last)

    def transform(self, images: np.ndarray) -> np.ndarray:
        """Features of ``(N, H, W, 3)`` uint8 RGB images -> ``(N, dim)`` float32."""
        images = validate_images(images)
        n = images.shape[0]
        out = np.empty((n, self.dim), dtype=np.float32)
        for start in range(0, n, self.batch_size):
            stop = min(n, start + self.batch_size)
            out[start:stop] = self.forward(self.preprocess(images[start:stop]))
        return out

    def forward(self, batch: torch.Tensor) -> np.ndarray:
        """The network on one preprocessed batch (`preprocess`), in this extractor's runtime ->
        float32 features. ONNX Runtime's graph takes `input_size` x `input_size` images only."""
        if self._session is not None:
            return onnx_runtime.run(self._session, batch)
        with inference_context(self.device, self.precision):
            return self.model(batch).float().cpu().numpy()
