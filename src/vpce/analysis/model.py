"""One fitted model with its observations: the unit every per-model analysis takes."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd


@dataclass
class ModelData:
    """One model's observations: poses and splits, features, and its place cells."""

    poses: pd.DataFrame  # obs_id, stop, x, y, theta, heading, split (all observations, obs_id order)
    features: np.ndarray  # aligned with poses
    cells: object  # fitted VisualPlaceCells

    def split(self, name: str) -> np.ndarray:
        return (self.poses["split"] == name).to_numpy()

    @cached_property
    def activations(self) -> np.ndarray:
        """The cells' (dense) activations of every observation, computed once."""
        return self.cells.transform(self.features)

    def train_test(self):
        """Formation and evaluation masks, positions and heading indices of every observation."""
        train, test = self.split("formation"), self.split("evaluation")
        return train, test, self.poses[["x", "y"]].to_numpy(), self.poses["heading"].to_numpy()
