"""Small-slip kinematic bicycle (`eqn:bicyclemodel with small beta`)."""

from __future__ import annotations

import math

import numpy as np

from c3bf_mj.dynamics.base import ControlModel, Kinematics

_JP = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0))


class Bicycle(ControlModel):
    """State (x, y, theta, v) of the centre of mass, input (a, beta).

    ``l_f``, ``l_r`` (m) are the distances of the front and rear axles from the
    centre of mass. The slip angle beta (rad) relates to the steering angle delta
    by ``beta = atan(l_r / (l_f + l_r) * tan(delta))`` (`eq:SlipSteeringConv`).
    """

    state_names = ("x", "y", "theta", "v")
    input_names = ("a", "beta")
    theta_index = 2
    slip_input = True

    def __init__(self, l_f: float, l_r: float, u_min, u_max):
        super().__init__(u_min, u_max)
        if not (l_f > 0.0 and l_r > 0.0):
            raise ValueError(f"axle distances must be > 0 m, got l_f={l_f}, l_r={l_r}")
        self.l_f, self.l_r = float(l_f), float(l_r)

    @property
    def wheelbase(self) -> float:
        return self.l_f + self.l_r

    def beta_from_delta(self, delta):
        """Slip angle (rad) of the centre of mass for a steering angle delta (rad)."""
        return np.arctan(self.l_r / self.wheelbase * np.tan(delta))

    def delta_from_beta(self, beta):
        """Steering angle (rad) that gives slip angle beta (rad)."""
        return np.arctan(self.wheelbase / self.l_r * np.tan(beta))

    def f(self, x):
        th, v = x[2], x[3]
        return np.array([v * np.cos(th), v * np.sin(th), 0.0, 0.0])

    def g(self, x):
        th, v = x[2], x[3]
        return np.array(
            [[0.0, -v * np.sin(th)], [0.0, v * np.cos(th)], [0.0, v / self.l_r], [1.0, 0.0]]
        )

    def reference_point(self, x):
        J = np.zeros((2, 4))
        J[0, 0] = J[1, 1] = 1.0
        return np.array([x[0], x[1]]), J

    def reference_velocity(self, x):
        th, v = x[2], x[3]
        c, s = np.cos(th), np.sin(th)
        # `eq:velocityvectorbicycle`: the velocity along the body axis, not the CoM velocity
        J = np.array([[0.0, 0.0, -v * s, c], [0.0, 0.0, v * c, s]])
        return np.array([v * c, v * s]), J

    def reference_points(self, X):
        return np.array(np.asarray(X, dtype=float).reshape(-1, 4)[:, :2])

    def xdot_scalar(self, x, u):
        th, v, beta = x[2], x[3], u[1]
        c, s = math.cos(th), math.sin(th)
        return (v * c + -v * s * beta, v * s + v * c * beta, 0.0 + v / self.l_r * beta, 0.0 + u[0])

    def step_scalar(self, x, u, dt):
        """``ControlModel.step_scalar``, operation for operation (``step_floats``)."""
        return step_floats(x, u, dt, self.l_r)

    def brake_input_scalar(self, x, dt):
        return brake_floats(x, dt, self._lo, self._hi)

    def kinematics(self, x):
        xs = tuple(x.tolist()) if isinstance(x, np.ndarray) else tuple(x)
        return Kinematics(xs, *kinematics_floats(xs, self.l_r))

    def velocity_p(self, x, v_des, k1, k2):
        """``(a, beta) = (k1 (v_des - v), 0)``."""
        return np.array([k1 * (v_des - x[3]), 0.0])

    def speed(self, x):
        return float(x[3])

    def reference_points(self, X):
        return X[:, :2].copy()

    def reference_velocities(self, X):
        return np.c_[X[:, 3] * np.cos(X[:, 2]), X[:, 3] * np.sin(X[:, 2])]

    def speeds(self, X):
        return X[:, 3].copy()

    def brake_input(self, x, dt):
        return self.clip(np.array([-x[3] / dt, 0.0]))


# -- the model in plain floats: x, u float sequences, only ``math``, so ``manoeuvre_kernel`` compiles
# these same functions
def step_floats(x, u, dt, l_r):
    """One RK4 step (dt s) of u from x (4,) -> (4,): ``ControlModel.step_scalar`` with ``xdot_scalar``
    inlined, operation for operation (the same numbers)."""
    px, py, th, v = x[0], x[1], x[2], x[3]
    a, beta = u[0], u[1]
    h = 0.5 * dt
    c, s = math.cos(th), math.sin(th)
    k10, k11, k12, k13 = v * c + -v * s * beta, v * s + v * c * beta, 0.0 + v / l_r * beta, 0.0 + a
    th2, v2 = th + h * k12, v + h * k13
    c, s = math.cos(th2), math.sin(th2)
    k20, k21, k22, k23 = v2 * c + -v2 * s * beta, v2 * s + v2 * c * beta, 0.0 + v2 / l_r * beta, 0.0 + a
    th3, v3 = th + h * k22, v + h * k23
    c, s = math.cos(th3), math.sin(th3)
    k30, k31, k32, k33 = v3 * c + -v3 * s * beta, v3 * s + v3 * c * beta, 0.0 + v3 / l_r * beta, 0.0 + a
    th4, v4 = th + dt * k32, v + dt * k33
    c, s = math.cos(th4), math.sin(th4)
    k40, k41, k42, k43 = v4 * c + -v4 * s * beta, v4 * s + v4 * c * beta, 0.0 + v4 / l_r * beta, 0.0 + a
    w = dt / 6.0
    th_next = th + w * (k12 + 2.0 * k22 + 2.0 * k32 + k42)
    return (px + w * (k10 + 2.0 * k20 + 2.0 * k30 + k40),
            py + w * (k11 + 2.0 * k21 + 2.0 * k31 + k41),
            (th_next + math.pi) % (2.0 * math.pi) - math.pi,  # wrap_angle
            v + w * (k13 + 2.0 * k23 + 2.0 * k33 + k43))


def brake_floats(x, dt, lo, hi):
    """``Bicycle.brake_input`` in floats: clip((-v / dt, 0)) to the bounds lo, hi (2,)."""
    t0, t1 = -x[3] / dt, 0.0
    t0 = lo[0] if lo[0] > t0 else t0
    t1 = lo[1] if lo[1] > t1 else t1
    return (hi[0] if hi[0] < t0 else t0), (hi[1] if hi[1] < t1 else t1)


def kinematics_floats(x, l_r):
    """``Kinematics`` of x (4,) without its x: (p, Jp, v, Jv, vt, Jvt, f, g, pose), l_r in m."""
    px, py, th, v = x[0], x[1], x[2], x[3]
    c, s = math.cos(th), math.sin(th)
    vel, J = (v * c, v * s), ((0.0, 0.0, -v * s, c), (0.0, 0.0, v * c, s))
    return ((px, py), _JP, vel, J, vel, J, (v * c, v * s, 0.0, 0.0), ((0.0, 0.0, 0.0, 1.0), (-v * s, v * c, v / l_r, 0.0)),
            (px, py, th))
