"""Independent, named random streams derived from one master seed.

Each purpose (exploration, split, reference draws, ...) gets its own generator, so that
changing how many numbers one stage draws never shifts another stage's draws.
"""

from __future__ import annotations

import zlib

import numpy as np


def stream(seed: int, purpose: str, *keys: str) -> np.random.Generator:
    """A generator keyed by the master seed, a purpose and optional names (e.g. an arena)."""
    words = [zlib.crc32(word.encode()) for word in (purpose, *keys)]
    return np.random.default_rng(np.random.SeedSequence([seed, *words]))


def integer_seed(seed: int, purpose: str, *keys: str) -> int:
    """An int seed for libraries that take one (e.g. scikit-learn's random_state)."""
    return int(stream(seed, purpose, *keys).integers(2**31 - 1))
