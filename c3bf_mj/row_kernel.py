"""The safety layer's float path compiled with Numba: the same rows, the same floats.

On most ticks clip(u_ref) satisfies every row by more than 1e-9 and the QP does not bind. The
layer then needs each obstacle's barrier value h, its Lg h, the inside flag and the row's
offset, and the verdict that every row holds; on the other ticks, every row for the QP.
``screen`` computes these for the C3BF (with or without the braking backup) and the
speed-limit and coupling rows, on the three built-in control models. It runs the plain-float
functions the Python scalar path runs (each model's ``kinematics_floats``,
``collision_cone.cone_terms`` and ``closing_speed_terms``, ``braking.braking_terms``) and does the rest of ``SafetyLayer._scalar``'s arithmetic in the
same order, so it gives the same numbers (``tests/test_fast_paths.py`` checks it against the
Python path, float for float). Any other barrier or model keeps the Python path.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from c3bf_mj.barriers import braking, collision_cone
from c3bf_mj.barriers.braking import BrakingBackup, braking_column, braking_terms
from c3bf_mj.barriers.collision_cone import CollisionCone, closing_speed_terms, cone_lg, cone_terms
from c3bf_mj.dynamics import bicycle, point_mass, unicycle
from c3bf_mj.kernel_cache import drop_stale_cache
from c3bf_mj import qp2_kernel
from c3bf_mj.manoeuvre_kernel import _BICYCLE, _KINDS, _POINT_MASS, _UNICYCLE
from c3bf_mj.qp2_kernel import hypot

HOLDS, VIOLATED, UNDECIDED, UNFILTERED = 1, 0, -1, 2  # screen's verdicts

drop_stale_cache("row_kernel", (braking, collision_cone, bicycle, point_mass, unicycle, qp2_kernel, sys.modules[__name__]))
_compile = njit(cache=True)
_cone, _cone_lg, _closing = _compile(cone_terms), _compile(cone_lg), _compile(closing_speed_terms)
_braking, _braking_column = _compile(braking_terms), _compile(braking_column)
_unicycle_kin = _compile(unicycle.kinematics_floats)
_bicycle_kin = _compile(bicycle.kinematics_floats)
_pm_kin = _compile(point_mass.kinematics_floats)


def layer_args(layer) -> tuple | None:
    """(screen, its run-constant arguments) for a ``SafetyLayer``, or None when its model, obstacle
    barrier or backup is not one the kernel computes (then the Python path runs). ``screen(x, r0,
    r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r, known, pv, v_rel, *args)`` is the
    float path of one tick: x (n,) the estimate, u_ref = (r0, r1), obstacles c, cd, cdd (k, 2), bounding
    radii rad (k,), sensed (k,) bool. With sense_r >= 0 (m) it first writes sensed itself, as
    ``SafetyLayer._sense``: within sense_r of the reference point, and ``known`` (k,) bool. It writes
    pv (7,): the reference point (2,) m, its velocity (2,) m/s, clip(u_ref) to the box (2,) and 1.0 where a
    sensed obstacle has h < 0 (the guard wakes), else 0.0; v_rel (k, 2),
    each c' less that velocity; h (k,), Lg h (k, 2), its norm (k,), inside (k,) bool (and sensed), the row
    offsets (k,), NaN where not sensed, and every row of the tick into rows (7, R) (see ``_row``;
    the fixed rows' places left to the caller), and returns the verdict. Only the verdict is returned:
    boxing an array calls back into Python, where a signal's handler could raise inside the
    compiled code (a SystemError instead of the interruption)."""
    model, cone, backup = layer.model, layer.barrier, layer.backup
    kind = _KINDS.get(type(model))
    if kind is None or model.m != 2 or type(cone) is not CollisionCone or (
            backup is not None and type(backup) is not BrakingBackup):
        return None
    mparam = model.l if kind == _UNICYCLE else model.l_r if kind == _BICYCLE else model.heading
    cone_p = np.array([cone.robot_radius, cone.margin, cone.inside_eps**2, cone.velocity_eps**2, cone.gamma,
                       cone.inside_gamma])
    backup_p, ti, wi = np.zeros(11), -1, -1
    if backup is not None:
        ti = -1 if model.theta_index is None else int(model.theta_index)
        wi = -1 if model.yaw_rate_index is None else int(model.yaw_rate_index)
        yb = model.yaw_braking if wi >= 0 else 0.0
        backup_p = np.array([*backup.lo.tolist(), *backup.hi.tolist(), backup.rho_r, backup.margin, backup.eps**2,
                             backup.decel, backup.reaction, backup.gamma, yb])
    speed = layer.speed_rows
    fixed = layer.fixed_tuples
    fixed_lg = np.array([r[2] for r in fixed], dtype=float).reshape(len(fixed), 2)
    fixed_b = np.array([r[1] + r[3] * r[0] for r in fixed], dtype=float)  # = lf + gamma h, as ``_scalar``
    (lo0, hi0), (lo1, hi1) = layer.qp._box
    args = (float(mparam), np.array([lo0, hi0, lo1, hi1]), cone_p, cone.inside == "brake", backup is not None,
            backup_p, ti, wi, np.array(speed._index, dtype=np.int64), np.array(speed._lo), np.array(speed._hi),
            speed.gamma, fixed_lg, fixed_b, layer.filtered)
    return _ENTRIES[kind], args


# one entry per model, so that a run compiles (or loads) only its own model's kernel
@njit(cache=True)
def _screen_unicycle(x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r, known, pv, v_rel, l, *args):
    return _screen(_unicycle_kin(x, l), x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r,
                   known, pv, v_rel, *args)


@njit(cache=True)
def _screen_bicycle(x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r, known, pv, v_rel, l_r, *args):
    return _screen(_bicycle_kin(x, l_r), x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r,
                   known, pv, v_rel, *args)


@njit(cache=True)
def _screen_point_mass(x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r, known, pv, v_rel, heading, *args):
    return _screen(_pm_kin(x, heading), x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r,
                   known, pv, v_rel, *args)


_ENTRIES = {_UNICYCLE: _screen_unicycle, _BICYCLE: _screen_bicycle, _POINT_MASS: _screen_point_mass}


@njit(cache=True)
def _dot(a, b):
    """sum(map(mul, a, b)) of two float tuples: sequential from 0."""
    acc = 0.0
    for j in range(len(a)):
        acc += a[j] * b[j]
    return acc


@njit(cache=True)
def _screen(kin, x, r0, r1, c, cd, cdd, rad, sensed, h, lg, lgn, inside, offset, rows, sense_r, known, pv, v_rel, box,
            cone_p, brake_inside, backup_on, backup_p, ti, wi, speed_index, speed_lo, speed_hi, speed_gamma, fixed_lg,
            fixed_b, filtered):
    p, Jp, v, Jv, vt, Jvt, f, g, pose = kin
    px, py = p
    vx, vy = v
    Jp0, Jp1 = Jp
    Jv0, Jv1 = Jv
    g0, g1 = g
    k = c.shape[0]
    lo0, hi0, lo1, hi1 = box[0], box[1], box[2], box[3]
    u0 = lo0 if r0 < lo0 else (hi0 if r0 > hi0 else r0)  # clip(u_ref): SafetyFilter.clip's min(max())
    u1 = lo1 if r1 < lo1 else (hi1 if r1 > hi1 else r1)
    pv[0], pv[1], pv[2], pv[3], pv[4], pv[5] = px, py, vx, vy, u0, u1
    for i in range(k):
        v_rel[i, 0], v_rel[i, 1] = cd[i, 0] - vx, cd[i, 1] - vy
        if sense_r >= 0.0:  # SafetyLayer._sense: the distance in the same operations
            dx, dy = c[i, 0] - px, c[i, 1] - py
            sensed[i] = math.sqrt(dx * dx + dy * dy) <= sense_r and known[i]
    # the cone (CollisionCone.scalar_terms) for every obstacle
    rr, mg, ie2, ve2, gamma, inside_gamma = cone_p[0], cone_p[1], cone_p[2], cone_p[3], cone_p[4], cone_p[5]
    pf0, pf1, vf0, vf1 = _dot(Jp0, f), _dot(Jp1, f), _dot(Jv0, f), _dot(Jv1, f)
    a0, b0, c0, d0 = _dot(Jp0, g0), _dot(Jp1, g0), _dot(Jv0, g0), _dot(Jv1, g0)
    a1, b1, c1, d1 = _dot(Jp0, g1), _dot(Jp1, g1), _dot(Jv0, g1), _dot(Jv1, g1)
    cone_in = np.zeros(k, dtype=np.bool_)
    lf = np.empty(k)
    engaged = False
    for i in range(k):
        hi, lfi, dp0, dp1, dv0, dv1, ins = _cone(px, py, vx, vy, pf0, pf1, vf0, vf1, c[i, 0], c[i, 1], cd[i, 0],
                                                 cd[i, 1], cdd[i, 0], cdd[i, 1], rad[i] + rr + mg, ie2, ve2)
        h[i], lf[i], cone_in[i], offset[i] = hi, lfi, ins, np.nan
        lg[i, 0] = _cone_lg(dp0, dp1, dv0, dv1, a0, b0, c0, d0)
        lg[i, 1] = _cone_lg(dp0, dp1, dv0, dv1, a1, b1, c1, d1)
        lgn[i] = hypot(lg[i, 0], lg[i, 1])  # |Lg h|, CPython's math.hypot
        inside[i] = ins and sensed[i]
        engaged = engaged or (sensed[i] and hi < 0.0)
    pv[6] = 1.0 if engaged else 0.0
    if not filtered:
        return UNFILTERED
    # the residuals of SafetyFilter.holds_at_clip at clip(u_ref), in the rows' order: speed limits
    # (upper, then lower), the fixed rows, the sensed obstacles' cones, then their backups
    total, worst, nr = 0.0, np.inf, 0
    for j in range(speed_index.size):  # SpeedLimits.scalar_rows: hi - x_i >= 0
        i = speed_index[j]
        b = (-f[i] + 0.0) + speed_gamma * (speed_hi[j] - x[i])
        res = -g0[i] * u0 + -g1[i] * u1 + b
        _row(rows, nr, speed_hi[j] - x[i], -f[i] + 0.0, -g0[i], -g1[i], speed_gamma, False, b)
        nr += 1
        total += res
        worst = res if res < worst else worst
    for j in range(speed_index.size):  # x_i - lo >= 0
        i = speed_index[j]
        b = (f[i] + 0.0) + speed_gamma * (x[i] - speed_lo[j])
        res = (g0[i] + 0.0) * u0 + (g1[i] + 0.0) * u1 + b
        _row(rows, nr, x[i] - speed_lo[j], f[i] + 0.0, g0[i] + 0.0, g1[i] + 0.0, speed_gamma, False, b)
        nr += 1
        total += res
        worst = res if res < worst else worst
    for j in range(fixed_b.size):  # the fixed rows (constants: the layer fills them in)
        res = fixed_lg[j, 0] * u0 + fixed_lg[j, 1] * u1 + fixed_b[j]
        total += res
        worst = res if res < worst else worst
    nr += fixed_b.size
    for i in range(k):
        if not sensed[i]:
            continue
        if brake_inside and cone_in[i]:  # the closing-speed row replaces the held cone row
            hin, dp0, dp1, dv0, dv1 = _closing(px, py, vx, vy, c[i, 0], c[i, 1], cd[i, 0], cd[i, 1])
            dh = np.empty(len(f))
            for j in range(len(f)):
                dh[j] = -(dp0 * Jp0[j] + dp1 * Jp1[j]) - (dv0 * Jv0[j] + dv1 * Jv1[j])
            lfi = _dot_array(dh, f) + (dp0 * cd[i, 0] + dp1 * cd[i, 1] + (dv0 * cdd[i, 0] + dv1 * cdd[i, 1]))
            b = lfi + inside_gamma * hin
            lg0, lg1 = _dot_array(dh, g0), _dot_array(dh, g1)
            res = lg0 * u0 + lg1 * u1 + b
            _row(rows, nr, hin, lfi, lg0, lg1, inside_gamma, True, b)
        else:
            b = lf[i] + gamma * h[i]
            res = lg[i, 0] * u0 + lg[i, 1] * u1 + b
            _row(rows, nr, h[i], lf[i], lg[i, 0], lg[i, 1], gamma, cone_in[i], b)
        offset[i] = b
        nr += 1
        total += res
        worst = res if res < worst else worst
    if backup_on:  # BrakingBackup.scalar_terms for the sensed obstacles
        blo0, blo1, bhi0, bhi1, rho_r, bmargin, eps2, decel, tau, bgamma, yb = (
            backup_p[0], backup_p[1], backup_p[2], backup_p[3], backup_p[4], backup_p[5], backup_p[6], backup_p[7],
            backup_p[8], backup_p[9], backup_p[10])
        th = pose[2]
        cth, sth = math.cos(th), math.sin(th)
        vt0, vt1 = vt
        Jt0, Jt1 = Jvt
        w = math.sqrt(vt0 * vt0 + vt1 * vt1 + eps2)
        stop = w / (2.0 * decel) + tau
        n = len(f)
        dw = np.empty(n)
        for j in range(n):
            dw[j] = (vt0 * Jt0[j] + vt1 * Jt1[j]) / w
        om = w_om = stop_r = 0.0
        if wi >= 0:
            om = x[wi]
            w_om = math.sqrt(om * om + eps2)
            stop_r = w_om / (2.0 * yb) + tau
        proj = np.empty((3, 7))  # (Jvt0 col, Jvt1 col, dw col, col[0], col[1], col[ti], col[wi]) for f, g0, g1
        for q in range(3):
            col = f if q == 0 else (g0 if q == 1 else g1)
            proj[q, 0], proj[q, 1], proj[q, 2] = _dot(Jt0, col), _dot(Jt1, col), _dot_array(dw, col)
            proj[q, 3], proj[q, 4] = col[0], col[1]
            proj[q, 5] = 0.0 if ti < 0 else col[ti]
            proj[q, 6] = 0.0 if wi < 0 else col[wi]
        for i in range(k):
            if not sensed[i]:
                continue
            hb, s0, s1, s_th, s_om, ks, kw, n0, n1, hc0, hc1, b_in = _braking(
                cth, sth, pose[0], pose[1], c[i, 0], c[i, 1], rad[i], blo0, blo1, bhi0, bhi1, rho_r, bmargin, vt0,
                vt1, eps2, stop, decel, ti >= 0, wi >= 0, om, w_om, yb, stop_r)
            parts = (s0, s1, s_th, s_om, ks, kw, n0, n1)
            lfg0, lfg1, lfg2 = _column(parts, proj, 0), _column(parts, proj, 1), _column(parts, proj, 2)
            lfb = lfg0 + (hc0 * cd[i, 0] + hc1 * cd[i, 1])
            b = lfb + bgamma * hb
            res = lfg1 * u0 + lfg2 * u1 + b
            _row(rows, nr, hb, lfb, lfg1, lfg2, bgamma, b_in, b)
            nr += 1
            total += res
            worst = res if res < worst else worst
    if nr == 0:
        worst = 1.0
    if not math.isfinite(r0 + r1 + total) or (-1e-9 <= worst and worst <= 1e-9):
        return UNDECIDED
    return HOLDS if worst > 0.0 else VIOLATED


@njit(cache=True)
def _row(rows, n, h, lf, lg0, lg1, gamma, inside, offset):
    """Row n of ``rows`` (7, R), one field per line: h, lf, Lg h (2), gamma, inside (1.0 / 0.0),
    offset = lf + gamma h."""
    rows[0, n], rows[1, n], rows[2, n], rows[3, n] = h, lf, lg0, lg1
    rows[4, n], rows[5, n], rows[6, n] = gamma, 1.0 if inside else 0.0, offset


@njit(cache=True)
def _column(parts, proj, q):
    """``braking_column`` of the column whose projections are proj[q] (f, then the inputs)."""
    s0, s1, s_th, s_om, ks, kw, n0, n1 = parts
    return _braking_column(s0, s1, s_th, s_om, ks, kw, n0, n1, proj[q, 0], proj[q, 1], proj[q, 2], proj[q, 3],
                           proj[q, 4], proj[q, 5], proj[q, 6])


@njit(cache=True)
def _dot_array(a, b):
    """sum(map(mul, a, b)) with a an array: sequential from 0."""
    acc = 0.0
    for j in range(a.size):
        acc += a[j] * b[j]
    return acc


#: ``decide``'s answers: qp2_kernel's, or the Python steps decide
SOLVED, SLACK, PYTHON = qp2_kernel.SOLVED, qp2_kernel.SLACK, -1
_relaxed, _pymin, _pymax = qp2_kernel.relaxed, qp2_kernel._pymin, qp2_kernel._pymax


@njit(cache=True)
def decide(rows, level, r0, r1, box, E, w, two, speed, start, sensed, evading, out, active):
    """``SafetyLayer._decide`` of a tick whose ``screen`` found a row violated at clip(u_ref), for exact2
    with the slack policy: rows (7, R) as ``screen`` and the layer leave them (the first ``level.size``
    columns; ``level`` (n,) int8), u_ref = (r0, r1), ``box`` (lo0, hi0, lo1, hi1) and E its rows
    (``qp2.box_rows``), w the slack weight, ``two`` = 2.0 (see ``qp2_kernel._value``). Rows
    ``[:speed]`` are the speed limits, ``[speed:start]`` the fixed rows, then one cone row per obstacle
    ``sensed`` (k,) bool, in order. SOLVED or SLACK (``qp2_kernel.relaxed``'s) with out = (u0, u1, slack,
    limits_hold, broken) and ``active`` (k,) bool: the sensed obstacles whose cone row binds at u; broken is
    1.0 where, with the evasion on (``evading``), a backup row (level 1) is broken at u (then ``_decide``
    asks the evasion), else 0.0. PYTHON where the QP is not settled here (the filter's pre-check does not
    find the tick active, relaxed is UNDECIDED): the Python steps then decide the tick afresh. The same
    floats and decisions as ``SafetyFilter.solve`` and ``_decide``."""
    n = level.size
    off = rows[6, :n]
    lo0, hi0, lo1, hi1 = box[0], box[1], box[2], box[3]
    u0 = lo0 if r0 < lo0 else (hi0 if r0 > hi0 else r0)  # SafetyFilter.solve's pre-check
    u1 = lo1 if r1 < lo1 else (hi1 if r1 > hi1 else r1)
    total, worst = 0.0, 1.0
    for j in range(n):
        res = rows[2, j] * u0 + rows[3, j] * u1 + off[j]
        total += res
        worst = res if (j == 0 or res < worst) else worst
    if not math.isfinite(r0 + r1 + total) or (-1e-9 <= worst and worst <= 1e-9) or worst > 0.0:
        return PYTHON
    lg = np.empty((n, 2))
    for j in range(n):
        lg[j, 0], lg[j, 1] = rows[2, j], rows[3, j]
    code, v0, v1, slack = _relaxed(r0, r1, lg, rows[1, :n].copy(), rows[4, :n].copy(), rows[0, :n].copy(),
                                   off.copy(), level, E, w, two)
    if code != SOLVED and code != SLACK:
        return PYTHON
    c0, c1 = _pymin(_pymax(r0, lo0), hi0), _pymin(_pymax(r1, lo1), hi1)  # SafetyFilter.clip
    hold, broken, nan = True, False, False
    binding = np.empty(n, dtype=np.bool_)
    for j in range(n):
        at_u = lg[j, 0] * v0 + lg[j, 1] * v1 + off[j]  # Rows.slack_at
        at_clip = lg[j, 0] * c0 + lg[j, 1] * c1 + off[j]
        if j < speed:
            hold = hold and at_clip >= 0.0
        elif j < start:
            hold = hold and at_clip >= -1e-9  # BINDING
        binding[j] = at_u <= 1e-9
        if level[j] == 1:
            nan = nan or at_u != at_u
            broken = broken or at_u < -1e-9
    j = start
    for i in range(sensed.size):
        active[i] = sensed[i] and binding[j]
        j += sensed[i]
    out[0], out[1], out[2], out[3] = v0, v1, slack, 1.0 if hold else 0.0
    out[4] = 1.0 if evading and broken and not nan else 0.0  # (np.min of residuals with a NaN is NaN: not broken)
    return code


def warm() -> None:
    """Compile (or load from the cache) the kernel of each built-in robot: one tick each, with the
    obstacle arrays read-only, as ``ObstacleField.states`` and the tracker give them; and ``decide``."""
    from c3bf_mj.robots import ROBOT_KINDS
    from c3bf_mj.safety_layer import SafetyLayer
    from c3bf_mj.scenario import parse_scenario

    for robot in sorted(ROBOT_KINDS):
        scn = parse_scenario({
            "name": "warm", "robot": robot, "duration": 1.0, "reference": {"type": "velocity_p", "v_des": 1.0},
            "obstacles": [{"name": "o", "shape": {"type": "circle", "radius": 0.1},
                           "motion": {"type": "static", "position": [2.0, 0.0]}}]}, "warm")
        spec = scn.robot_spec()
        model = spec.control_model()
        layer = SafetyLayer(scn, spec, model, scn.obstacle_field())
        if layer._screen is not None:
            obs = scn.obstacle_field().states(0.0)
            screen, args = layer._screen
            screen(np.zeros(model.n), 0.0, 0.0, obs.c, obs.cd, obs.cdd, obs.radius, np.ones(1, dtype=bool),
                   np.empty(1), np.empty((1, 2)), np.empty(1), np.empty(1, dtype=bool), np.empty(1),
                   np.empty((7, layer.qp.max_rows)), -1.0, np.ones(1, dtype=bool), np.empty(7), np.empty((1, 2)),
                   *args)
    from c3bf_mj.qp2 import box_rows

    rows, level = np.zeros((7, 4)), np.zeros(1, dtype=np.int8)
    rows[2, 0], rows[6, 0] = 1.0, -5.0  # u0 - 5 >= 0, violated in the box [-1, 1]^2
    level.setflags(write=False)  # as the layer keeps them
    decide(rows, level, 0.0, 0.0, np.array([-1.0, 1.0, -1.0, 1.0]), box_rows(-1.0, 1.0, -1.0, 1.0), 1e6, 2.0, 0, 0,
           np.ones(1, dtype=bool), True, np.empty(5), np.empty(1, dtype=bool))
