"""The control-model interface shared by the three vehicle models."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from c3bf_mj.sums import matvec


class Kinematics(NamedTuple):
    """One state's terms in plain floats, for the barriers' scalar paths (numpy costs
    more than the arithmetic on 2- to 5-element arrays). Tuples of floats:

    p (2,) m and Jp (2 rows of n) the reference point and dp/dx; v (2,) m/s and Jv the
    reference velocity and dv/dx; vt, Jvt the translational velocity and its Jacobian;
    f (n,) the drift; g (m columns of n) the input matrix by column; pose (x, y, theta);
    x (n,) the state.
    """

    x: tuple
    p: tuple
    Jp: tuple
    v: tuple
    Jv: tuple
    vt: tuple
    Jvt: tuple
    f: tuple
    g: tuple
    pose: tuple


class ControlModel(ABC):
    """A control-affine model ``x' = f(x) + g(x) u`` with box input bounds.

    ``coupled`` (two inputs, symmetric bounds): the inputs share one traction
    budget, ``|u_0|/u_max_0 + |u_1|/u_max_1 <= 1`` (the diamond inside the box).
    A skid-steer's two wheel sides must both brake and differ to brake and turn
    at once; on the MuJoCo UGV full braking with full yaw acceleration gives
    0.2 m/s and 0.4 rad/s less than commanded after 0.75 s, while each alone
    (and any input on the diamond) is tracked (models/diff_drive_4x4/README.md).

    Subclasses fix the state layout (``state_names``), the inputs
    (``input_names``) and the point the collision cone is drawn from
    (``reference_point``). Shapes: x is (n,), u is (m,).
    """

    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    #: index of the heading angle in x, or None (wrapped to [-pi, pi) by ``step``)
    theta_index: int | None = None
    #: index of the yaw rate in x when it is a state (the unicycle), else None
    yaw_rate_index: int | None = None
    #: the second input is a kinematic bicycle's slip angle beta (rad): the steering angle at
    #: the front axle, ``l_f`` ahead, is ``delta_from_beta(beta)`` (the bicycle)
    slip_input: bool = False

    def __init__(self, u_min: np.ndarray, u_max: np.ndarray, coupled: bool = False):
        self.u_min = np.asarray(u_min, dtype=float)
        self.u_max = np.asarray(u_max, dtype=float)
        if self.u_min.shape != (self.m,) or np.any(self.u_min >= self.u_max):
            raise ValueError(f"input bounds must be (m,) with u_min < u_max, got {u_min}, {u_max}")
        if coupled and (self.m != 2 or not np.allclose(self.u_min, -self.u_max)):
            raise ValueError(f"coupled inputs need two inputs with symmetric bounds, got {u_min}, {u_max}")
        self.coupled = bool(coupled)
        self._lo, self._hi = tuple(self.u_min.tolist()), tuple(self.u_max.tolist())  # the bounds in floats

    @property
    def traction_share(self) -> float:
        """Fraction of each input's bound a manoeuvre that uses both may count on: 1/2 when
        coupled (half the budget each), else 1."""
        return 0.5 if self.coupled else 1.0

    def input_rows(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The coupled-input diamond as rows ``lg @ u + b >= 0``: lg (4, 2), b (4,); None for a box."""
        if not self.coupled:
            return None
        signs = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])
        return -signs / self.u_max[None, :], np.ones(4)

    @property
    def n(self) -> int:
        return len(self.state_names)

    @property
    def m(self) -> int:
        return len(self.input_names)

    @abstractmethod
    def f(self, x: np.ndarray) -> np.ndarray:
        """Drift, (n,)."""

    @abstractmethod
    def g(self, x: np.ndarray) -> np.ndarray:
        """Input matrix, (n, m)."""

    @abstractmethod
    def reference_point(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position of the cone's apex p (2,) m and its Jacobian dp/dx (2, n)."""

    @abstractmethod
    def reference_velocity(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Velocity the cone constrains, v (2,) m/s, and its Jacobian dv/dx (2, n)."""

    def origin_point(self, x: np.ndarray):
        """The body frame's origin (the unicycle's drive axle; for the other models the reference
        point): p (2,) m, dp/dx (2, n), its velocity with zero input q = dp/dx f(x) (2,) m/s and
        dq/dx (2, n)."""
        p, Jp = self.reference_point(x)
        q, Jq = self.reference_velocity(x)  # == dp/dx f(x) when the point is the reference point (tested)
        return p, Jp, q, Jq

    def velocity_p(self, x: np.ndarray, v_des: float, k1: float, k2: float) -> np.ndarray:
        """The paper's velocity P-law u (m,) (`eqn: Reference controls`): track the forward speed
        v_des (m/s) with gain k1 (1/s), damp the turn with k2 (1/s) where it is a state."""
        raise TypeError(f"VelocityP has no law for {type(self).__name__}")

    def kinematics(self, x: np.ndarray) -> Kinematics:
        """The terms the barriers need at x (n,), as floats (same values as the array methods)."""
        p, Jp = self.reference_point(x)
        v, Jv = self.reference_velocity(x)
        vt, Jvt = self.translational_velocity(x)
        rows = lambda a: tuple(map(tuple, a.tolist()))  # noqa: E731
        return Kinematics(tuple(np.asarray(x, dtype=float).tolist()), tuple(p.tolist()), rows(Jp), tuple(v.tolist()), rows(Jv), tuple(vt.tolist()), rows(Jvt),
                          tuple(self.f(x).tolist()), rows(self.g(x).T), self.pose(x))

    def translational_velocity(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Velocity of the body frame's origin from the state alone, v (2,) m/s, and dv/dx (2, n)."""
        return self.reference_velocity(x)

    @property
    def braking_deceleration(self) -> float:
        """Deceleration (m/s^2) the input bounds give along any direction of travel (half
        the bound with coupled inputs: the other half stops the turn)."""
        return self.traction_share * float(min(-self.u_min[0], self.u_max[0]))

    @property
    def yaw_braking(self) -> float:
        """Yaw deceleration (rad/s^2) the bounds give, for models whose yaw rate is a state."""
        raise NotImplementedError(f"{type(self).__name__} has no yaw-rate state")

    @abstractmethod
    def speed(self, x: np.ndarray) -> float:
        """Signed forward speed (m/s) used for behaviour classification and limits."""

    @abstractmethod
    def brake_input(self, x: np.ndarray, dt: float) -> np.ndarray:
        """The input that slows the vehicle fastest within the bounds, (m,)."""

    def swerve_input(self, x: np.ndarray, dt: float, side: float) -> np.ndarray:
        """Turning at the bound to the left (side = +1) or right (-1) without braking, (m,)."""
        u = np.zeros(self.m)
        u[1] = self.u_max[1] if side > 0 else self.u_min[1]
        return u

    def turn_input(self, x: np.ndarray, dt: float, side: float) -> np.ndarray:
        """Braking while turning at the bound to the left (side = +1) or right (-1), (m,);
        with coupled inputs half the budget brakes and the rest turns."""
        u = self.brake_input(x, dt)
        if self.coupled:
            u[0] = np.clip(u[0], -0.5 * self.u_max[0], 0.5 * self.u_max[0])
            u[1] = side * self.u_max[1] * (1.0 - abs(u[0]) / self.u_max[0])
            return u
        u[1] = self.u_max[1] if side > 0 else self.u_min[1]
        return u

    # -- the manoeuvre inputs on float tuples (the same numbers; ``manoeuvres.rollout`` calls them per step)
    def brake_input_scalar(self, x: tuple, dt: float) -> tuple:
        """``brake_input`` on a float tuple (n,) -> (m,)."""
        return tuple(self.brake_input(np.array(x), dt).tolist())

    def swerve_input_scalar(self, x: tuple, dt: float, side: float) -> tuple:
        """``swerve_input`` on a float tuple (n,) -> (m,)."""
        if type(self).swerve_input is not ControlModel.swerve_input:
            return tuple(self.swerve_input(np.array(x), dt, side).tolist())
        return swerve_floats(side, self._lo, self._hi) + (0.0,) * (self.m - 2)

    def turn_input_scalar(self, x: tuple, dt: float, side: float) -> tuple:
        """``turn_input`` on a float tuple (n,) -> (m,), operation for operation."""
        if type(self).turn_input is not ControlModel.turn_input:
            return tuple(self.turn_input(np.array(x), dt, side).tolist())
        u = self.brake_input_scalar(x, dt)
        return turn_floats(u, side, self._lo, self._hi, self.coupled) + tuple(u[2:])

    def pose(self, x: np.ndarray) -> tuple[float, float, float]:
        """(x, y, theta) of the body frame; theta is 0 for models without heading."""
        th = float(x[self.theta_index]) if self.theta_index is not None else 0.0
        return float(x[0]), float(x[1]), th

    # -- batches: N states X (N, n) at once, for drawings (subclasses vectorise them) --------
    def reference_points(self, X: np.ndarray) -> np.ndarray:
        """The cone's apex (N, 2) m for states X (N, n)."""
        return np.array([self.reference_point(x)[0] for x in X]).reshape(-1, 2)

    def reference_velocities(self, X: np.ndarray) -> np.ndarray:
        """v_ref (N, 2) m/s the cone constrains, for states X (N, n)."""
        return np.array([self.reference_velocity(x)[0] for x in X]).reshape(-1, 2)

    def speeds(self, X: np.ndarray) -> np.ndarray:
        """Signed forward speeds (N,) m/s."""
        return np.array([self.speed(x) for x in X], dtype=float)

    def poses(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, theta) arrays (N,) of the body frame, as ``pose`` per row."""
        if self.theta_index is not None:
            th = X[:, self.theta_index]
        else:
            th = np.full(len(X), float(self.pose(X[0])[2]) if len(X) else 0.0)
        return X[:, 0], X[:, 1], th

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.f(x) + matvec(self.g(x), u)

    def step(self, x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One RK4 step of length dt (s) with u held constant; heading wrapped."""
        k1 = self.xdot(x, u)
        k2 = self.xdot(x + 0.5 * dt * k1, u)
        k3 = self.xdot(x + 0.5 * dt * k2, u)
        k4 = self.xdot(x + dt * k3, u)
        x_next = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if self.theta_index is not None:
            x_next[self.theta_index] = wrap_angle(x_next[self.theta_index])
        return x_next

    def reference_points(self, X: np.ndarray) -> np.ndarray:
        """``reference_point`` of every state of X (T, n), (T, 2) m."""
        return np.array([self.reference_point(x)[0] for x in X]).reshape(-1, 2)

    def xdot_scalar(self, x: tuple, u: tuple) -> tuple:
        """``xdot`` on float sequences (tuples or lists) (n,), (m,) -> (n,)."""
        return tuple(self.xdot(np.array(x), np.array(u)).tolist())

    def step_scalar(self, x: tuple, u: tuple, dt: float) -> tuple:
        """``step`` on float tuples, operation for operation (the same numbers, far cheaper)."""
        f, h = self.xdot_scalar, 0.5 * dt
        k1 = f(x, u)
        k2 = f([a + h * b for a, b in zip(x, k1)], u)
        k3 = f([a + h * b for a, b in zip(x, k2)], u)
        k4 = f([a + dt * b for a, b in zip(x, k3)], u)
        w = dt / 6.0
        out = [a + w * (p + 2.0 * q + 2.0 * r + s) for a, p, q, r, s in zip(x, k1, k2, k3, k4)]
        if self.theta_index is not None:
            out[self.theta_index] = wrap_angle(out[self.theta_index])
        return tuple(out)

    def clip(self, u: np.ndarray) -> np.ndarray:
        """u (m,) saturated to the bounds: the box, then (coupled) scaled onto the diamond."""
        u = np.minimum(np.maximum(u, self.u_min), self.u_max)
        if self.coupled:
            used = float(np.sum(np.abs(u) / self.u_max))
            if used > 1.0:
                u = u / used
        return u


def wrap_angle(a: float) -> float:
    """Wrap an angle (rad) to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


# -- the shared manoeuvre inputs in plain floats (``manoeuvre_kernel`` compiles these same functions)
def swerve_floats(side, lo, hi):
    """``ControlModel.swerve_input`` of two inputs in floats: (0, the second input's bound on ``side``)."""
    return 0.0, (hi[1] if side > 0 else lo[1])


def turn_floats(u, side, lo, hi, coupled):
    """``ControlModel.turn_input`` of two inputs in floats from the braking input u (2,)."""
    if coupled:
        u0 = u[0]
        u0 = -0.5 * hi[0] if -0.5 * hi[0] > u0 else u0  # min(max(u0, -hi0 / 2), hi0 / 2)
        u0 = 0.5 * hi[0] if 0.5 * hi[0] < u0 else u0
        return u0, side * hi[1] * (1.0 - abs(u0) / hi[0])
    return u[0], (hi[1] if side > 0 else lo[1])
