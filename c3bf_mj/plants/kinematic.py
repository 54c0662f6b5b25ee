"""The kinematic plant: integrates the control model itself (the paper's Python
simulations); clearance is analytic, robot footprint against obstacle shapes."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.plants.base import Measurement, Plant
from c3bf_mj.robots import RobotSpec


class KinematicPlant(Plant):
    """RK4 on ``model`` from x0 (n,), ``substeps`` steps per control period; the
    footprint and the drawing pose come from ``spec``."""

    name = "kinematic"

    def __init__(self, model: ControlModel, x0: np.ndarray, spec: RobotSpec, obstacles: ObstacleField, substeps: int = 1):
        self.model, self.x, self.spec = model, np.array(x0, dtype=float), spec
        self.footprint, self.obstacles, self.substeps = spec.footprint, obstacles, int(substeps)

    def state(self):
        return self.x.copy()

    def apply(self, u, t, dt, estimate=None):
        h = dt / self.substeps
        x, u = tuple(self.x.tolist()), tuple(np.asarray(u, dtype=float).tolist())
        for _ in range(self.substeps):
            x = self.model.step_scalar(x, u, h)  # = model.step, in floats
        self.x = np.array(x)

    def qpos(self):
        return self.spec.qpos(self.x)

    def clearance(self, x: np.ndarray, t: float) -> np.ndarray:
        """Signed distance (k,) m between the footprint at state x and each obstacle at t."""
        return self.obstacles.clearances(self.footprint, self.model.pose(x), t)

    def measure(self, t):
        d = self.clearance(self.x, t)
        return Measurement(d, int(any(v < 0.0 for v in d.tolist())))  # (= d.min() < 0: no NaN in d)
