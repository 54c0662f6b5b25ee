"""``manoeuvres.clear_until``'s rollout compiled with Numba: the same steps, the same floats.

The guard and the evasion roll manoeuvres out for seconds ahead, several times a tick; in traffic
that was most of a run's time (the car in 8-obstacle traffic: 86 %, 450 RK4 steps a tick in
Python). This kernel takes the same steps: the models' own ``step_floats`` and input functions
(``dynamics/*.py``, plain-float Python that Numba compiles as it is), the speed limits, the
fixed-point and at-rest stops of ``manoeuvres.rollout``, and the clearance of
``manoeuvres.footprint_clearance`` written out per obstacle (the same operations). It stops at
the first step that does not clear, where ``clear_until`` asks ``exact`` (if given) in Python and
resumes from that step. Obstacles must move at constant velocity or stand still
(``ObstacleField.linear_motion``): the guard's extrapolated fields always do, a scene with
waypoint motions takes the Python path, as does a control model without a kernel here (a
registered robot's own model). ``tests/test_fast_paths.py`` checks kernel and Python path agree.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from c3bf_mj import manoeuvres
from c3bf_mj.dynamics import base, bicycle, point_mass, unicycle
from c3bf_mj.dynamics.base import ControlModel
from c3bf_mj.kernel_cache import drop_stale_cache

REST = manoeuvres.REST  # m/s (and rad/s): at rest (a constant of the compiled code)
# With row_kernel, the one place outside vehicles/ that selects by control model (tests/test_vehicles.py exempts both):
# compiled code cannot call a model object, and the alternatives cost more than they save (a
# function-typed argument: 55 µs a call to unbox; a dispatcher argument: never cached, 5-8 s of compiling a process)
_UNICYCLE, _BICYCLE, _POINT_MASS = 0, 1, 2
_BRAKE, _TURN, _SWERVE = 0, 1, 2
_KINDS = {unicycle.Unicycle: _UNICYCLE, bicycle.Bicycle: _BICYCLE, point_mass.PointMass: _POINT_MASS}


drop_stale_cache("manoeuvre_kernel", (base, bicycle, point_mass, unicycle, manoeuvres, sys.modules[__name__]))
_compile = njit(cache=True)
_unicycle_step, _unicycle_brake = _compile(unicycle.step_floats), _compile(unicycle.brake_floats)
_bicycle_step, _bicycle_brake = _compile(bicycle.step_floats), _compile(bicycle.brake_floats)
_pm_step, _pm_brake = _compile(point_mass.step_floats), _compile(point_mass.brake_floats)
_pm_turn, _pm_swerve = _compile(point_mass.turn_floats), _compile(point_mass.swerve_floats)
_turn, _swerve = _compile(base.turn_floats), _compile(base.swerve_floats)


def model_args(model: ControlModel) -> tuple | None:
    """(kind, (lo0, lo1), (hi0, hi1), coupled, params (3,), theta index or -1, heading) for the
    kernel, or None when ``model`` is not exactly one of the compiled models."""
    kind = _KINDS.get(type(model))
    if kind is None:
        return None
    if kind == _BICYCLE:
        params = (model.l_r, 0.0, 0.0)
    elif kind == _POINT_MASS:
        params = (*model._e_floats, model._u_top)
    else:
        params = (0.0, 0.0, 0.0)
    theta = -1 if model.theta_index is None else int(model.theta_index)
    return kind, model._lo, model._hi, bool(model.coupled), params, theta, float(model.pose(np.zeros(model.n))[2])


def manoeuvre_code(name: str) -> tuple[int, float]:
    """(input code, side) of a manoeuvre name of ``manoeuvres.NAMES``."""
    side = 1.0 if name.endswith("_left") else -1.0
    return (_BRAKE if name == "brake" else _SWERVE if name.startswith("swerve") else _TURN), side


@njit(cache=True)
def _inputs(kind, code, side, x, dt, lo, hi, coupled, params):
    if kind == _POINT_MASS:
        e = (params[0], params[1])
        if code == _BRAKE:
            return _pm_brake(x, dt, lo, hi)
        if code == _TURN:
            return _pm_turn(x, dt, side, lo, hi, e, params[2])
        return _pm_swerve(side, lo, hi, e, params[2])
    if code == _SWERVE:
        return _swerve(side, lo, hi)
    if kind == _UNICYCLE:
        u = _unicycle_brake(x, dt, lo, hi, coupled)
    else:
        u = _bicycle_brake(x, dt, lo, hi)
    if code == _TURN:
        return _turn(u, side, lo, hi, coupled)
    return u


@njit(cache=True)
def _step(kind, x, u, dt, params):
    """x (n,) one step on, in place."""
    if kind == _UNICYCLE:
        r5 = _unicycle_step(x, u, dt)
        for j in range(5):
            x[j] = r5[j]
    elif kind == _BICYCLE:
        rb = _bicycle_step(x, u, dt, params[0])
        for j in range(4):
            x[j] = rb[j]
    else:
        rp = _pm_step(x, u, dt)
        for j in range(4):
            x[j] = rp[j]


@njit(cache=True)
def clear_until(kind, lo, hi, coupled, params, theta, heading, code, side, x, t, t_end, dt, still_after,
                lim_idx, lim_lo, lim_hi, box, fp_radius, c0, vel, radii, clear):
    """(bad, t): the manoeuvre (code, side) from (x (n,), t) at the control period dt (s) until
    t_end, at rest after still_after, or (bad True) the first step whose clearance to the obstacles
    (centres c0 + vel t (k, 2) m, radii (k,)) is <= clear (m); x (in place) and t are that step or
    the last. lim_*: the speed limits (index, lo, hi); box: the footprint's (lo0, lo1, hi0, hi1) m.
    Only scalars are returned: boxing an array calls back into Python, where a signal's handler
    could raise inside the compiled code (a SystemError instead of the interruption)."""
    before = np.empty_like(x)
    fixed = False
    lo0, lo1, hi0, hi1 = box
    while t < t_end - 1e-9:
        if not fixed:  # a fixed point (inputs and step depend on x alone) is not stepped again
            before[:] = x
            u = _inputs(kind, code, side, x, dt, lo, hi, coupled, params)
            _step(kind, x, u, dt, params)
            for j in range(lim_idx.size):  # min(max(v, lo), hi), as rollout
                v = x[lim_idx[j]]
                v = lim_lo[j] if lim_lo[j] > v else v
                x[lim_idx[j]] = lim_hi[j] if lim_hi[j] < v else v
            fixed = True
            for j in range(x.size):
                if x[j] != before[j]:
                    fixed = False
        t += dt
        th = x[theta] if theta >= 0 else heading
        c, s = math.cos(th), math.sin(th)
        worst, nan = math.inf, False
        for i in range(radii.size):  # footprint_clearance, obstacle by obstacle
            rx = (c0[i, 0] + vel[i, 0] * t) - x[0]
            ry = (c0[i, 1] + vel[i, 1] * t) - x[1]
            b0 = c * rx + s * ry
            b1 = -s * rx + c * ry
            q0 = hi0 if hi0 < (lo0 if lo0 > b0 else b0) else (lo0 if lo0 > b0 else b0)
            q1 = hi1 if hi1 < (lo1 if lo1 > b1 else b1) else (lo1 if lo1 > b1 else b1)
            d0, d1 = b0 - q0, b1 - q1
            out = math.sqrt(d0 * d0 + d1 * d1)
            e0, e1 = min(b0 - lo0, hi0 - b0), min(b1 - lo1, hi1 - b1)
            depth = min(e0, e1)
            d = (out if out > 0.0 else -depth) - radii[i] - fp_radius
            if d != d:
                nan = True
            elif d < worst:
                worst = d
        if not nan and worst <= clear:
            return True, t
        if t >= still_after:
            rest = True
            for j in range(lim_idx.size):
                if not abs(x[lim_idx[j]]) < REST:
                    rest = False
            if rest:
                return False, t
    return False, t


def warm() -> None:
    """Compile (or load) the kernel now: one short rollout, through ``manoeuvres.clear_until``."""
    from c3bf_mj.manoeuvres import clear_until
    from c3bf_mj.obstacles import Circle, ConstantVelocity, Obstacle, ObstacleField
    from c3bf_mj.robots import load_robot

    spec = load_robot("point_mass")
    field = ObstacleField([Obstacle("o", Circle(0.1), ConstantVelocity((2.0, 0.0), (0.0, 0.1)))])
    clear_until(spec, spec.control_model(), field, "brake", np.zeros(4), 0.0, 0.1, 0.05)
