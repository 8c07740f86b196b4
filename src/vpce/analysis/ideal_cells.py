"""Ideal Gaussian place cells from RatInABox (a package this project did not write), as
ground truth for the place-field pipeline and as the reference a VPCE cell is shown beside."""

from __future__ import annotations

import math

import numpy as np


def ideal_place_cells(xy, centres, widths, boundary) -> np.ndarray:
    """(n_observations, n_cells) firing of RatInABox `PlaceCells` ("gaussian", max rate 1,
    Euclidean distance) with the given centres and widths (m), at the positions `xy`,
    in an environment bounded by the polygon `boundary`."""
    from ratinabox.Agent import Agent
    from ratinabox.Environment import Environment
    from ratinabox.Neurons import PlaceCells

    centres = np.atleast_2d(np.asarray(centres, dtype=float))
    environment = Environment(params={"boundary": np.asarray(boundary, dtype=float).tolist()})
    cells = PlaceCells(
        Agent(environment),
        params={
            "n": len(centres),
            "description": "gaussian",
            "widths": np.broadcast_to(np.asarray(widths, dtype=float), (len(centres),)).copy(),
            "place_cell_centres": centres,
            "wall_geometry": "euclidean",
            "min_fr": 0.0,
            "max_fr": 1.0,
        },
    )
    return np.asarray(cells.get_state(evaluate_at=None, pos=np.asarray(xy, dtype=float))).T


def width_of_field(area_m2: float, threshold_fraction: float) -> float:
    """The Gaussian width whose field above `threshold_fraction` of the peak has `area_m2`:
    area = 2 pi s^2 ln(1 / threshold)."""
    return math.sqrt(area_m2 / (2 * math.pi * math.log(1 / threshold_fraction)))
