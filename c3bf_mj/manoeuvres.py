"""Open-loop backup manoeuvres on the control model, and whether they stay clear.

The manoeuvres are braking at the input bound, braking while turning at the
bound to the left or to the right, and turning at the bound without braking
(``ControlModel.brake_input`` / ``turn_input`` / ``swerve_input``),
with the robot's speed limits applied to the state. ``stays_clear`` rolls one
out from (x, t) with RK4 at the control period and checks, at every step, the
clearance of the robot's real footprint (its box, or the puck's disc) against
each obstacle's bounding circle (exact for a circle, conservative for an
ellipse); ``exact`` (optional) re-checks the steps that fail against the real
shapes. Used by the avoidability oracle (against the obstacles' known
trajectories) and by the filter's evasion (against their estimates
extrapolated at constant velocity).
"""

from __future__ import annotations

import math

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.robots import RobotSpec

NAMES = ("brake", "brake_left", "brake_right", "swerve_left", "swerve_right")
REST = 1e-3  # m/s (and rad/s): at rest
FIRST_WINDOW = 8  # control periods: the first window of ``stays_clear``'s rollout
#: ``clear_until`` runs the compiled kernel where it can (``manoeuvre_kernel``; False: Python alone)
COMPILED = True


def manoeuvre_input(model: ControlModel, name: str, x: np.ndarray, dt: float) -> np.ndarray:
    """The input (m,) of manoeuvre ``name`` at state x."""
    if name == "brake":
        return model.brake_input(x, dt)
    side = +1.0 if name.endswith("_left") else -1.0
    return model.swerve_input(x, dt, side) if name.startswith("swerve") else model.turn_input(x, dt, side)


def _input_scalar(model: ControlModel, name: str):
    """``manoeuvre_input`` of ``name`` on float tuples: a function (x (n,), dt) -> (m,), the same numbers."""
    if name == "brake":
        return model.brake_input_scalar
    side = +1.0 if name.endswith("_left") else -1.0
    fn = model.swerve_input_scalar if name.startswith("swerve") else model.turn_input_scalar
    return lambda x, dt: fn(x, dt, side)


def rollout(model: ControlModel, limits: dict, name: str, x: np.ndarray, t: float, t_end: float, dt: float,
            still_after: float) -> tuple[np.ndarray, np.ndarray]:
    """States (T, n) and times (T,) of manoeuvre ``name`` from (x, t), after the start, until
    t_end or until the robot is at rest with no obstacle moving (after ``still_after`` s)."""
    x = tuple(np.asarray(x, dtype=float).tolist())  # floats: ``step_scalar`` gives ``step``'s numbers, far cheaper
    xs, ts, inputs, step = [], [], _input_scalar(model, name), model.step_scalar
    bounds = [(idx, float(lo), float(hi)) for idx, (lo, hi) in limits.items()]
    while t < t_end - 1e-9:
        before = x
        x = list(step(x, inputs(x, dt), dt))
        for idx, lo, hi in bounds:  # min(max(v, lo), hi), spelt out
            v = x[idx]
            v = lo if lo > v else v
            x[idx] = hi if hi < v else v
        x = tuple(x)
        t += dt
        xs.append(x)
        ts.append(t)
        if t >= still_after and all(abs(x[idx]) < REST for idx in limits):
            break
        if x == before:  # a fixed point (inputs and step depend on x alone): every later step gives x again
            rest = all(abs(x[idx]) < REST for idx in limits)
            while t < t_end - 1e-9:
                t += dt
                xs.append(x)
                ts.append(t)
                if t >= still_after and rest:
                    break
            break
    return np.array(xs, dtype=float).reshape(-1, model.n), np.array(ts)


def footprint_clearance(spec: RobotSpec, model: ControlModel, X: np.ndarray, centres: np.ndarray,
                        radii: np.ndarray) -> np.ndarray:
    """Signed clearance (T, k) m from the footprint at states X (T, n) to circles of
    ``radii`` (k,) m centred at ``centres`` (T, k, 2)."""
    fp = spec.footprint
    lo, hi = fp.vertices.min(axis=0), fp.vertices.max(axis=0)
    if X.shape[0] == 1 and centres.shape[1] <= 16:  # one state: the same operations in floats
        return np.array([_clearances_at(model.pose(X[0]), centres[0].tolist(), radii.tolist(), lo.tolist(),
                                        hi.tolist(), float(fp.radius))])
    poses = np.stack(model.poses(X), axis=1)  # = model.pose of each row
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    rel = centres - poses[:, None, :2]
    cb = np.stack([c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]], axis=-1)
    out = np.linalg.norm(cb - np.clip(cb, lo, hi), axis=-1)
    depth = np.minimum(cb - lo, hi - cb).min(axis=-1)
    return np.where(out > 0.0, out, -depth) - radii[None, :] - fp.radius


def _clearances_at(pose, centres, radii, lo, hi, fr) -> list[float]:
    """``footprint_clearance``'s row for one pose (x, y, theta): the footprint's box [lo, hi] (2 + 2)
    and disc radius fr m to circles at ``centres`` (k of (x, y)) of ``radii`` (k,), float for float."""
    px, py, th = pose
    c, s = math.cos(th), math.sin(th)
    (l0, l1), (h0, h1) = lo, hi
    out = []
    for (cx, cy), r in zip(centres, radii):
        rx, ry = cx - px, cy - py
        b0, b1 = c * rx + s * ry, -s * rx + c * ry
        d0 = b0 - (l0 if not b0 > l0 else (b0 if b0 < h0 else h0))  # b - clip(b, lo, hi)
        d1 = b1 - (l1 if not b1 > l1 else (b1 if b1 < h1 else h1))
        gap = math.sqrt(d0 * d0 + d1 * d1)
        depth = min(min(b0 - l0, h0 - b0), min(b1 - l1, h1 - b1))
        out.append((gap if gap > 0.0 else -depth) - r - fr)
    return out


def stays_clear(spec: RobotSpec, model: ControlModel, field: ObstacleField, name: str, x: np.ndarray, t: float,
                t_end: float, dt: float, clear: float = 0.0, exact=None) -> bool:
    """Whether manoeuvre ``name`` from state x (n,) at t (s) keeps the clearance to every
    obstacle of ``field`` above ``clear`` (m) until t_end (s). ``exact(x, t)`` -> (k,), if
    given, decides the steps where the bounding circles do not clear (``clear_until``)."""
    return clear_until(spec, model, field, name, x, t, t_end, dt, clear, exact) is not None


def clear_until(spec: RobotSpec, model: ControlModel, field: ObstacleField, name: str, x: np.ndarray, t: float,
                t_end: float, dt: float, clear: float = 0.0, exact=None) -> tuple[np.ndarray, float] | None:
    """``stays_clear``'s rollout: the last state (n,) and its time (s) if the manoeuvre stays
    clear, else None. The rollout goes in windows of doubling length (``FIRST_WINDOW`` steps
    first) and stops at the first window with a step that does not clear: the same steps and
    the same answer as one rollout to t_end."""
    x = np.asarray(x, dtype=float)
    if len(field) == 0:
        return x, t
    limits, still_after, steps = spec.speed_limits(), field.moving_until(), FIRST_WINDOW
    motion = field.linear_motion() if COMPILED else None
    if motion is not None:
        args = _kernel_args(spec, model, field, motion, limits)
        if args is not None:
            return _clear_until_compiled(args, name, x, t, t_end, dt, still_after, clear, exact, limits)
    while t < t_end - 1e-9:
        X, ts = rollout(model, limits, name, x, t, min(t + steps * dt, t_end), dt, still_after)
        if X.shape[0] == 0:
            return x, t
        centres = field.centres(ts)
        d = footprint_clearance(spec, model, X, centres, field.radius)
        bad = np.flatnonzero(d.min(axis=1) <= clear)
        if bad.size and (exact is None or not all(exact(X[i], ts[i]).min() > clear for i in bad)):
            return None
        x, t, steps = X[-1], float(ts[-1]), 2 * steps
        if t >= still_after and all(abs(x[idx]) < REST for idx in limits):
            return x, t  # at rest: where ``rollout`` itself stops
    return x, t


def _kernel_args(spec: RobotSpec, model: ControlModel, field: ObstacleField, motion: tuple,
                 limits: dict) -> tuple | None:
    """The compiled kernel's arguments for this robot and field (``motion``: its ``linear_motion``)
    but the manoeuvre, or None (a model without a kernel)."""
    robot = _ROBOT_ARGS.get(id(model))
    if robot is None or robot[0] is not model or robot[1] is not spec:
        if len(_ROBOT_ARGS) > 64:  # one entry per run's model: a long sweep in one process stays small
            _ROBOT_ARGS.clear()
        robot = _ROBOT_ARGS[id(model)] = (model, spec, *_robot_args(spec, model, limits))
    if robot[2] is None:
        return None
    return (*robot[2:], *motion, np.array(field.radius, dtype=float))


#: id(model) -> (model, spec, its kernel arguments): one robot's arguments are the same on every call
_ROBOT_ARGS: dict[int, tuple] = {}


def _robot_args(spec: RobotSpec, model: ControlModel, limits: dict) -> tuple:
    from c3bf_mj import manoeuvre_kernel  # Numba loads with the first rollout

    margs = manoeuvre_kernel.model_args(model)
    if margs is None:
        return (None,)
    fp = spec.footprint
    lo, hi = fp.vertices.min(axis=0).tolist(), fp.vertices.max(axis=0).tolist()
    idx = np.array(list(limits), dtype=np.int64)
    bounds = np.array(list(limits.values()), dtype=float).reshape(-1, 2)
    return (manoeuvre_kernel, margs, idx, np.ascontiguousarray(bounds[:, 0]), np.ascontiguousarray(bounds[:, 1]),
            (lo[0], lo[1], hi[0], hi[1]), float(fp.radius))


def _clear_until_compiled(args, name, x, t, t_end, dt, still_after, clear, exact, limits):
    """``clear_until`` by the kernel; at a step that does not clear, ``exact`` (if given) decides in
    Python and the rollout resumes from that step (it depends on the state and time alone)."""
    kernel, margs, idx, lim_lo, lim_hi, box, fr, c0, v, radii = args
    code, side = kernel.manoeuvre_code(name)
    t, t_end, dt, clear, still_after = float(t), float(t_end), float(dt), float(clear), float(still_after)
    x = np.array(x, dtype=float)  # a writable C array, as every call: one compiled signature (stepped in place)
    while True:
        bad, t = kernel.clear_until(*margs, code, side, x, t, t_end, dt, still_after, idx, lim_lo, lim_hi, box, fr,
                                    c0, v, radii, clear)
        if not bad:
            return x, t
        if exact is None or not exact(x, t).min() > clear:
            return None
        if t >= still_after and all(abs(x[i]) < REST for i in limits):
            return x, t
        x = x.copy()  # resumed on a copy: the state handed to ``exact`` stays as it was
