"""Multimodal hand-crafted features (paper eq. 2): [HOG, colour histogram, spatial histogram].

Follows the authors' code as recorded in ``shared/design/parameters.md`` ("Features"):

``hog`` (3780-d)
    HOG with OpenCV ``HOGDescriptor`` parameters: window 64x128 (width x height), block
    16x16, block stride 8x8, cell 8x8, 9 unsigned orientation bins, Gaussian block window
    (``winSigma`` = 4, OpenCV's default ``(block w + block h) / 8``), L2-Hys block
    normalisation (threshold 0.2), no gamma correction. It is computed on the grey image
    (``cv2.COLOR_RGB2GRAY``) resized to 64x128.

    OpenCV 5 (the pinned ``opencv-python-headless`` 5.x) no longer ships
    ``cv2.HOGDescriptor`` (it moved to opencv_contrib). This module therefore contains a
    vectorised numpy port of OpenCV 4.x ``HOGDescriptor::compute`` for one window: the
    same [-1, 0, 1] gradients with BORDER_REFLECT_101, OpenCV's ``fastAtan2`` polynomial
    for the orientation, the same bilinear orientation vote, the same spatial (bilinear
    across the 2x2 cells of a block) and Gaussian weights, the same L2-Hys normalisation
    (including OpenCV's ``0.1 * 36`` first-pass epsilon) and the same descriptor layout
    (blocks column-major: x outer, y inner; cells inside a block likewise; 9 bins
    innermost). Checked against ``cv2.HOGDescriptor`` of opencv-python-headless 4.14: the
    largest absolute difference is at the float32 rounding level (see the tests). The port
    is used everywhere, so results do not depend on the installed OpenCV version.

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

from . import validate_images

__all__ = ["BLOCKS", "BLOCK_DIMS", "MultimodalExtractor", "hog_descriptors"]

BLOCKS = ("hog", "color", "spatial")
BLOCK_SCALINGS = ("none", "unit")

# HOG geometry (OpenCV HOGDescriptor((64, 128), (16, 16), (8, 8), (8, 8), 9)).
HOG_WIN_SIZE = (64, 128)  # (width, height), OpenCV order
HOG_BLOCK = 16
HOG_STRIDE = 8
HOG_CELL = 8
HOG_NBINS = 9
HOG_WIN_SIGMA = (HOG_BLOCK + HOG_BLOCK) / 8.0  # OpenCV getWinSigma() default: 4.0
HOG_L2HYS_THRESHOLD = 0.2
_HOG_NBLOCKS_X = (HOG_WIN_SIZE[0] - HOG_BLOCK) // HOG_STRIDE + 1  # 7
_HOG_NBLOCKS_Y = (HOG_WIN_SIZE[1] - HOG_BLOCK) // HOG_STRIDE + 1  # 15
_HOG_NCELLS = HOG_BLOCK // HOG_CELL  # 2 cells per block side
_HOG_BLOCK_HIST = _HOG_NCELLS * _HOG_NCELLS * HOG_NBINS  # 36

COLOR_BINS = 8
SPATIAL_SIZE = 32
INTERPOLATION = cv2.INTER_AREA
INTERPOLATION_NAME = "cv2.INTER_AREA"

BLOCK_DIMS = {
    "hog": _HOG_NBLOCKS_X * _HOG_NBLOCKS_Y * _HOG_BLOCK_HIST,  # 3780
    "color": COLOR_BINS**3,  # 512
    "spatial": SPATIAL_SIZE * SPATIAL_SIZE * 3,  # 3072
}

# OpenCV fastAtan2 polynomial (modules/core/src/mathfuncs_core.simd.hpp), float32 constants.
_RAD2DEG = np.float32(180.0 / np.pi)
_ATAN_P1 = np.float32(0.9997878412794807) * _RAD2DEG
_ATAN_P3 = np.float32(-0.3258083974640975) * _RAD2DEG
_ATAN_P5 = np.float32(0.1555786518463281) * _RAD2DEG
_ATAN_P7 = np.float32(-0.04432655554792128) * _RAD2DEG
_DBL_EPSILON_F = np.float32(np.finfo(np.float64).eps)
_DEG2RAD = np.float32(np.pi / 180.0)
_ANGLE_SCALE = np.float32(HOG_NBINS / np.pi)  # unsigned gradients


def _hog_axis_kernels() -> np.ndarray:
    """Per-pixel weights along one block axis, shape (2 tiles, 8 pixels, 2 cells).

    ``k[t, p, c]`` weights pixel ``8 * t + p`` of a 16-pixel block side for cell ``c``:
    the Gaussian window factor ``exp(-(p - 8)^2 / (2 sigma^2))`` times the bilinear cell
    weight of ``HOGCache::init`` (cell centres at 3.5 and 11.5; votes that would fall in
    cells outside the block are dropped). The 2-D block weight used by OpenCV,
    ``exp(-(di^2 + dj^2) / (2 sigma^2)) * wx * wy``, is the product of the two axes.
    """
    f32 = np.float32
    scale = 1.0 / (2.0 * HOG_WIN_SIGMA * HOG_WIN_SIGMA)
    d = np.arange(HOG_BLOCK, dtype=np.float64) - HOG_BLOCK * 0.5
    gauss = np.exp(-(d * d) * scale)
    w = np.zeros((HOG_BLOCK, _HOG_NCELLS), dtype=np.float64)
    for k in range(HOG_BLOCK):
        c = f32((k + f32(0.5)) / f32(HOG_CELL) - f32(0.5))
        c0 = int(np.floor(c))
        frac = f32(c - c0)
        if 0 <= c0 < _HOG_NCELLS:
            w[k, c0] = f32(1.0) - frac
        if 0 <= c0 + 1 < _HOG_NCELLS:
            w[k, c0 + 1] = frac
    kern = (gauss[:, None] * w).astype(np.float32)
    return kern.reshape(HOG_BLOCK // HOG_CELL, HOG_CELL, _HOG_NCELLS)


_HOG_KERNELS = _hog_axis_kernels()


def _fast_atan2_deg(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """OpenCV ``fastAtan2`` (float32, degrees in [0, 360), accuracy ~0.3 degrees)."""
    ax = np.abs(x)
    ay = np.abs(y)
    steep = ax < ay
    c = np.where(steep, ax, ay) / (np.where(steep, ay, ax) + _DBL_EPSILON_F)
    c2 = c * c
    a = (((_ATAN_P7 * c2 + _ATAN_P5) * c2 + _ATAN_P3) * c2 + _ATAN_P1) * c
    a = np.where(steep, np.float32(90.0) - a, a)
    a = np.where(x < 0, np.float32(180.0) - a, a)
    a = np.where(y < 0, np.float32(360.0) - a, a)
    return a.astype(np.float32, copy=False)


def hog_descriptors(grey: np.ndarray) -> np.ndarray:
    """HOG descriptors of a batch of grey 128x64 (height x width) uint8 windows.

    Returns float32 of shape (N, 3780), equal (to float32 rounding) to
    ``cv2.HOGDescriptor((64, 128), (16, 16), (8, 8), (8, 8), 9).compute(img)`` of OpenCV 4.x.
    """
    grey = np.asarray(grey)
    if grey.dtype != np.uint8 or grey.ndim != 3 or grey.shape[1:] != (HOG_WIN_SIZE[1], HOG_WIN_SIZE[0]):
        raise ValueError(f"expected uint8 windows of shape (N, 128, 64), got {grey.dtype} {grey.shape}")
    n, h, w = grey.shape
    g = grey.astype(np.float32)
    # [-1, 0, 1] derivatives, BORDER_REFLECT_101 (numpy "reflect").
    gp = np.pad(g, ((0, 0), (1, 1), (1, 1)), mode="reflect")
    dx = gp[:, 1:-1, 2:] - gp[:, 1:-1, :-2]
    dy = gp[:, 2:, 1:-1] - gp[:, :-2, 1:-1]
    mag = np.sqrt(dx * dx + dy * dy)
    angle = _fast_atan2_deg(dy, dx) * _DEG2RAD * _ANGLE_SCALE - np.float32(0.5)
    hidx = np.floor(angle)
    frac = (angle - hidx).astype(np.float32)
    hidx = hidx.astype(np.int64)
    w1 = mag * frac
    w0 = mag * (np.float32(1.0) - frac)
    h0 = np.where(hidx < 0, hidx + HOG_NBINS, np.where(hidx >= HOG_NBINS, hidx - HOG_NBINS, hidx))
    h1 = h0 + 1
    h1[h1 >= HOG_NBINS] = 0

    # Per-pixel orientation votes, layout (N, row, bin, column); a pixel's two bins differ.
    votes = np.zeros((n, h, HOG_NBINS, w), dtype=np.float32)
    np.put_along_axis(votes, h0[:, :, None, :], w0[:, :, None, :], axis=2)
    np.put_along_axis(votes, h1[:, :, None, :], w1[:, :, None, :], axis=2)

    # Separable block weighting on the 8x8 cell grid: a block at (bx, by) covers cell
    # tiles bx, bx + 1 and by, by + 1. Columns first ...
    k = _HOG_KERNELS
    tiles = votes.reshape(n, h, HOG_NBINS, w // HOG_CELL, HOG_CELL)
    cols = tiles[:, :, :, :-1] @ k[0] + tiles[:, :, :, 1:] @ k[1]  # (N, row, bin, bx, cx)
    # ... then rows.
    cols = np.ascontiguousarray(cols.transpose(0, 2, 3, 4, 1))  # (N, bin, bx, cx, row)
    tiles = cols.reshape(n, HOG_NBINS, _HOG_NBLOCKS_X, _HOG_NCELLS, h // HOG_CELL, HOG_CELL)
    hist = tiles[:, :, :, :, :-1] @ k[0] + tiles[:, :, :, :, 1:] @ k[1]  # (N, bin, bx, cx, by, cy)
    # -> (N, bx, by, cx, cy, bin): OpenCV's descriptor layout.
    hist = hist.transpose(0, 2, 4, 3, 5, 1).astype(np.float64)
    hist = hist.reshape(n, _HOG_NBLOCKS_X * _HOG_NBLOCKS_Y, _HOG_BLOCK_HIST)

    # L2-Hys, exactly as HOGDescriptor::normalizeBlockHistogram.
    norm = np.sqrt(np.sum(hist * hist, axis=-1, keepdims=True))
    hist = np.minimum(hist * (1.0 / (norm + _HOG_BLOCK_HIST * 0.1)), HOG_L2HYS_THRESHOLD)
    norm = np.sqrt(np.sum(hist * hist, axis=-1, keepdims=True))
    hist = hist * (1.0 / (norm + 1e-3))
    return hist.reshape(n, BLOCK_DIMS["hog"]).astype(np.float32)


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
                "implementation": "numpy port of OpenCV 4.x HOGDescriptor::compute (vpce.features.multimodal)",
                "input": "grey (cv2.COLOR_RGB2GRAY) resized to 64x128 (width x height)",
                "win_size": list(HOG_WIN_SIZE),
                "block_size": [HOG_BLOCK, HOG_BLOCK],
                "block_stride": [HOG_STRIDE, HOG_STRIDE],
                "cell_size": [HOG_CELL, HOG_CELL],
                "nbins": HOG_NBINS,
                "signed_gradient": False,
                "win_sigma": HOG_WIN_SIGMA,
                "block_norm": "L2-Hys",
                "l2hys_threshold": HOG_L2HYS_THRESHOLD,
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
