"""Lane keeping: track a straight lane and return to it after the filter has pushed the robot off.

The paper's hardware runs drive a robot along a lane past obstacles and back; the
P-law of `eqn: Reference controls` never returns (it damps ω only). Here the lane is
the line through ``lane_point`` along ``lane_heading``; ``e`` (m) is the robot's
signed lateral offset from it (positive to the left) and ``psi`` (rad) its heading error.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.dynamics.base import wrap_angle
from c3bf_mj.sums import dot


class LaneKeeping:
    """``a = k1 (v_des - v)``, and for the steering:

    unicycle (PD on lateral and heading error): ``omega_des = -k_lat e - k_head psi``,
    ``alpha = k2 (omega_des - omega)``; for small psi at speed v the lateral error obeys
    ``e'' + k_head e' + v k_lat e = 0``;
    bicycle (Stanley on the lane line, at the front axle): ``delta = -psi + atan(-k e_f / (k_soft + |v|))``,
    clipped to ±(pi/2 - 1e-3) and mapped to beta.

    ``spec`` is the scenario's ``reference`` section (type ``lane_keeping``); ``length`` (m)
    is how much of the lane :meth:`path` draws.
    """

    def __init__(self, model: ControlModel, spec, length: float = 10.0):
        if model.yaw_rate_index is None and not model.slip_input:
            raise TypeError("LaneKeeping steers a model with a yaw-rate state (unicycle) or a slip input (bicycle)")
        self.model = model
        self.v_des, self.k1 = float(spec.v_des), float(spec.k1)
        self.k_lat, self.k_head, self.k2 = float(spec.k_lat), float(spec.k_head), float(spec.k2)
        self.k, self.k_soft = float(spec.k), float(spec.k_soft)
        self.point = np.asarray(spec.lane_point, dtype=float)
        self.heading = float(spec.lane_heading)
        self.normal = np.array([-np.sin(self.heading), np.cos(self.heading)])
        self.length = float(length)

    def lateral_error(self, p: np.ndarray) -> float:
        """Signed offset (m) of the point p (2,) from the lane, positive to its left."""
        return dot(np.asarray(p, dtype=float) - self.point, self.normal)

    def __call__(self, x: np.ndarray, t: float) -> np.ndarray:
        m, th, v = self.model, x[2], x[3]
        psi = wrap_angle(th - self.heading)
        a = self.k1 * (self.v_des - v)
        if m.yaw_rate_index is not None:  # steer through the yaw rate (the unicycle)
            omega_des = -self.k_lat * self.lateral_error(x[:2]) - self.k_head * psi
            return np.array([a, self.k2 * (omega_des - x[m.yaw_rate_index])])
        front = x[:2] + m.l_f * np.array([np.cos(th), np.sin(th)])
        delta = -psi + np.arctan2(-self.k * self.lateral_error(front), self.k_soft + abs(v))
        return np.array([a, m.beta_from_delta(np.clip(delta, -np.pi / 2 + 1e-3, np.pi / 2 - 1e-3))])

    def path(self) -> np.ndarray:
        """The lane (2, 2) to draw: ``length`` m of it from the lane point."""
        d = np.array([np.cos(self.heading), np.sin(self.heading)])
        return np.array([self.point, self.point + self.length * d])
