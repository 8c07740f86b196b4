"""Multimodal hand-crafted features (paper eq. 2): [HOG, colour histogram, spatial histogram].

Follows the authors' code (``docs/parameters.md``, "Features"):

``hog`` (3780-d)
    OpenCV ``cv2.HOGDescriptor``: window 64x128 (width x height), block 16x16, block
    stride 8x8, cell 8x8, 9 unsigned orientation bins, OpenCV's defaults otherwise
    (Gaussian block window, L2-Hys normalisation at 0.2, no gamma correction), computed on
    the grey image (``cv2.COLOR_RGB2GRAY``) resized to 64x128. OpenCV 5 dropped
    ``HOGDescriptor``, so the lock pins opencv-python-headless 4.x.

``color`` (512-d)
    RGB colour histogram, 8x8x8 bins over [0, 256) (``cv2.calcHist``), L2-normalised.
    Index ``r_bin * 64 + g_bin * 8 + b_bin`` with ``bin = value // 32``.

``spatial`` (3072-d)
    The image resized to 32x32 RGB, values flattened in (row, column, channel) order. The
    values are raw pixel intensities 0-255 as float32, as the authors did. Note that this
    block then dominates Euclidean distances (its norm is ~10^3-10^4 against 1 for the
    colour histogram and a few units for HOG); ``block_scaling="unit"`` removes that.

All resizing uses ``cv2.resize`` with ``cv2.INTER_AREA`` (pixel-area averaging: the
anti-aliased choice for the downscaling done here; OpenCV falls back to bilinear-like
interpolation when upscaling). The output is deterministic: byte-identical for identical
input.
"""

from __future__ import annotations

import cv2
import numpy as np

from .images import validate_images

__all__ = ["BLOCKS", "BLOCK_DIMS", "MultimodalExtractor", "hog_descriptors"]

BLOCKS = ("hog", "color", "spatial")
BLOCK_SCALINGS = ("none", "unit")

# HOG geometry (OpenCV HOGDescriptor((64, 128), (16, 16), (8, 8), (8, 8), 9)).
HOG_WIN_SIZE = (64, 128)  # (width, height), OpenCV order
HOG_BLOCK = 16
HOG_STRIDE = 8
HOG_CELL = 8
HOG_NBINS = 9

COLOR_BINS = 8
SPATIAL_SIZE = 32
INTERPOLATION = cv2.INTER_AREA
INTERPOLATION_NAME = "cv2.INTER_AREA"

BLOCK_DIMS = {
    "hog": ((HOG_WIN_SIZE[0] - HOG_BLOCK) // HOG_STRIDE + 1)
    * ((HOG_WIN_SIZE[1] - HOG_BLOCK) // HOG_STRIDE + 1)
    * (HOG_BLOCK // HOG_CELL) ** 2
    * HOG_NBINS,  # 3780
    "color": COLOR_BINS**3,  # 512
    "spatial": SPATIAL_SIZE * SPATIAL_SIZE * 3,  # 3072
}

_HOG = cv2.HOGDescriptor(
    HOG_WIN_SIZE, (HOG_BLOCK, HOG_BLOCK), (HOG_STRIDE, HOG_STRIDE), (HOG_CELL, HOG_CELL), HOG_NBINS
)


def hog_descriptors(grey: np.ndarray) -> np.ndarray:
    """HOG descriptors (N, 3780) of a batch of grey 128x64 (height x width) uint8 windows."""
    grey = np.asarray(grey)
    if grey.dtype != np.uint8 or grey.ndim != 3 or grey.shape[1:] != (HOG_WIN_SIZE[1], HOG_WIN_SIZE[0]):
        raise ValueError(f"expected uint8 windows of shape (N, 128, 64), got {grey.dtype} {grey.shape}")
    out = np.empty((len(grey), BLOCK_DIMS["hog"]), dtype=np.float32)
    for i, window in enumerate(grey):
        out[i] = _HOG.compute(np.ascontiguousarray(window)).reshape(-1)
    return out


def _as_contiguous(image: np.ndarray) -> np.ndarray:
    return image if image.flags["C_CONTIGUOUS"] else np.ascontiguousarray(image)


class MultimodalExtractor:
    """Multimodal feature vector ``[HOG, colour histogram, spatial histogram]`` (eq. 2).

    Parameters (keyword-only)
    -------------------------
    blocks:
        Which blocks to compute, a list that is a subset of ``["hog", "color", "spatial"]``
        given in that canonical order (default: all three, 7364-d).
    block_scaling:
        ``"none"`` (default, as the authors: blocks concatenated unweighted, so the raw
        0-255 spatial block dominates distances) or ``"unit"`` (each block divided by its L2
        norm; an all-zero block, e.g. HOG of a flat image, stays zero).
    """

    method = "multimodal"

    def __init__(self, *, blocks=BLOCKS, block_scaling: str = "none"):
        if isinstance(blocks, str) or not hasattr(blocks, "__iter__"):
            raise ValueError(f"option 'blocks' must be a list of block names, got {blocks!r}")
        blocks = list(blocks)
        if not blocks:
            raise ValueError("option 'blocks' must name at least one block")
        for b in blocks:
            if b not in BLOCKS:
                raise ValueError(f"option 'blocks': unknown block {b!r}; known blocks: {', '.join(BLOCKS)}")
        if len(set(blocks)) != len(blocks):
            raise ValueError(f"option 'blocks' has duplicates: {blocks!r}")
        canonical = [b for b in BLOCKS if b in blocks]
        if blocks != canonical:
            raise ValueError(f"option 'blocks' must be in canonical order {canonical!r}, got {blocks!r}")
        if block_scaling not in BLOCK_SCALINGS:
            raise ValueError(
                f"option 'block_scaling' must be one of {', '.join(BLOCK_SCALINGS)}, got {block_scaling!r}"
            )
        self.blocks = tuple(blocks)
        self.block_scaling = block_scaling
        offsets, start = {}, 0
        for b in self.blocks:
            offsets[b] = (start, start + BLOCK_DIMS[b])
            start += BLOCK_DIMS[b]
        self.block_slices = {b: slice(*offsets[b]) for b in self.blocks}
        self.dim = start

    @property
    def metadata(self) -> dict:
        spans = {b: [s.start, s.stop] for b, s in self.block_slices.items()}
        return {
            "method": self.method,
            "dim": self.dim,
            "blocks": list(self.blocks),
            "block_dims": {b: BLOCK_DIMS[b] for b in self.blocks},
            "block_spans": spans,
            "block_scaling": self.block_scaling,
            "resize_interpolation": INTERPOLATION_NAME,
            "hog": {
                "implementation": f"cv2.HOGDescriptor (OpenCV {cv2.__version__})",
                "input": "grey (cv2.COLOR_RGB2GRAY) resized to 64x128 (width x height)",
                "win_size": list(HOG_WIN_SIZE),
                "block_size": [HOG_BLOCK, HOG_BLOCK],
                "block_stride": [HOG_STRIDE, HOG_STRIDE],
                "cell_size": [HOG_CELL, HOG_CELL],
                "nbins": HOG_NBINS,
                "signed_gradient": False,
                "win_sigma": _HOG.getWinSigma(),
                "block_norm": "L2-Hys",
                "l2hys_threshold": _HOG.L2HysThreshold,
                "gamma_correction": False,
                "layout": "blocks x-major (7 x 15), cells x-major (2 x 2), 9 bins",
            },
            "color": {
                "space": "RGB",
                "bins": [COLOR_BINS] * 3,
                "range": [0, 256],
                "normalisation": "L2",
                "layout": "r_bin*64 + g_bin*8 + b_bin",
            },
            "spatial": {
                "size": [SPATIAL_SIZE, SPATIAL_SIZE],
                "values": "raw pixel values 0-255",
                "layout": "row, column, RGB",
            },
            "opencv_version": cv2.__version__,
            "numpy_version": np.__version__,
        }

    def transform(self, images: np.ndarray) -> np.ndarray:
        """Features of a batch ``(N, H, W, 3)`` uint8 RGB -> ``(N, dim)`` float32."""
        images = validate_images(images)
        n = images.shape[0]
        out = np.empty((n, self.dim), dtype=np.float32)
        chunk = 64  # bounds the HOG working memory (~ chunk * 2.4 MB)
        for start in range(0, n, chunk):
            stop = min(n, start + chunk)
            self._transform_chunk(images[start:stop], out[start:stop])
        return out

    def _transform_chunk(self, images: np.ndarray, out: np.ndarray) -> None:
        n = images.shape[0]
        want_hog = "hog" in self.block_slices
        grey = np.empty((n, HOG_WIN_SIZE[1], HOG_WIN_SIZE[0]), dtype=np.uint8) if want_hog else None
        for k in range(n):
            img = _as_contiguous(images[k])
            if want_hog:
                g = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
                grey[k] = cv2.resize(g, HOG_WIN_SIZE, interpolation=INTERPOLATION)
            if "color" in self.block_slices:
                hist = cv2.calcHist([img], [0, 1, 2], None, [COLOR_BINS] * 3, [0, 256] * 3)
                hist = hist.reshape(-1).astype(np.float64)
                out[k, self.block_slices["color"]] = hist / np.sqrt(np.dot(hist, hist))
            if "spatial" in self.block_slices:
                small = cv2.resize(img, (SPATIAL_SIZE, SPATIAL_SIZE), interpolation=INTERPOLATION)
                out[k, self.block_slices["spatial"]] = small.reshape(-1)
        if want_hog:
            out[:, self.block_slices["hog"]] = hog_descriptors(grey)
        if self.block_scaling == "unit":
            for b, sl in self.block_slices.items():
                if b == "color":
                    continue  # already unit L2 norm
                block = out[:, sl].astype(np.float64)
                norm = np.sqrt(np.sum(block * block, axis=1, keepdims=True))
                out[:, sl] = np.divide(block, norm, out=np.zeros_like(block), where=norm > 0)
