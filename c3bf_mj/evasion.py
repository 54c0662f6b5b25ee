"""Evasion: what the filter does when even the braking backup rows cannot be met.

When the QP had to relax a braking-backup row (level 1), braking at the bound
no longer provably stops before contact by the rows' own (margin, reaction)
reckoning. Then the manoeuvres of ``manoeuvres.py`` are rolled out from the
estimate against the sensed obstacles extrapolated at constant velocity, for
the time braking takes plus ``EXTRA_S``, and the first that stays clear is
applied instead of the QP's input: braking, else braking while turning to the
side chosen last time, else to the other side. A clearance of half the
filter's margin is asked first, then zero; if nothing clears, the QP's input
(its best effort at braking) stands. The side is kept once chosen, so the
robot does not dither between left and right.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.barriers import ObstacleStates
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.manoeuvres import manoeuvre_input, stays_clear
from c3bf_mj.obstacles import ConstantVelocity, Obstacle, ObstacleField
from c3bf_mj.plants import KinematicPlant
from c3bf_mj.robots import RobotSpec

EXTRA_S = 1.0  # s of rollout after the time braking to rest takes


class Evasion:
    """``spec``/``model``: the robot; ``field``: the scene's obstacles (for their shapes);
    ``margin`` m; ``dt`` s the control period."""

    def __init__(self, spec: RobotSpec, model: ControlModel, field: ObstacleField, margin: float, dt: float):
        self.spec, self.model, self.field = spec, model, field
        self.margin, self.dt = float(margin), float(dt)
        self.limits = spec.speed_limits()
        self.side = "brake_left"

    def __call__(self, x_hat: np.ndarray, t: float, obs: ObstacleStates, sensed: np.ndarray) -> tuple[np.ndarray, str] | None:
        """The manoeuvre's input (m,) and name, or None when no manoeuvre stays clear."""
        picked = [o for o, s in zip(self.field.obstacles, sensed) if s]
        if not picked:
            return None
        now = ObstacleField([
            Obstacle(o.name, o.shape, ConstantVelocity(tuple(c - cd * t), tuple(cd)), float(yaw))
            for o, c, cd, yaw in zip(picked, obs.c, obs.cd, obs.yaw)
        ])
        clearance = KinematicPlant(self.model, x_hat, self.spec, now).clearance
        speed = float(np.linalg.norm(self.model.translational_velocity(x_hat)[0]))
        t_end = t + speed / self.model.braking_deceleration + EXTRA_S
        still = now.moving_until()
        other = "brake_right" if self.side == "brake_left" else "brake_left"
        for clear in (0.5 * self.margin, 0.0):
            for name in ("brake", self.side, other):
                if stays_clear(clearance, self.model, self.limits, name, x_hat, t, t_end, self.dt, still, clear):
                    if name != "brake":
                        self.side = name
                    return manoeuvre_input(self.model, name, x_hat, self.dt), name
        return None
