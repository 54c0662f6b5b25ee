"""Acceleration-controlled unicycle (`eqn:Acceleration controlled Unicycle model`)."""

from __future__ import annotations

import math

import numpy as np

from c3bf_mj.dynamics.base import ControlModel, Kinematics

_G = ((0.0, 0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 0.0, 1.0))


class Unicycle(ControlModel):
    """State (x, y, theta, v, omega), input (a, alpha).

    The cone's apex is the point at distance ``l`` (m) ahead of the axle centre
    (`eq:positionvectorunicycle`); ``l > 0`` keeps steering in ``Lg h``.
    """

    state_names = ("x", "y", "theta", "v", "omega")
    input_names = ("a", "alpha")
    theta_index = 2
    yaw_rate_index = 4

    def __init__(self, l: float, u_min, u_max, coupled: bool = False):
        super().__init__(u_min, u_max, coupled)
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

    def kinematics(self, x):
        xs = tuple(x.tolist()) if isinstance(x, np.ndarray) else tuple(x)
        return Kinematics(xs, *kinematics_floats(xs, self.l))

    def reference_points(self, X):
        X = np.asarray(X, dtype=float).reshape(-1, 5)
        return np.stack([X[:, 0] + self.l * np.cos(X[:, 2]), X[:, 1] + self.l * np.sin(X[:, 2])], axis=1)

    def xdot_scalar(self, x, u):
        th, v, w = x[2], x[3], x[4]
        return (v * math.cos(th), v * math.sin(th), w, u[0], u[1])

    def step_scalar(self, x, u, dt):
        """``ControlModel.step_scalar`` with ``xdot_scalar`` inlined (the same operations, the same numbers)."""
        return step_floats(x, u, dt)

    def reference_velocities(self, X):
        th, v, w = X[:, 2], X[:, 3], X[:, 4]
        c, s = np.cos(th), np.sin(th)
        return np.c_[v * c - self.l * w * s, v * s + self.l * w * c]

    def origin_point(self, x):
        """The drive axle's centre (x, y) and its velocity (v cos theta, v sin theta)."""
        th, v = x[2], x[3]
        c, s = np.cos(th), np.sin(th)
        Jp = np.zeros((2, 5))
        Jp[0, 0] = Jp[1, 1] = 1.0
        Jq = np.array([[0.0, 0.0, -v * s, c, 0.0], [0.0, 0.0, v * c, s, 0.0]])
        return np.array([x[0], x[1]]), Jp, np.array([v * c, v * s]), Jq

    def velocity_p(self, x, v_des, k1, k2):
        """``(a, alpha) = (k1 (v_des - v), -k2 omega)``."""
        return np.array([k1 * (v_des - x[3]), -k2 * x[4]])

    def translational_velocity(self, x):
        th, v = x[2], x[3]
        c, s = np.cos(th), np.sin(th)
        return np.array([v * c, v * s]), np.array([[0.0, 0.0, -v * s, c, 0.0], [0.0, 0.0, v * c, s, 0.0]])

    @property
    def yaw_braking(self):
        return self.traction_share * float(min(-self.u_min[1], self.u_max[1]))

    def speed(self, x):
        return float(x[3])

    def speeds(self, X):
        return X[:, 3].copy()

    def brake_input(self, x, dt):
        """Stop v and omega at the bounds; coupled: each gets at least half the traction
        budget (what the backup's stopping distances assume), the other what it leaves."""
        target = np.array([-x[3] / dt, -x[4] / dt])
        if not self.coupled:
            return self.clip(target)
        need = np.minimum(np.abs(target) / self.u_max, 1.0)  # fraction of each bound needed
        share = np.minimum(need, 0.5)
        share = np.minimum(need, share + (1.0 - share.sum()) * (need > share))
        return np.sign(target) * share * self.u_max

    def brake_input_scalar(self, x, dt):
        """``brake_input`` in floats, operation for operation."""
        return brake_floats(x, dt, self._lo, self._hi, self.coupled)


# -- the model in plain floats: x, u float sequences (tuples, lists or arrays), only ``math``, so
# ``manoeuvre_kernel`` compiles these same functions
def step_floats(x, u, dt):
    """One RK4 step (dt s) of u from x (5,) -> (5,) in floats: ``Unicycle.step``'s numbers."""
    px, py, th, v, w = x[0], x[1], x[2], x[3], x[4]
    a, al = u[0], u[1]
    h, cos, sin = 0.5 * dt, math.cos, math.sin
    v2, w2 = v + h * a, w + h * al  # = the states of x + h k1 and x + h k2
    th2 = th + h * w
    th3 = th + h * w2
    v4, w4 = v + dt * a, w + dt * al
    th4 = th + dt * w2
    c = dt / 6.0
    th_next = th + c * (w + 2.0 * w2 + 2.0 * w2 + w4)
    return (px + c * (v * cos(th) + 2.0 * (v2 * cos(th2)) + 2.0 * (v2 * cos(th3)) + v4 * cos(th4)),
            py + c * (v * sin(th) + 2.0 * (v2 * sin(th2)) + 2.0 * (v2 * sin(th3)) + v4 * sin(th4)),
            (th_next + math.pi) % (2.0 * math.pi) - math.pi,  # wrap_angle
            v + c * (a + 2.0 * a + 2.0 * a + a),
            w + c * (al + 2.0 * al + 2.0 * al + al))


def brake_floats(x, dt, lo, hi, coupled):
    """``Unicycle.brake_input`` in floats -> (a, alpha); lo, hi the input bounds (2,)."""
    t0, t1 = -x[3] / dt, -x[4] / dt
    lo0, lo1, hi0, hi1 = lo[0], lo[1], hi[0], hi[1]
    if not coupled:  # min(max(t, lo), hi), spelt out (this runs per rollout step)
        t0 = lo0 if lo0 > t0 else t0
        t1 = lo1 if lo1 > t1 else t1
        return (hi0 if hi0 < t0 else t0), (hi1 if hi1 < t1 else t1)
    n0, n1 = abs(t0) / hi0, abs(t1) / hi1
    n0, n1 = (1.0 if 1.0 < n0 else n0), (1.0 if 1.0 < n1 else n1)
    s0, s1 = (0.5 if 0.5 < n0 else n0), (0.5 if 0.5 < n1 else n1)
    rest = 1.0 - (s0 + s1)
    if n0 > s0:  # min(n, s + rest)
        s0 = s0 + rest * 1.0
        s0 = s0 if s0 < n0 else n0
    if n1 > s1:
        s1 = s1 + rest * 1.0
        s1 = s1 if s1 < n1 else n1
    sign0 = 1.0 if t0 > 0.0 else -1.0 if t0 < 0.0 else 0.0  # np.sign
    sign1 = 1.0 if t1 > 0.0 else -1.0 if t1 < 0.0 else 0.0
    return sign0 * s0 * hi0, sign1 * s1 * hi1


def kinematics_floats(x, l):
    """``Kinematics`` of x (5,) without its x: (p, Jp, v, Jv, vt, Jvt, f, g, pose), l the apex offset (m)."""
    px, py, th, v, w = x[0], x[1], x[2], x[3], x[4]
    c, s = math.cos(th), math.sin(th)
    vc, vs = v * c, v * s
    return (
        (px + l * c, py + l * s),
        ((1.0, 0.0, -l * s, 0.0, 0.0), (0.0, 1.0, l * c, 0.0, 0.0)),
        (vc - l * w * s, vs + l * w * c),
        ((0.0, 0.0, -v * s - l * w * c, c, -l * s), (0.0, 0.0, vc - l * w * s, s, l * c)),
        (vc, vs),
        ((0.0, 0.0, -v * s, c, 0.0), (0.0, 0.0, vc, s, 0.0)),
        (vc, vs, w, 0.0, 0.0),
        _G,
        (px, py, th),
    )
