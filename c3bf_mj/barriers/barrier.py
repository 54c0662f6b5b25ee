"""The row interface: every barrier turns (model, x, t) into affine QP rows.

A row encodes the CBF condition ``dh/dx (f + g u) + dh/dt + gamma h >= 0`` as
``lg @ u + lf + gamma * h >= 0`` with ``lf = dh/dx f + dh/dt`` and ``lg = dh/dx g``.
"""

from __future__ import annotations

import functools
from abc import ABC
from dataclasses import dataclass

import numpy as np

from c3bf_mj.dynamics import ControlModel


@dataclass(frozen=True)
class Rows:
    """k barrier rows for an m-input model.

    h (k,) barrier values; lf (k,) ``dh/dx f + dh/dt``; lg (k, m) ``dh/dx g``;
    gamma (k,) class-K gains (1/s); inside (k,) True where the barrier's
    geometry is violated (the state is inside the obstacle's circle); level
    (k,) int, the order in which rows are relaxed when rows and bounds
    conflict: level 0 first (the collision cones), a higher level only if its
    rows conflict with those above it (1: braking backup, 2: speed limits when
    the backup is on).
    """

    h: np.ndarray
    lf: np.ndarray
    lg: np.ndarray
    gamma: np.ndarray
    inside: np.ndarray
    level: np.ndarray | None = None

    def __post_init__(self):
        if self.level is None:
            object.__setattr__(self, "level", np.zeros(self.h.shape[0], dtype=np.int8))

    @property
    def count(self) -> int:
        return self.h.shape[0]

    @functools.cached_property
    def offset(self) -> np.ndarray:
        """b in ``lg @ u + b >= 0``, (k,)."""
        return self.lf + self.gamma * self.h

    def slack_at(self, u: np.ndarray) -> np.ndarray:
        """Row residuals ``lg @ u + b`` at input u; >= 0 where a row holds, (k,)."""
        return self.lg @ u + self.offset

    @staticmethod
    def empty(m: int) -> "Rows":
        z = np.zeros(0)
        return Rows(z, z, np.zeros((0, m)), z, np.zeros(0, dtype=bool))

    @staticmethod
    def stack(parts: "list[Rows]", m: int) -> "Rows":
        parts = [p for p in parts if p.count]
        if not parts:
            return Rows.empty(m)
        return Rows(
            np.concatenate([p.h for p in parts]),
            np.concatenate([p.lf for p in parts]),
            np.vstack([p.lg for p in parts]),
            np.concatenate([p.gamma for p in parts]),
            np.concatenate([p.inside for p in parts]),
            np.concatenate([p.level for p in parts]),
        )

    def select(self, mask: np.ndarray) -> "Rows":
        """The rows where mask (k,) bool is True."""
        return Rows(self.h[mask], self.lf[mask], self.lg[mask], self.gamma[mask], self.inside[mask], self.level[mask])

    def at_level(self, level: int) -> "Rows":
        return Rows(self.h, self.lf, self.lg, self.gamma, self.inside, np.full(self.count, level, dtype=np.int8))


@dataclass(frozen=True)
class ObstacleStates:
    """Obstacles at one instant, k of them: centre c (k, 2) m, velocity cd (k, 2)
    m/s, acceleration cdd (k, 2) m/s^2, bounding-circle radius (k,) m, and the
    shape: semi-axes (k, 2) m (equal for a circle) and yaw (k,) rad of the first axis."""

    c: np.ndarray
    cd: np.ndarray
    cdd: np.ndarray
    radius: np.ndarray
    axes: np.ndarray | None = None
    yaw: np.ndarray | None = None

    @property
    def count(self) -> int:
        return self.c.shape[0]

    def subset(self, mask: np.ndarray) -> "ObstacleStates":
        """The obstacles where mask (k,) bool is True."""
        pick = lambda a: None if a is None else a[mask]  # noqa: E731
        return ObstacleStates(self.c[mask], self.cd[mask], self.cdd[mask], self.radius[mask], pick(self.axes), pick(self.yaw))


class Barrier(ABC):
    """Maps a state to QP rows; holds its own parameters (gains ``gamma``, radii).

    An obstacle barrier implements ``value_and_gradient``; ``rows`` builds the rows
    from it. A barrier of the state alone (speed limits) overrides ``rows``.
    """

    gamma: float
    #: relaxation level of this barrier's rows (see ``Rows``)
    level: int = 0

    def rows(self, model: ControlModel, x: np.ndarray, t: float, obstacles: ObstacleStates) -> Rows:
        """Rows at state x (n,) and time t (s), one per obstacle."""
        if obstacles is None or obstacles.count == 0:
            return Rows.empty(model.m)
        return self.rows_from(model, x, obstacles, *self.value_and_gradient(model, x, t, obstacles))

    def rows_from(self, model, x, obstacles: ObstacleStates, h, dh_dx, dh_dt, inside) -> Rows:
        """The rows from an already computed ``value_and_gradient`` of these obstacles."""
        return self.rows_from_gradient(model, x, h, dh_dx, dh_dt, self.gamma, inside, self.level)

    def value_and_gradient(
        self, model: ControlModel, x: np.ndarray, t: float, obstacles: ObstacleStates
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """h (k,), dh/dx (k, n), dh/dt (k,) and inside (k,) bool: what rows are built from."""
        raise NotImplementedError

    @staticmethod
    def rows_from_gradient(model, x, h, dh_dx, dh_dt, gamma, inside, level: int = 0) -> Rows:
        """Rows from h (k,), dh/dx (k, n), dh/dt (k,); gamma a float or (k,)."""
        lf = dh_dx @ model.f(x) + dh_dt
        lg = dh_dx @ model.g(x)
        gamma = np.broadcast_to(np.asarray(gamma, dtype=float), h.shape).copy()
        return Rows(h, lf, lg, gamma, inside, np.full(h.shape, level, dtype=np.int8))
