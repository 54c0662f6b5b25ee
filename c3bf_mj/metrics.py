"""Verdicts on a run, read from its trace: outcome, behaviour, invariance, progress.

Nothing here simulates: every number comes from the closed loop's record
(``c3bf_mj/trace.py``) and the scene. Positions are the robot's body origin (m),
speeds the model's signed forward speed ``v`` (m/s), and "forward acceleration"
the rate ``dv/dt`` an input commands (m/s^2; ``v`` is linear in the state and its
input gain is constant, so it is ``c @ u`` with ``c_i = speed(g[:, i])``). A tick
is *held back* when the filter commanded less forward acceleration than
``clip(u_ref)`` (by more than ``INPUT_TOL``). "Along the route" is the
coordinate of :class:`Route`: the initial heading for ``velocity_p``, the
spline's arc length for Stanley. The robot is *ahead* of an obstacle when its
route coordinate exceeds the obstacle centre's by more than the obstacle's
bounding radius.

**Outcome** (:func:`judge_outcome`; the first that applies):

- ``incomplete``: the trace is shorter than the scenario (interrupted or failed;
  the summary says ``complete: false``);
- ``collision``: contact (a physics step with penetration) while the robot was
  closing: at the last instant before the first contact the robot's own velocity
  towards the contacted obstacle's centre exceeds ``CLOSING_SPEED`` (0.05 m/s), or
  the obstacle was not itself approaching (a standing obstacle cannot strike);
- ``struck``: contact while the robot was at rest or moving away and the obstacle
  approached it faster than ``CLOSING_SPEED``: the obstacle drove into it;
- ``deadlock``: over the last ``deadlock_s`` seconds (``expect.deadlock_s``,
  default 5 s) the robot was at rest (``|v| <= REST_SPEED`` at every instant), u_ref
  asked it to move (``v_des > REST_SPEED``, or a mean ``|forward acceleration of
  clip(u_ref)|`` above 0.05 m/s^2) and the filter held it back on at least
  ``HELD_FRACTION`` (half) of those ticks. A robot told to stand (v_des = 0) is not
  deadlocked;
- ``passed``: no contact, and at the end the robot is ahead of every obstacle on
  its route (an obstacle whose centre comes within its cone radius r = bounding
  radius + robot radius + margin of the route at some instant);
- ``timeout``: anything else: still under way at the end, or standing unasked.

**Behaviour** (:func:`classify_behavior`), decided by what happened first, so a
longer run of the same scene keeps its label. ``j_pass`` is the first instant at
which the robot is ahead of every obstacle:

- ``none``: the run made contact (its outcome is ``collision`` or ``struck``;
  no avoidance label for a run that did not avoid), or there are no obstacles;
- ``reversing``: before ``j_pass``, a tick with ``v < REVERSE_SPEED`` (-0.05 m/s)
  on which the filter held the robot back: it drove backwards because the filter
  made it (a reference that reverses by itself does not count);
- ``braking``: before ``j_pass``, the speed fell to ``<= BRAKED_FRACTION`` (20 %)
  of ``v_des`` after having been above it, and the filter had held the robot back
  on some tick before that (a start from rest is not braking; ``v_des > REST_SPEED``);
- ``turning`` / ``overtaking`` / ``passing``: it got ahead of every obstacle (``j_pass``
  exists): one static obstacle / one obstacle moving along the route / otherwise;
- ``none``: otherwise (it never got ahead and never braked or reversed).

**Invariance** (:func:`invariance`, :func:`margin_breaches`), on the true state
(the caller passes h evaluated at the trace's ``x``, not ``x_hat``), on the ticks
at which the filter sensed the obstacle: ``first_sensed_h`` is h of each obstacle at the first tick it is
sensed (None if never); ``cone_breaches`` counts ticks with h < 0 for some obstacle
after h had reached >= 0 for it within the same sensing episode (ticks before that
are the recovery from where it was first sensed, not invariance failures);
``margin_breaches`` counts ticks with the reference point inside some obstacle's cone
circle, ``|p_ref(x) - c| < r``.

**Progress** (:func:`progress`): ``progress`` is the distance made good along the
route over ``v_des x duration``; ``time_lost`` (s) is the duration minus the time
the same robot without obstacles needs to make the same distance good, computed
analytically from the reference's speed law ``dv/dt = clip(k1 (v_des - v))``
(within the forward acceleration range of the input box, from the initial speed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.sums import dot, matvec, norm
from c3bf_mj.trace import Trace

REVERSE_SPEED = -0.05  #: m/s, below this the robot drives backwards
REST_SPEED = 0.05  #: m/s, |v| at most this is at rest; also the least v_des that asks to move
CLOSING_SPEED = 0.05  #: m/s, a velocity component towards the other body above this is closing
BRAKED_FRACTION = 0.2  #: braking brings the speed to at most this fraction of v_des
INPUT_TOL = 1e-4  #: m/s^2, a forward acceleration this much below clip(u_ref)'s is the filter's doing
DEADLOCK_S = 5.0  #: s, default window of the deadlock test (``expect.deadlock_s``)
HELD_FRACTION = 0.5  #: the filter holds a deadlocked robot on at least this fraction of the window's ticks
OUTCOMES = ("collision", "struck", "deadlock", "passed", "timeout", "incomplete")


# -- the route --------------------------------------------------------------------
@dataclass(frozen=True)
class Route:
    """Samples of the route a run is judged along: points xy (S, 2) m, unit
    tangents (S, 2) and arc length s (S,) m. One sample is a straight line through
    it along its tangent; beyond either end a path continues along its end tangent."""

    xy: np.ndarray
    tangent: np.ndarray
    s: np.ndarray

    @classmethod
    def line(cls, origin, heading: float) -> "Route":
        """The straight route from ``origin`` (2,) m along ``heading`` (rad)."""
        return cls(np.asarray(origin, float).reshape(1, 2), np.array([[np.cos(heading), np.sin(heading)]]), np.zeros(1))

    @classmethod
    def path(cls, xy: np.ndarray, heading: np.ndarray, s: np.ndarray) -> "Route":
        """A sampled path (a ``CubicPath``'s ``xy``, ``heading``, ``s``)."""
        return cls(np.asarray(xy, float), np.stack([np.cos(heading), np.sin(heading)], axis=-1), np.asarray(s, float))

    def project(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Route coordinate (...) m and distance from the route (...) m of points p (..., 2)."""
        p = np.asarray(p, float)
        flat = p.reshape(-1, 2)
        if len(self.s) == 1:
            i = np.zeros(len(flat), dtype=int)
        else:
            from scipy.spatial import cKDTree

            i = cKDTree(self.xy).query(flat)[1]
        d, t = flat - self.xy[i], self.tangent[i]
        along = self.s[i] + np.einsum("ij,ij->i", d, t)
        off = np.abs(d[:, 0] * t[:, 1] - d[:, 1] * t[:, 0])
        return along.reshape(p.shape[:-1]), off.reshape(p.shape[:-1])


# -- shared measurements ---------------------------------------------------------
def forward_gain(model: ControlModel, x0: np.ndarray) -> np.ndarray:
    """c (m,) with ``dv/dt = c @ u``: how each input moves the forward speed."""
    return np.array([model.speed(col) for col in model.g(x0).T])


def forward_range(model: ControlModel, x0: np.ndarray) -> tuple[float, float]:
    """(lowest, highest) forward acceleration (m/s^2) the input box allows."""
    c = forward_gain(model, x0)
    ends = np.stack([c * model.u_min, c * model.u_max])
    return float(ends.min(axis=0).sum()), float(ends.max(axis=0).sum())


def held_back(model: ControlModel, tr: Trace) -> np.ndarray:
    """(ticks,) bool: the filter commanded less forward acceleration than clip(u_ref)."""
    c = forward_gain(model, tr.x[0])
    return matvec(tr.u - np.clip(tr.u_ref, model.u_min, model.u_max), c) < -INPUT_TOL


def ahead(route: Route, positions: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(T, k) bool: the robot at positions (T, 2) is ahead of each obstacle (centres (T, k, 2), radii (k,))."""
    s_robot, _ = route.project(positions)
    s_obs, _ = route.project(centres)
    return s_robot[:, None] - s_obs > radii


# -- outcome ----------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """The verdict on a run: ``name`` (one of ``OUTCOMES``) and, for a contact, the
    robot's own and the obstacle's approach speeds (m/s, > 0 towards the other body)
    at the last instant before it."""

    name: str
    robot_approach: float | None = None
    obstacle_approach: float | None = None


def contact_kind(model: ControlModel, tr: Trace, field: ObstacleField) -> Outcome | None:
    """``collision`` or ``struck`` for a run with contact (None without)."""
    hit = tr.first_contact()
    if hit is None:
        return None
    ic, j = hit
    before = max(ic - 1, 0)
    x = tr.x[before]
    gap = tr.obstacle_c[before, j] - x[:2]
    n = gap / max(norm(gap), 1e-9)
    robot = dot(model.translational_velocity(x)[0], n)
    obstacle = -dot(field.states(float(tr.t[before])).cd[j], n)
    name = "collision" if robot > CLOSING_SPEED or obstacle <= CLOSING_SPEED else "struck"
    return Outcome(name, round(robot, 6) + 0.0, round(obstacle, 6) + 0.0)  # + 0.0: no -0.0


def deadlocked(speeds: np.ndarray, held: np.ndarray, a_ref: np.ndarray, v_des: float, n: int) -> bool:
    """At rest for the last n ticks while u_ref asks to move and the filter holds it back:
    speeds (ticks + 1,) m/s, held (ticks,) bool, a_ref (ticks,) forward acceleration of clip(u_ref)."""
    if n < 1 or n > held.size:
        return False
    rest = bool(np.all(np.abs(speeds[-(n + 1):]) <= REST_SPEED))
    asks = v_des > REST_SPEED or float(np.mean(np.abs(a_ref[-n:]))) > REST_SPEED
    return rest and asks and float(np.mean(held[-n:])) >= HELD_FRACTION


def judge_outcome(model: ControlModel, tr: Trace, field: ObstacleField, route: Route, cone_radii: np.ndarray,
                  v_des: float, control_hz: float, ticks_planned: int, deadlock_s: float = DEADLOCK_S) -> Outcome:
    """The run's outcome (module docstring). ``cone_radii`` (k,) m decides which
    obstacles are on the route; ``ticks_planned`` is the scenario's tick count."""
    if tr.u.shape[0] < ticks_planned:
        return Outcome("incomplete")
    contact = contact_kind(model, tr, field)
    if contact is not None:
        return contact
    speeds = np.array([model.speed(x) for x in tr.x])
    a_ref = matvec(np.clip(tr.u_ref, model.u_min, model.u_max), forward_gain(model, tr.x[0]))
    if deadlocked(speeds, held_back(model, tr), a_ref, v_des, int(round(deadlock_s * control_hz))):
        return Outcome("deadlock")
    if len(field):
        _, off = route.project(tr.obstacle_c)
        on_route = np.any(off < cone_radii, axis=0)
        end = ahead(route, tr.x[-1:, :2], tr.obstacle_c[-1:], field.radius)[0]
        if not np.all(end[on_route]):
            return Outcome("timeout")
    return Outcome("passed")


# -- behaviour --------------------------------------------------------------------
def classify_behavior(model: ControlModel, tr: Trace, field: ObstacleField, route: Route, v_des: float) -> str:
    """The behaviour label (module docstring): none | reversing | braking | turning | overtaking | passing."""
    k = len(field)
    if k == 0 or tr.contact_steps.sum() > 0:
        return "none"
    speeds = np.array([model.speed(x) for x in tr.x])
    past = np.flatnonzero(np.all(ahead(route, tr.x[:, :2], tr.obstacle_c, field.radius), axis=1))
    j_pass = int(past[0]) if past.size else speeds.size
    held = held_back(model, tr)
    ticks = min(j_pass, held.size)
    if np.any(held[:ticks] & (speeds[:ticks] < REVERSE_SPEED)):
        return "reversing"
    if v_des > REST_SPEED:
        slow = BRAKED_FRACTION * v_des
        fast = np.flatnonzero(speeds[:j_pass] > slow)
        if fast.size:
            after = np.flatnonzero(speeds[fast[0]:j_pass] <= slow)
            if after.size and np.any(held[: fast[0] + after[0]]):
                return "braking"
    if not past.size:
        return "none"
    if k > 1:
        return "passing"
    if field.obstacles[0].is_static:
        return "turning"
    s_obs, _ = route.project(tr.obstacle_c[[0, -1], 0])
    return "overtaking" if s_obs[1] > s_obs[0] else "passing"


# -- invariance ---------------------------------------------------------------------
def invariance(h: np.ndarray, sensed: np.ndarray) -> tuple[list[float | None], int]:
    """``first_sensed_h`` (k values, None for an obstacle never sensed) and
    ``cone_breaches`` (ticks with h < 0 for some obstacle after h had reached >= 0
    for it in the same sensing episode), from h (ticks, k) and sensed (ticks, k)."""
    first = [float(h[np.argmax(sensed[:, j]), j]) if sensed[:, j].any() else None for j in range(h.shape[1])]
    if h.size == 0:
        return first, 0
    starts = sensed & ~np.vstack([np.zeros((1, h.shape[1]), dtype=bool), sensed[:-1]])
    episode = np.cumsum(starts, axis=0)  # the sensing episode each tick belongs to (per obstacle)
    reached = np.maximum.accumulate(np.where(sensed & (h >= 0.0), episode, 0), axis=0)
    breach = sensed & (reached == episode) & (h < 0.0)
    return first, int(breach.any(axis=1).sum())


def margin_breaches(ref_points: np.ndarray, centres: np.ndarray, cone_radii: np.ndarray, sensed: np.ndarray) -> int:
    """Sensed ticks with the reference point (ticks, 2) inside some obstacle's cone
    circle: ``|p_ref - c| < r`` with centres (ticks, k, 2) and radii r (k,) m."""
    if sensed.size == 0:
        return 0
    inside = np.linalg.norm(centres - ref_points[:, None, :], axis=2) < cone_radii
    return int((inside & sensed).any(axis=1).sum())


# -- progress -----------------------------------------------------------------------
def free_distance(t: np.ndarray, v0: float, v_des: float, k1: float, a_lo: float, a_hi: float) -> np.ndarray:
    """Distance (m) covered by time t (s) at speed ``dv/dt = clip(k1 (v_des - v), a_lo, a_hi)``
    from v0 (m/s): a stretch at the bound (if k1 |v_des - v0| exceeds it), then the exponential."""
    demand = k1 * (v_des - v0)
    a = a_hi if demand > a_hi else (a_lo if demand < a_lo else 0.0)
    v1 = v_des - a / k1 if a else v0
    t1 = (v1 - v0) / a if a else 0.0
    ta, tb = np.minimum(t, t1), np.maximum(t - t1, 0.0)
    return v0 * ta + 0.5 * a * ta**2 + v_des * tb + (v1 - v_des) * (1.0 - np.exp(-k1 * tb)) / k1


def progress(made_good: float, duration: float, v0: float, v_des: float, k1: float, a_range: tuple[float, float]
             ) -> tuple[float | None, float | None]:
    """(``progress``, ``time_lost`` s) of a run that made ``made_good`` m along its
    route in ``duration`` s; (None, None) when v_des <= REST_SPEED (nothing to make good)."""
    if v_des <= REST_SPEED or duration <= 0.0:
        return None, None
    t = np.linspace(0.0, duration, 2001)
    reach = np.maximum.accumulate(free_distance(t, v0, v_des, k1, *a_range))
    if made_good <= 0.0:
        t_free = 0.0
    elif made_good > reach[-1]:  # faster than the analytic free run (plant mismatch): extrapolate at v_des
        t_free = duration + (made_good - reach[-1]) / v_des
    else:
        t_free = float(np.interp(made_good, reach, t))
    return made_good / (v_des * duration), duration - t_free


def quantiles_us(samples: np.ndarray) -> dict[str, float]:
    if samples.size == 0:
        return {"p50": 0.0, "p99": 0.0}
    return {"p50": round(float(np.percentile(samples, 50)), 2), "p99": round(float(np.percentile(samples, 99)), 2)}
