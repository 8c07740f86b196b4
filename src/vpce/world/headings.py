"""The robot's 8 headings (paper Algorithm 1): its moves and the camera views at every stop.

Heading index h in 0 .. 7 is the angle theta = h * 2 pi / 8 from +x, counter-clockwise.
"""

from __future__ import annotations

import numpy as np

N_HEADINGS = 8
HEADING_STEP = 2.0 * np.pi / N_HEADINGS  # pi / 4
HEADING_ANGLES = 2 * np.pi * np.arange(N_HEADINGS) / N_HEADINGS  # theta of each heading index
