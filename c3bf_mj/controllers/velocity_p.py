"""The paper's velocity P-law (`eqn: Reference controls`)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import ControlModel


class VelocityP:
    """Track a constant forward speed v_des (m/s) with gain k1 (1/s).

    unicycle: ``(a, alpha) = (k1 (v_des - v), -k2 omega)``; bicycle:
    ``(a, beta) = (k1 (v_des - v), 0)``; point mass: ``a = k1 (v_des e - v)`` with e
    the model's heading (each model's ``velocity_p``).
    """

    def __init__(self, model: ControlModel, v_des: float, k1: float, k2: float):
        self.model, self.v_des, self.k1, self.k2 = model, float(v_des), float(k1), float(k2)

    def __call__(self, x: np.ndarray, t: float) -> np.ndarray:
        return self.model.velocity_p(x, self.v_des, self.k1, self.k2)

    def path(self) -> np.ndarray | None:
        """The reference path (N, 2) to draw, or None."""
        return None
