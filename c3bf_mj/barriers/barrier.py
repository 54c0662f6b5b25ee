"""The row interface: every barrier turns (model, x, t) into affine QP rows.

A row encodes the CBF condition ``dh/dx (f + g u) + dh/dt + gamma h >= 0`` as
``lg @ u + lf + gamma * h >= 0`` with ``lf = dh/dx f + dh/dt`` and ``lg = dh/dx g``.
"""

from __future__ import annotations

import functools
from abc import ABC
from dataclasses import dataclass

import numpy as np

from c3bf_mj.dynamics import ControlModel, Kinematics
from c3bf_mj.sums import matmul, matvec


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

    @staticmethod
    def from_scalar(rows: "list[tuple]", m: int) -> "Rows":
        """Rows from float tuples ``(h, lf, lg (m,), gamma, inside, level)`` (the barriers'
        scalar paths); the float view ``scalar`` comes pre-filled."""
        if not rows:
            return Rows.empty(m)
        h, lf, lg, gamma, inside, level = zip(*rows)
        out = Rows(np.array(h), np.array(lf), np.array(lg, dtype=float).reshape(len(rows), m), np.array(gamma),
                   np.array(inside, dtype=bool), np.array(level, dtype=np.int8))
        offset = [a + c * b for a, b, c in zip(lf, h, gamma)]  # = lf + gamma * h, as ``offset``
        out.__dict__["offset"] = np.array(offset)
        out.__dict__["scalar"] = (lg, offset)
        return out

    @functools.cached_property
    def scalar(self) -> tuple[tuple, list]:
        """(lg rows as float tuples (k of m), offsets as floats (k,)): what the filter's
        scalar checks read."""
        return tuple(map(tuple, self.lg.tolist())), self.offset.tolist()

    @functools.cached_property
    def offset(self) -> np.ndarray:
        """b in ``lg @ u + b >= 0``, (k,)."""
        return self.lf + self.gamma * self.h

    def slack_at(self, u: np.ndarray) -> np.ndarray:
        """Row residuals ``lg @ u + b`` at input u; >= 0 where a row holds, (k,)."""
        return matvec(self.lg, u) + self.offset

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

    @functools.cached_property
    def scalar(self) -> tuple[list, list, list, list]:
        """(c, cd, cdd, radius) as float lists, for the barriers' scalar paths."""
        return (list(map(tuple, self.c.tolist())), list(map(tuple, self.cd.tolist())),
                list(map(tuple, self.cdd.tolist())), self.radius.tolist())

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

    def scalar_terms(self, model: ControlModel, kin: Kinematics, obstacles: ObstacleStates,
                     index=None) -> list[tuple] | None:
        """The scalar path: ``(h, lf, lg (m,), inside)`` in floats for the obstacles
        ``index`` (default all) at ``kin = model.kinematics(x)``, the same numbers as
        ``value_and_gradient`` + ``rows_from`` (to rounding); None where a barrier has none."""
        return None

    def scalar_rows(self, model: ControlModel, kin: Kinematics, obstacles: ObstacleStates, terms: list[tuple],
                    index) -> list[tuple]:
        """Row tuples ``(h, lf, lg, gamma, inside, level)`` (see ``Rows.from_scalar``) of the
        obstacles ``index`` from their ``scalar_terms`` (``terms[j]`` of obstacle ``index[j]``)."""
        g, lv = self.gamma, self.level
        return [(h, lf, lg, g, inside, lv) for h, lf, lg, inside in terms]

    def cone_radius(self, obstacles: ObstacleStates) -> np.ndarray | None:
        """The radius (k,) m of each obstacle's collision cone as this barrier uses it (what the
        drawings show); None for a barrier without a cone."""
        return None

    def value_and_gradient(
        self, model: ControlModel, x: np.ndarray, t: float, obstacles: ObstacleStates
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """h (k,), dh/dx (k, n), dh/dt (k,) and inside (k,) bool: what rows are built from."""
        raise NotImplementedError

    @staticmethod
    def rows_from_gradient(model, x, h, dh_dx, dh_dt, gamma, inside, level: int = 0) -> Rows:
        """Rows from h (k,), dh/dx (k, n), dh/dt (k,); gamma a float or (k,)."""
        lf = matvec(dh_dx, model.f(x)) + dh_dt
        lg = matmul(dh_dx, model.g(x))
        gamma = np.broadcast_to(np.asarray(gamma, dtype=float), h.shape).copy()
        return Rows(h, lf, lg, gamma, inside, np.full(h.shape, level, dtype=np.int8))
