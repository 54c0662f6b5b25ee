"""Evasion: what the filter does when even the braking backup rows cannot be met.

When the QP had to relax a braking-backup row (level 1), braking at the bound
no longer provably stops before contact by the rows' own (margin, reaction)
reckoning. Then the manoeuvres of ``manoeuvres.py`` are rolled out from the
estimate against the sensed obstacles extrapolated at constant velocity, for
the time braking takes plus ``EXTRA_S``, and the first that stays clear is
applied instead of the QP's input: braking, else braking while turning away
from the nearest obstacle (or to the side chosen before), else to the other
side, else turning without braking (a swerve) to that side, then the other (the
manoeuvre applied last is tried first). A clearance of the filter's margin is
asked first, then half of it, then the oracle's resolution ``CLEAR``. If nothing
clears, a turn that was under way goes on (changing course
mid-swerve is worse); otherwise the QP's input (its best effort at braking)
stands. The side is kept once chosen, so the robot does not dither.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.barriers import ObstacleStates
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.manoeuvres import REST, manoeuvre_input, stays_clear
from c3bf_mj.obstacles import ConstantVelocity, Obstacle, ObstacleField
from c3bf_mj.oracle import CLEAR
from c3bf_mj.robots import RobotSpec

EXTRA_S = 1.0  # s of rollout after the time braking to rest takes


class Evasion:
    """``spec``/``model``: the robot; ``field``: the scene's obstacles (for their shapes);
    ``margin`` m; ``dt`` s the control period."""

    def __init__(self, spec: RobotSpec, model: ControlModel, field: ObstacleField, margin: float, dt: float):
        self.spec, self.model, self.field = spec, model, field
        self.margin, self.dt = float(margin), float(dt)
        self.limits = spec.speed_limits()
        self.side: str | None = None  # the turn chosen, once one was
        self.last: str | None = None  # the manoeuvre applied last (tried first)
        self.hopeless = False  # nothing cleared: no more rollouts until the backup holds again

    def reset(self) -> None:
        """The backup holds again: the next evasion starts afresh."""
        self.side = self.last = None
        self.hopeless = False

    def __call__(self, x_hat: np.ndarray, t: float, obs: ObstacleStates, sensed: np.ndarray) -> tuple[np.ndarray, str] | None:
        """The manoeuvre's input (m,) and name, or None when no manoeuvre stays clear."""
        picked = [o for o, s in zip(self.field.obstacles, sensed) if s]
        if not picked or self.hopeless:
            return self._keep_turning(x_hat)
        now = ObstacleField([
            Obstacle(o.name, o.shape, ConstantVelocity(tuple(c - cd * t), tuple(cd)), float(yaw))
            for o, c, cd, yaw in zip(picked, obs.c, obs.cd, obs.yaw)
        ])
        speed = float(np.linalg.norm(self.model.translational_velocity(x_hat)[0]))
        if speed < REST and not now.moving.any():
            return None  # at rest among still obstacles: braking has done all it can
        t_end = t + speed / self.model.braking_deceleration + EXTRA_S
        nearest = np.argmin(np.linalg.norm(obs.c - np.array(self.model.pose(x_hat)[:2]), axis=1) - obs.radius)
        side = self.side or self._away(x_hat, obs.c[nearest])
        turn = side.split("_")[1]  # left | right
        other = "right" if turn == "left" else "left"
        order = [self.last] if self.last else []
        order += [n for n in ("brake", f"brake_{turn}", f"brake_{other}", f"swerve_{turn}", f"swerve_{other}")
                  if n not in order]
        for clear in (self.margin, 0.5 * self.margin, CLEAR):
            for name in order:
                if stays_clear(self.spec, self.model, now, name, x_hat, t, t_end, self.dt, clear):
                    self.last = name
                    if name != "brake":
                        self.side = name
                    return manoeuvre_input(self.model, name, x_hat, self.dt), name
        self.hopeless = True
        return self._keep_turning(x_hat)

    def _keep_turning(self, x_hat):
        if self.side is not None:
            return manoeuvre_input(self.model, self.side, x_hat, self.dt), self.side
        return None

    def _away(self, x: np.ndarray, c: np.ndarray) -> str:
        """The turn away from an obstacle centred at c (2,): right if it lies to the left."""
        px, py, th = self.model.pose(x)
        lateral = -np.sin(th) * (c[0] - px) + np.cos(th) * (c[1] - py)
        return "brake_right" if lateral > 0 else "brake_left"
