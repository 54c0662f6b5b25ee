"""The control-model interface shared by the three vehicle models."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class ControlModel(ABC):
    """A control-affine model ``x' = f(x) + g(x) u`` with box input bounds.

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

    def __init__(self, u_min: np.ndarray, u_max: np.ndarray):
        self.u_min = np.asarray(u_min, dtype=float)
        self.u_max = np.asarray(u_max, dtype=float)
        if self.u_min.shape != (self.m,) or np.any(self.u_min >= self.u_max):
            raise ValueError(f"input bounds must be (m,) with u_min < u_max, got {u_min}, {u_max}")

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

    def translational_velocity(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Velocity of the body frame's origin from the state alone, v (2,) m/s, and dv/dx (2, n)."""
        return self.reference_velocity(x)

    @property
    def braking_deceleration(self) -> float:
        """Deceleration (m/s^2) the input bounds give along any direction of travel."""
        return float(min(-self.u_min[0], self.u_max[0]))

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

    def turn_input(self, x: np.ndarray, dt: float, side: float) -> np.ndarray:
        """Braking while turning at the bound to the left (side = +1) or right (-1), (m,)."""
        u = self.brake_input(x, dt)
        u[1] = self.u_max[1] if side > 0 else self.u_min[1]
        return u

    def pose(self, x: np.ndarray) -> tuple[float, float, float]:
        """(x, y, theta) of the body frame; theta is 0 for models without heading."""
        th = float(x[self.theta_index]) if self.theta_index is not None else 0.0
        return float(x[0]), float(x[1]), th

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.f(x) + self.g(x) @ u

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

    def clip(self, u: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(u, self.u_min), self.u_max)


def wrap_angle(a: float) -> float:
    """Wrap an angle (rad) to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi
