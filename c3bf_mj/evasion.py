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

import math

import numpy as np

from c3bf_mj.barriers import CollisionCone, ObstacleStates
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.manoeuvres import NAMES, REST, clear_until, footprint_clearance, manoeuvre_input, stays_clear
from c3bf_mj.obstacles import ConstantVelocity, Obstacle, ObstacleField
from c3bf_mj.oracle import CLEAR
from c3bf_mj.robots import RobotSpec
from c3bf_mj.sums import norm

EXTRA_S = 1.0  # s of rollout after the time braking to rest takes
MAX_GUARD_S = 4.0  # s: the guard's longest rollout (until the engaged obstacles have passed)
RETRY_S = 0.1  # s: after no manoeuvre verified, the guard tries again this much later


class Evasion:
    """``spec``/``model``: the robot; ``field``: the scene's obstacles (for their shapes);
    ``margin`` m; ``dt`` s the control period."""

    def __init__(self, spec: RobotSpec, model: ControlModel, field: ObstacleField, margin: float, dt: float):
        self.spec, self.model, self.field = spec, model, field
        self.margin, self.dt = float(margin), float(dt)
        self.limits = spec.speed_limits()
        fp = spec.footprint
        self.reach = float(np.linalg.norm(fp.vertices, axis=1).max() + fp.radius)  # m, pose to farthest footprint point
        self.side: str | None = None  # the turn chosen, once one was
        self.last: str | None = None  # the manoeuvre applied last (tried first)
        self.hopeless = False  # nothing cleared: no more rollouts until the backup holds again
        self.plan: str | None = None  # the manoeuvre that verified the last input (guard)
        self.switch_at = np.inf  # s: when a swerve plan turns into braking
        self.known: np.ndarray | None = None  # (k,) bool: the obstacles sensed when the plan was verified
        self.retry_at = -np.inf  # s: the guard's next try after nothing verified
        self._extrapolation: tuple = (None, None)  # (its motions' floats, the extrapolated field)

    def reset(self) -> None:
        """The backup holds again: the next evasion starts afresh."""
        self.side = self.last = None
        self.hopeless = False

    def __call__(self, x_hat: np.ndarray, t: float, obs: ObstacleStates, sensed: np.ndarray) -> tuple[np.ndarray, str] | None:
        """The manoeuvre's input (m,) and name, or None when no manoeuvre stays clear; ``obs``: every
        obstacle's state (k), ``sensed`` (k,) bool."""
        if not sensed.any() or self.hopeless:
            return self._keep_turning(x_hat)
        now = self._extrapolated(obs, sensed, t)
        speed = norm(self.model.translational_velocity(x_hat)[0])
        if speed < REST and not now.moving.any():
            return None  # at rest among still obstacles: braking has done all it can
        t_end = t + speed / self.model.braking_deceleration + EXTRA_S
        gaps = np.linalg.norm(obs.c - np.array(self.model.pose(x_hat)[:2]), axis=1) - obs.radius
        nearest = np.argmin(np.where(sensed, gaps, np.inf))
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

    def guard(self, x_hat: np.ndarray, t: float, u: np.ndarray, obs: ObstacleStates, sensed: np.ndarray,
              engaged: np.ndarray) -> tuple[np.ndarray, str] | None:
        """None to keep the filter's input u (m,), else the replacement input and its manoeuvre's
        name. ``engaged`` (k,) bool: obstacles whose cone the robot's velocity is in (h < 0), or
        all when the QP could not meet its rows; only these wake the guard. A plan must keep the
        margin; only when neither u nor a fresh manoeuvre does is half of it (at least ``CLEAR``) enough.
        Every plan ends at rest, verified for good: a swerve turns into braking once the engaged
        obstacles have passed (the time is kept while the plan is), so the plan can be followed."""
        if not _moving_engaged(sensed, engaged, obs.cd):  # checked first: the common tick, in floats
            return self.idle()
        speeds = np.hypot(obs.cd[:, 0], obs.cd[:, 1])
        live = sensed & (speeds > 0.0)
        speed = norm(self.model.translational_velocity(x_hat)[0])
        p = np.array(self.model.pose(x_hat)[:2])
        rel = obs.c - p
        gap = np.linalg.norm(rel, axis=1) - obs.radius - self.reach
        # until the robot could stop (braking plans are then checked at rest for good), and for a
        # swerve until each engaged obstacle has passed the robot's position
        horizon = speed / self.model.braking_deceleration + EXTRA_S
        closing = speed + speeds + self.model.braking_deceleration * self.dt
        if np.all(gap[live] > closing[live] * (horizon + 2.0 * self.dt)):
            self.plan = None  # no moving obstacle can reach the robot within the horizon
            return None
        if t < self.retry_at:  # nothing verified a moment ago: follow the plan (if any) until then
            return self._follow(x_hat, t, sensed)
        eng = live & engaged  # not empty here
        passed = _closest_approach(rel[eng], obs.cd[eng]) + (obs.radius[eng] + self.reach) / speeds[eng]
        swerve = min(max(horizon, float(passed.max())), MAX_GUARD_S)
        now = self._extrapolated(obs, sensed, t)
        x1 = self._step(x_hat, u)
        t1 = t + self.dt
        order = [self.plan] if self.plan else []
        order += [n for n in NAMES if n not in order]
        # a swerve plan keeps the time it turns into braking; a fresh one swerves until the engaged have passed
        switch = lambda name, at: self.switch_at if name == self.plan else at + swerve  # noqa: E731
        first = footprint_clearance(self.spec, self.model, x1[None], now.states(t1).c[None], now.radius).min()
        for clear in sorted({max(self.margin, CLEAR), max(0.5 * self.margin, CLEAR)}, reverse=True):
            if first > clear:
                for name in order:
                    at = switch(name, t)
                    if self._verified(now, name, x1, t1, horizon, at, clear):
                        self.plan, self.switch_at, self.known = name, at, sensed.copy()
                        return None
            for name in order:
                at = switch(name, t)
                if self._verified(now, name, x_hat, t, horizon, at, clear):
                    self.plan, self.switch_at, self.known = name, at, sensed.copy()
                    return self._follow(x_hat, t, sensed)
        self.retry_at = t + RETRY_S
        return self._follow(x_hat, t, sensed)

    def idle(self) -> None:
        """No sensed obstacle is engaged this tick (or none of them moves): no plan is followed (the guard's
        first exit)."""
        self.plan = None

    def _follow(self, x_hat: np.ndarray, t: float, sensed: np.ndarray) -> tuple[np.ndarray, str] | None:
        """The plan's input; a swerve turns into braking at its switch time. Every plan was verified to
        rest and for good, so it stays clear while the obstacles keep their velocities; a swerve does
        not go on once an obstacle was sensed after its verification (it may carry the robot there)."""
        if self.plan is not None and self.plan.startswith("swerve") and t >= self.switch_at - 1e-9:
            self.plan = "brake"
        if self.plan is None:
            return None
        if self.plan.startswith("swerve") and (sensed & ~self.known).any():
            self.plan = None  # obstacles sensed since the swerve was verified: it does not go on
            return None
        return manoeuvre_input(self.model, self.plan, x_hat, self.dt), self.plan

    def _verified(self, now: ObstacleField, name: str, x: np.ndarray, t: float, horizon: float, switch_at: float,
                  clear: float) -> bool:
        """Manoeuvre ``name`` from (x, t) stays clear of ``now`` until the robot is at rest (braking
        within ``horizon`` s) and then for good (no moving obstacle's line comes within reach of the
        robot at rest): a swerve until ``switch_at`` (s) and braking from there, a braking manoeuvre
        from the start."""
        if name.startswith("swerve"):
            end = clear_until(self.spec, self.model, now, name, x, t, switch_at, self.dt, clear)
            if end is None:
                return False
            x, t = end
            name = "brake"
            speed = norm(self.model.translational_velocity(x)[0])
            horizon = speed / self.model.braking_deceleration + EXTRA_S
        end = clear_until(self.spec, self.model, now, name, x, t, t + horizon, self.dt, clear)
        if end is None:
            return False
        x_f, t_f = end
        states = now.states(t_f)
        moving = np.hypot(states.cd[:, 0], states.cd[:, 1]) > 0.0
        if not moving.any():
            return True
        rel = states.c[moving] - np.array(self.model.pose(x_f)[:2])
        v = states.cd[moving]
        s = _closest_approach(rel, v)
        gap = np.linalg.norm(rel + s[:, None] * v, axis=1) - states.radius[moving] - self.reach
        return bool(np.all(gap > clear))

    def _extrapolated(self, obs: ObstacleStates, sensed: np.ndarray, t: float) -> ObstacleField:
        """The sensed obstacles moving on at their present velocity; the field of the tick before
        when its motions are the same floats (obstacles at constant velocity, measured exactly)."""
        origin = obs.c - obs.cd * t
        key = (sensed.tobytes(), origin.tobytes(), obs.cd.tobytes(), obs.yaw.tobytes())
        if key != self._extrapolation[0]:
            self._extrapolation = key, ObstacleField([
                Obstacle(o.name, o.shape, ConstantVelocity(tuple(c0), tuple(cd)), float(yaw))
                for o, s, c0, cd, yaw in zip(self.field.obstacles, sensed, origin, obs.cd, obs.yaw) if s
            ])
        return self._extrapolation[1]

    def _step(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """One control period of u from x on the control model, speed limits applied (in floats:
        ``step_scalar`` gives ``step``'s numbers)."""
        x = list(self.model.step_scalar(tuple(np.asarray(x, dtype=float).tolist()),
                                        tuple(np.asarray(u, dtype=float).tolist()), self.dt))
        for idx, (lo, hi) in self.limits.items():
            x[idx] = min(max(x[idx], lo), hi)
        return np.array(x)

    def _keep_turning(self, x_hat):
        if self.side is not None:
            return manoeuvre_input(self.model, self.side, x_hat, self.dt), self.side
        return None

    def _away(self, x: np.ndarray, c: np.ndarray) -> str:
        """The turn away from an obstacle centred at c (2,): right if it lies to the left."""
        px, py, th = self.model.pose(x)
        lateral = -np.sin(th) * (c[0] - px) + np.cos(th) * (c[1] - py)
        return "brake_right" if lateral > 0 else "brake_left"


def _moving_engaged(sensed: np.ndarray, engaged: np.ndarray, cd: np.ndarray) -> bool:
    """Whether an obstacle is sensed, engaged and moving (|c'| > 0); sensed, engaged (k,) bool, cd (k, 2) m/s."""
    if sensed.size > CollisionCone.MANY:  # elementwise in numpy: the same answer
        return bool((sensed & engaged & (np.hypot(cd[:, 0], cd[:, 1]) > 0.0)).any())
    return any(s and e and math.hypot(cx, cy) > 0.0 for s, e, (cx, cy) in zip(sensed.tolist(), engaged.tolist(), cd.tolist()))


def _closest_approach(rel: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Time (k,) s >= 0 until points at ``rel`` (k, 2) m from the robot, moving at ``v`` (k, 2) m/s
    (nonzero), are nearest to it."""
    return np.maximum(-np.einsum("ki,ki->k", rel, v) / np.einsum("ki,ki->k", v, v), 0.0)
