"""Double-integrator point mass (`eqn:Acceleration controlled Point mass model`)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics.base import ControlModel, Kinematics
from c3bf_mj.sums import dot, matvec

_JP = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0))
_JV = ((0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))


class PointMass(ControlModel):
    """State (x, y, vx, vy), input (ax, ay); no heading.

    ``heading`` (rad) is the direction along which ``speed`` is measured (the
    scenario's initial theta).
    """

    state_names = ("x", "y", "vx", "vy")
    input_names = ("ax", "ay")
    theta_index = None

    def __init__(self, u_min, u_max, heading: float = 0.0):
        super().__init__(u_min, u_max)
        self.heading = float(heading)
        self._e = np.array([np.cos(heading), np.sin(heading)])
        self._e_floats = tuple(self._e.tolist())
        self._u_top = float(np.max(self.u_max))  # the largest bound, m/s^2 (the turns' lateral push)

    def f(self, x):
        return np.array([x[2], x[3], 0.0, 0.0])

    def g(self, x):
        g = np.zeros((4, 2))
        g[2, 0] = g[3, 1] = 1.0
        return g

    def reference_point(self, x):
        J = np.zeros((2, 4))
        J[0, 0] = J[1, 1] = 1.0
        return np.array([x[0], x[1]]), J

    def reference_velocity(self, x):
        J = np.zeros((2, 4))
        J[0, 2] = J[1, 3] = 1.0
        return np.array([x[2], x[3]]), J

    def reference_points(self, X):
        return np.array(np.asarray(X, dtype=float).reshape(-1, 4)[:, :2])

    def xdot_scalar(self, x, u):
        return (x[2], x[3], 0.0 + u[0], 0.0 + u[1])

    def kinematics(self, x):
        xs = tuple(x.tolist()) if isinstance(x, np.ndarray) else tuple(x)
        return Kinematics(xs, *kinematics_floats(xs, self.heading))

    @property
    def braking_deceleration(self):
        return float(min(np.min(-self.u_min), np.min(self.u_max)))  # a box gives at least this along any direction

    def velocity_p(self, x, v_des, k1, k2):
        """``a = k1 (v_des e - v)`` with e the model's heading."""
        e = np.array([np.cos(self.heading), np.sin(self.heading)])
        return k1 * (v_des * e - x[2:4])

    def speed(self, x):
        return dot(self._e, x[2:4])

    def reference_points(self, X):
        return X[:, :2].copy()

    def reference_velocities(self, X):
        return X[:, 2:4].copy()

    def speeds(self, X):
        return matvec(X[:, 2:4], self._e)

    def brake_input(self, x, dt):
        return self.clip(-x[2:4] / dt)

    def turn_input(self, x, dt, side):
        lateral = np.array([-self._e[1], self._e[0]]) * side
        return self.clip(-x[2:4] / dt + lateral * float(np.max(self.u_max)) * 2.0)

    def swerve_input(self, x, dt, side):
        e = self._e
        return self.clip(np.array([-e[1], e[0]]) * side * float(np.max(self.u_max)))

    def step_scalar(self, x, u, dt):
        """``ControlModel.step_scalar``, operation for operation (``step_floats``)."""
        return step_floats(x, u, dt)

    def brake_input_scalar(self, x, dt):
        return brake_floats(x, dt, self._lo, self._hi)

    def turn_input_scalar(self, x, dt, side):
        return turn_floats(x, dt, side, self._lo, self._hi, self._e_floats, self._u_top)

    def swerve_input_scalar(self, x, dt, side):
        return swerve_floats(side, self._lo, self._hi, self._e_floats, self._u_top)

    def pose(self, x):
        return float(x[0]), float(x[1]), self.heading


# -- the model in plain floats: x, u float sequences, only ``math``, so ``manoeuvre_kernel`` compiles
# these same functions. lo, hi: the input bounds (2,); e: the heading's unit vector (2,); top: max(hi)
def step_floats(x, u, dt):
    """One RK4 step (dt s) of u from x (4,) -> (4,): ``ControlModel.step_scalar``'s numbers."""
    px, py, vx, vy = x[0], x[1], x[2], x[3]
    a0, a1 = 0.0 + u[0], 0.0 + u[1]
    h = 0.5 * dt
    vx2, vy2 = vx + h * a0, vy + h * a1  # the velocities of x + h k1, x + h k2, x + dt k3
    vx3, vy3 = vx + h * a0, vy + h * a1
    vx4, vy4 = vx + dt * a0, vy + dt * a1
    w = dt / 6.0
    return (px + w * (vx + 2.0 * vx2 + 2.0 * vx3 + vx4), py + w * (vy + 2.0 * vy2 + 2.0 * vy3 + vy4),
            vx + w * (a0 + 2.0 * a0 + 2.0 * a0 + a0), vy + w * (a1 + 2.0 * a1 + 2.0 * a1 + a1))


def brake_floats(x, dt, lo, hi):
    """``PointMass.brake_input`` in floats."""
    t0, t1 = -x[2] / dt, -x[3] / dt
    t0 = lo[0] if lo[0] > t0 else t0
    t1 = lo[1] if lo[1] > t1 else t1
    return (hi[0] if hi[0] < t0 else t0), (hi[1] if hi[1] < t1 else t1)


def turn_floats(x, dt, side, lo, hi, e, top):
    """``PointMass.turn_input`` in floats."""
    t0 = -x[2] / dt + -e[1] * side * top * 2.0
    t1 = -x[3] / dt + e[0] * side * top * 2.0
    t0 = lo[0] if lo[0] > t0 else t0
    t1 = lo[1] if lo[1] > t1 else t1
    return (hi[0] if hi[0] < t0 else t0), (hi[1] if hi[1] < t1 else t1)


def swerve_floats(side, lo, hi, e, top):
    """``PointMass.swerve_input`` in floats."""
    t0, t1 = -e[1] * side * top, e[0] * side * top
    t0 = lo[0] if lo[0] > t0 else t0
    t1 = lo[1] if lo[1] > t1 else t1
    return (hi[0] if hi[0] < t0 else t0), (hi[1] if hi[1] < t1 else t1)


def kinematics_floats(x, heading):
    """``Kinematics`` of x (4,) without its x: (p, Jp, v, Jv, vt, Jvt, f, g, pose), heading in rad."""
    px, py, vx, vy = x[0], x[1], x[2], x[3]
    return (px, py), _JP, (vx, vy), _JV, (vx, vy), _JV, (vx, vy, 0.0, 0.0), _JV, (px, py, heading)
