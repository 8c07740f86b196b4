"""The robot's 8 headings (paper Algorithm 1): its moves and the camera views at every stop.

Heading index h in 0 .. 7 is the angle theta = h * 2 pi / 8 from +x, counter-clockwise.
"""

from __future__ import annotations

import numpy as np

N_HEADINGS = 8
HEADING_STEP = 2.0 * np.pi / N_HEADINGS  # pi / 4
HEADING_ANGLES = 2 * np.pi * np.arange(N_HEADINGS) / N_HEADINGS  # theta of each heading index

_DECIMALS = 6  # k * 45 deg compares exactly after rounding


def heading_difference_deg(theta_a: np.ndarray, theta_b: np.ndarray) -> np.ndarray:
    """Circular difference in degrees between every theta of `theta_a` (rows) and of
    `theta_b` (columns), 0..180, rounded so that k*45 deg compares exactly."""
    diff = np.abs(np.degrees(theta_a[:, None] - theta_b[None, :])) % 360.0
    return np.round(np.minimum(diff, 360.0 - diff), _DECIMALS)
