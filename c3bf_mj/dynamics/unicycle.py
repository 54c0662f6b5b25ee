"""Acceleration-controlled unicycle (`eqn:Acceleration controlled Unicycle model`)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics.base import ControlModel


class Unicycle(ControlModel):
    """State (x, y, theta, v, omega), input (a, alpha).

    The cone's apex is the point at distance ``l`` (m) ahead of the axle centre
    (`eq:positionvectorunicycle`); ``l > 0`` keeps steering in ``Lg h``.
    """

    state_names = ("x", "y", "theta", "v", "omega")
    input_names = ("a", "alpha")
    theta_index = 2
    yaw_rate_index = 4

    def __init__(self, l: float, u_min, u_max):
        super().__init__(u_min, u_max)
        if not l > 0.0:
            raise ValueError(f"the unicycle reference offset l must be > 0 m, got {l}")
        self.l = float(l)

    def f(self, x):
        _, _, th, v, w = x
        return np.array([v * np.cos(th), v * np.sin(th), w, 0.0, 0.0])

    def g(self, x):
        g = np.zeros((5, 2))
        g[3, 0] = 1.0
        g[4, 1] = 1.0
        return g

    def reference_point(self, x):
        px, py, th = x[0], x[1], x[2]
        c, s = np.cos(th), np.sin(th)
        J = np.array([[1.0, 0.0, -self.l * s, 0.0, 0.0], [0.0, 1.0, self.l * c, 0.0, 0.0]])
        return np.array([px + self.l * c, py + self.l * s]), J

    def reference_velocity(self, x):
        th, v, w = x[2], x[3], x[4]
        c, s, l = np.cos(th), np.sin(th), self.l
        vel = np.array([v * c - l * w * s, v * s + l * w * c])
        J = np.array(
            [
                [0.0, 0.0, -v * s - l * w * c, c, -l * s],
                [0.0, 0.0, v * c - l * w * s, s, l * c],
            ]
        )
        return vel, J

    def translational_velocity(self, x):
        th, v = x[2], x[3]
        c, s = np.cos(th), np.sin(th)
        return np.array([v * c, v * s]), np.array([[0.0, 0.0, -v * s, c, 0.0], [0.0, 0.0, v * c, s, 0.0]])

    @property
    def yaw_braking(self):
        return float(min(-self.u_min[1], self.u_max[1]))

    def speed(self, x):
        return float(x[3])

    def brake_input(self, x, dt):
        target = np.array([-x[3] / dt, -x[4] / dt])
        return self.clip(target)
