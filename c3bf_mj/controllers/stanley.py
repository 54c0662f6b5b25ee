"""Stanley path tracking on a cubic spline (the paper's `fig:python_sim2` set-up)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.controllers.spline import CubicPath
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.dynamics.base import wrap_angle
from c3bf_mj.sums import dot


class Stanley:
    """Steering from Stanley's law at the front axle, speed from a P-law.

    ``delta = psi + atan(k e / (k_soft + v))`` with psi the heading error (rad) and e
    the cross-track error (m, positive when the path lies to the left), clipped to
    the model's steering range and mapped to beta; ``a = k1 (v_des - v)``.
    """

    def __init__(self, model: ControlModel, path: CubicPath, v_des: float, k: float, k_soft: float, k1: float):
        if not model.slip_input:
            raise TypeError("Stanley steers a model with a slip input (the bicycle)")
        self.model, self.path_ = model, path
        self.v_des, self.k, self.k_soft, self.k1 = float(v_des), float(k), float(k_soft), float(k1)
        self._index: int | None = None

    def __call__(self, x: np.ndarray, t: float) -> np.ndarray:
        m = self.model
        th, v = x[2], x[3]
        front = x[:2] + m.l_f * np.array([np.cos(th), np.sin(th)])
        self._index = i = self.path_.nearest(front, self._index)
        path_th = self.path_.heading[i]
        normal = np.array([-np.sin(path_th), np.cos(path_th)])
        e = dot(self.path_.xy[i] - front, normal)
        delta = wrap_angle(path_th - th) + np.arctan2(self.k * e, self.k_soft + abs(v))
        beta = m.beta_from_delta(np.clip(delta, -np.pi / 2 + 1e-3, np.pi / 2 - 1e-3))
        return np.array([self.k1 * (self.v_des - v), beta])

    def path(self) -> np.ndarray:
        return self.path_.xy
