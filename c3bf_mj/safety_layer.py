"""The safety layer of one run: sensing, barrier rows, the CBF-QP (and the evasion), one tick at a time.

``SafetyLayer(scn, spec, model, field)`` is built once per run; ``tick(t, x, x_hat, u_ref)``
returns a :class:`TickRecord`, everything the layer saw and decided at that tick. The trace
stores the records (``Trace.store_rows``) and the summary, the recording, the figures and Table I
read them from there. Filter ``none`` is a pass-through (u* = clip(u_ref)) that still records
what the C3BF would have seen.

The rows come from the barriers' float paths (``scalar_terms``: plain floats, compiled in
``row_kernel`` for the built-in ones), the same whatever BLAS the CPU gets; when clip(u_ref) satisfies
every row by more than 1e-9 the QP is not solved. A barrier without a float path takes the
array path (``value_and_gradient`` / ``rows_from``). Either way ``_decide`` solves the QP.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from c3bf_mj.barriers import Barrier, BrakingBackup, CollisionCone, InputCoupling, ObstacleStates, Rows, SpeedLimits
from c3bf_mj.barriers.collision_cone import robot_cone_radius
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.evasion import Evasion
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.perception import ObstaclePerceiver
from c3bf_mj.robots import RobotSpec
from c3bf_mj import safety_filter
from c3bf_mj.safety_filter import FilterResult, SafetyFilter
from c3bf_mj.scenario import Scenario
from c3bf_mj.status import Status
from c3bf_mj.sums import matmul

BINDING = 1e-9  # a row with residual lg u* + b at or below this is active (binding or relaxed) at u*
COMPILED = True  # the float path through ``row_kernel`` where it applies (False: Python; tests, benchmarks)
_row_kernel = None  # the module, once a layer has loaded it


class TickRecord(NamedTuple):
    """One control tick of the safety layer; k obstacles, n states, m inputs. Arrays are read-only
    or fresh (nothing the layer changes later). NamedTuples here and below: made on every tick,
    they cost a third of frozen dataclasses."""

    t: float  # s
    x: np.ndarray  # (n,) true state
    x_hat: np.ndarray  # (n,) the estimate the layer filtered on
    u_ref: np.ndarray  # (m,) reference input
    u: np.ndarray  # (m,) u*, the filtered input sent to the actuators
    active: bool  # the QP changed clip(u_ref)
    status: Status
    slack: float  # largest row relaxation (0 unless infeasible)
    h: np.ndarray  # (k,) the obstacle barrier at x_hat against the measured obstacles (sensed or not)
    h_true: np.ndarray  # (k,) the same at the true state x against the true obstacles, on ticks with an
    #                     obstacle sensed when the estimate can differ from x (else = h)
    lg_norm: np.ndarray  # (k,) |Lg h|: 0 where the input cannot change h'
    sensed: np.ndarray  # (k,) bool, within the sensing radius (and known to the tracker)
    inside: np.ndarray  # (k,) bool, sensed and inside the cone's circle
    row_offset: np.ndarray  # (k,) b of each obstacle's QP row lg u + b >= 0; NaN: no row (not sensed, filter none)
    row_active: np.ndarray  # (k,) bool, the obstacle's row is active at u* (residual <= BINDING)
    limits_hold: bool  # on an active tick: the rows of the state alone (speed limits, input coupling) hold
    #                    at clip(u_ref), so the change of u is the obstacle rows' doing (True otherwise)
    apex: np.ndarray  # (2,) m, the cones' apex: the reference point of x_hat
    cone_r: np.ndarray  # (k,) m, each cone's radius as the filter used it; NaN for barriers without a cone
    v_rel: np.ndarray  # (k, 2) m/s, measured obstacle velocity minus the reference velocity of x_hat
    obstacle_c_hat: np.ndarray  # (k, 2) m, the measurement: centres the filter saw (= truth without a tracker)
    obstacle_cd_hat: np.ndarray  # (k, 2) m/s, their velocities
    obstacle_sigma: np.ndarray  # (k,) m, the tracker's position standard deviation (0: exact)
    filter_us: float  # µs, sensing + rows + QP wall time


def obstacle_barrier(scn: Scenario, spec: RobotSpec) -> Barrier:
    """The barrier that turns obstacles into rows for ``filter.type`` (C3BF values for ``none``)."""
    f = scn.filter
    if f.type in ("c3bf", "none"):
        inside = "brake" if f.type == "c3bf" and f.backup == "braking" else "hold"
        return CollisionCone(robot_cone_radius(spec, f.cone_radius), f.margin, f.gamma, inside=inside)
    from c3bf_mj.barriers import baselines

    return baselines.make(f, spec)


def backup_barrier(scn: Scenario, spec: RobotSpec, model: ControlModel) -> BrakingBackup | None:
    """The braking backup of ``filter.backup: braking`` for the C3BF (None otherwise: the
    baselines of Table I stay the paper's pure CBFs)."""
    f = scn.filter
    if f.type != "c3bf" or f.backup == "none":
        return None
    v = spec.footprint.vertices
    return BrakingBackup((v.min(axis=0), v.max(axis=0)), spec.footprint.radius, model.braking_deceleration,
                         f.margin, f.backup_gamma, reaction=1.0 / scn.control_hz)


def total_latency(scn: Scenario) -> float:
    """s: the latency the uncertainty margin covers, obstacle (tracker) + robot latency + actuation delay."""
    lat = scn.perception.robot.latency + scn.actuation.delay
    if scn.perception.obstacles.type == "tracker":
        lat += scn.perception.obstacles.latency
    return lat


def margin_grows(scn: Scenario) -> bool:
    """Whether ``filter.margin_policy: uncertainty`` can grow a radius: a tracker (sigma) or a latency.
    Without either, k sigma and closing speed x latency are both 0: the filter is the ``fixed`` one."""
    return scn.filter.margin_policy == "uncertainty" and (
        scn.perception.obstacles.type == "tracker" or total_latency(scn) > 0.0)


def inflate(obs: ObstacleStates, scn: Scenario, sigma: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray) -> ObstacleStates:
    """``filter.margin_policy: uncertainty``: every obstacle's radius grown by k sigma (m) plus its
    closing speed (m/s) times the total latency (s, ``total_latency``)."""
    lat = total_latency(scn)
    p = obs.c - p_ref
    closing = np.maximum(-np.einsum("ij,ij->i", p, obs.cd - v_ref) / np.maximum(np.linalg.norm(p, axis=1), 1e-9), 0.0)
    grown = obs.radius + scn.filter.margin_k * sigma + closing * lat
    return ObstacleStates(obs.c, obs.cd, obs.cdd, grown, obs.axes, obs.yaw)


class _Sensed(NamedTuple):
    """What ``SafetyLayer._sense`` found at one tick."""

    measured: ObstacleStates  # as perceived
    obs: ObstacleStates  # as the barrier sees them (radii grown by the margin policy)
    sensed: np.ndarray  # (k,) bool
    sigma: np.ndarray  # (k,) m
    kin: object  # model.kinematics(x_hat) on the Python float path, else None
    apex: np.ndarray  # (2,) m, the reference point of x_hat
    v_rel: np.ndarray  # (k, 2) m/s, each measured c' less the reference point's velocity
    engaged: bool | None = None  # a sensed obstacle has h < 0 (the screen's answer; None: not asked)


class _Decision(NamedTuple):
    """What one path of ``tick`` computed: the filter's result and the per-obstacle rows."""

    res: FilterResult
    h: np.ndarray
    lg_norm: np.ndarray
    inside: np.ndarray
    row_offset: np.ndarray
    row_active: np.ndarray
    limits_hold: bool = True


class SafetyLayer:
    """Sensing + barrier rows + QP (+ evasion with the braking backup) of one run.

    ``barrier`` replaces the obstacle barrier of ``filter.type``; ``estimated``: the robot's
    estimate can differ from its true state (noise or latency), so ``h_true`` is evaluated.
    """

    def __init__(self, scn: Scenario, spec: RobotSpec, model: ControlModel, field: ObstacleField,
                 barrier: Barrier | None = None, estimated: bool = False):
        self.scn, self.model, self.field, self.estimated = scn, model, field, estimated
        self.perceive = ObstaclePerceiver(field, scn.perception.obstacles, scn.seed)
        self.robust = margin_grows(scn)
        self.barrier = obstacle_barrier(scn, spec) if barrier is None else barrier
        self.backup = backup_barrier(scn, spec, model)
        self.dt = 1.0 / scn.control_hz
        self.evade = Evasion(spec, model, field, scn.filter.margin, self.dt) if self.backup else None
        # with the backup the speed limits (what the actuators can give) are relaxed last of all
        self.speed_rows = SpeedLimits(spec.speed_limits(), scn.filter.speed_gamma, level=2 if self.backup else 0)
        coupling = InputCoupling(model)  # the coupled-input diamond (no rows for a box)
        self.filtered = scn.filter.type != "none"
        self.k = k = len(field)
        max_rows = k * (2 if self.backup else 1) + 2 * len(spec.speed_limits()) + coupling.count
        self.qp = SafetyFilter(model.u_min, model.u_max, max_rows, scn.filter.infeasible, solver=scn.filter.solver)
        self.radius = scn.filter.sensing_radius
        # the barriers' float paths (same numbers as the array paths) when every barrier has one
        self.scalar = model.m == 2 and all(b is None or type(b).scalar_terms is not Barrier.scalar_terms
                                           for b in (self.barrier, self.backup))
        self.fixed = coupling.rows(model, None, 0.0)  # state-independent: built once per run
        self.fixed_tuples = _row_tuples(self.fixed)
        self._screen = None  # (row_kernel.screen, its run-constant arguments) where the kernel applies
        if self.scalar and COMPILED:
            global _row_kernel
            from c3bf_mj import row_kernel as _row_kernel  # Numba loads with the first run, not with the CLI

            self._screen = _row_kernel.layer_args(self)
            fx = self.fixed  # the levels of the speed rows (an upper and a lower per limit), then the fixed rows'
            self._head_levels = np.concatenate([np.full(2 * self.speed_rows.index.size, self.speed_rows.level,
                                                        dtype=np.int8), fx.level])
            self._fixed_block = np.vstack([fx.h, fx.lf, fx.lg.T, fx.gamma, fx.inside, fx.offset])  # as ``_row``
            self._levels: dict[int, np.ndarray] = {}  # the rows' levels by the count of sensed obstacles
        # the kernel senses too (``_sense``'s numbers) unless the margin policy grows the radii first
        self._fused = self._screen is not None and not self.robust
        self._cone_r = None  # the cone radii while they do not change (no margin policy)
        self._no_row = _frozen(np.full(k, np.nan))
        self._none = _frozen(np.zeros(k, dtype=bool))

    def tick(self, t: float, x: np.ndarray, x_hat: np.ndarray, u_ref: np.ndarray) -> TickRecord:
        """Sense the obstacles at t (s), build the rows at x_hat (n,), filter u_ref (m,)."""
        t0 = time.perf_counter()
        if self._fused:
            s, d = self._sensed_and_screened(t, x_hat, u_ref)
        else:
            s = self._sense(t, x_hat)
            if self.scalar:
                d = self._scalar(self.model, s.kin, s.obs, s.sensed, x_hat, u_ref, t)
            else:
                d = self._array(self.model, s.obs, s.sensed, x_hat, u_ref, t)
        if self.evade is not None and self.k and d.res.status != Status.EVASION:  # moving obstacles: a verified way out
            if d.res.status.infeasible or (s.engaged if s.engaged is not None else _engages(d.h, s.sensed)):
                engaged = np.full(self.k, True) if d.res.status.infeasible else np.asarray(d.h) < 0.0
                move = self.evade.guard(x_hat, t, d.res.u, s.obs, s.sensed, engaged)
                if move is not None:
                    d = d._replace(res=d.res._replace(u=move[0], active=True, status=Status.EVASION))
            else:
                self.evade.idle()  # the guard's first exit: no sensed obstacle engaged
        filter_us = (time.perf_counter() - t0) * 1e6
        h_true = d.h
        if self.estimated and self.k and s.sensed.any():  # the barrier on the truth, for the summary
            truth = s.measured if not self.perceive.tracking else self.field.states(t)
            h_true = self.barrier.value_and_gradient(self.model, x, t, truth)[0]
        res, obs = d.res, s.obs
        return TickRecord(
            t=t, x=x, x_hat=x_hat, u_ref=u_ref, u=res.u, active=res.active, status=res.status, slack=res.slack,
            h=d.h, h_true=h_true, lg_norm=d.lg_norm, sensed=s.sensed, inside=d.inside, row_offset=d.row_offset,
            row_active=d.row_active, limits_hold=d.limits_hold, apex=s.apex,
            cone_r=self._radii(obs), v_rel=s.v_rel, obstacle_c_hat=obs.c, obstacle_cd_hat=obs.cd,
            obstacle_sigma=s.sigma, filter_us=filter_us)

    def _sense(self, t: float, x_hat: np.ndarray) -> _Sensed:
        """The obstacles as the filter sees them at t: measured, within the sensing radius of the
        reference point of x_hat (and known to the tracker), grown by the margin policy."""
        model, perceive = self.model, self.perceive
        measured = obs = perceive(t)
        kin = None
        if self.scalar:  # the same numbers in plain floats (numpy costs more than the arithmetic here)
            kin = model.kinematics(x_hat)
            (px, py), p_ref, v_ref = kin.p, kin.p, kin.v
            if obs.count > CollisionCone.MANY:  # the same operations elementwise: the same floats
                dx, dy = obs.c[:, 0] - px, obs.c[:, 1] - py
                sensed = np.sqrt(dx * dx + dy * dy) <= self.radius
            else:
                sensed = np.array([math.sqrt((cx - px) * (cx - px) + (cy - py) * (cy - py)) <= self.radius
                                   for cx, cy in obs.c.tolist()], dtype=bool)
        else:
            p_ref, _ = model.reference_point(x_hat)
            v_ref = None
            sensed = np.linalg.norm(obs.c - p_ref, axis=1) <= self.radius
        if perceive.tracking:
            sensed &= perceive.known
        sigma = perceive.sigma.copy() if perceive.tracking else perceive.sigma
        if self.robust:
            p_ref, _ = model.reference_point(x_hat)
            v_ref = model.reference_velocity(x_hat)[0]
            obs = inflate(obs, self.scn, sigma, p_ref, v_ref)
        if v_ref is None:
            v_ref = model.reference_velocity(x_hat)[0]
        return _Sensed(measured, obs, sensed, sigma, kin, np.array(p_ref, dtype=float), obs.cd - np.asarray(v_ref))

    def _sensed_and_screened(self, t: float, x_hat: np.ndarray, u_ref: np.ndarray) -> tuple[_Sensed, _Decision]:
        """``_sense`` and then ``_scalar``, the sensing inside ``row_kernel.screen``: the same numbers
        (where no margin policy grows the radii)."""
        perceive = self.perceive
        obs = perceive(t)
        k = obs.count
        sensed, pv, v_rel = np.empty(k, dtype=bool), np.empty(7), np.empty((k, 2))
        d = self._screened(self.model, obs, sensed, x_hat, u_ref, t, (pv, v_rel))
        sigma = perceive.sigma.copy() if perceive.tracking else perceive.sigma
        return _Sensed(obs, obs, sensed, sigma, None, pv[:2], v_rel, pv[6] == 1.0), d

    def _radii(self, obs: ObstacleStates) -> np.ndarray:
        """Each cone's radius (k,) m (NaN without a cone); constant without a margin policy."""
        if self._cone_r is not None:
            return self._cone_r
        r = self.barrier.cone_radius(obs) if self.k else None
        r = self._no_row if r is None else _frozen(np.asarray(r, dtype=float))
        if not self.robust:
            self._cone_r = r
        return r

    def _scalar(self, model, kin, obs, sensed, x_hat, u_ref, t) -> _Decision:
        """The tick through the barriers' float paths: their rows in plain floats, the same whatever
        BLAS the CPU gets (numpy's ``@`` goes through BLAS, whose rounding differs by CPU). The
        compiled ``row_kernel`` decides first where it applies; the QP sees these rows when a row
        binds or is tight at clip(u_ref)."""
        if self._screen is not None:
            return self._screened(model, obs, sensed, x_hat, u_ref, t)
        k, barrier = obs.count, self.barrier
        h = lg_norm = self._no_row
        inside = self._none
        flags = sensed.tolist()
        if k:
            terms = barrier.scalar_terms(model, kin, obs)
            h = np.array([term[0] for term in terms])
            inside = np.array([term[3] and on for term, on in zip(terms, flags)], dtype=bool)
            lg_norm = np.array([math.hypot(*term[2]) for term in terms])
        if not self.filtered:
            return self._untouched(model.clip(u_ref), h, lg_norm, inside)
        rows = self.speed_rows.scalar_rows(model, kin) + self.fixed_tuples
        start = len(rows)
        index = [j for j, on in enumerate(flags) if on]
        if index:
            rows += barrier.scalar_rows(model, kin, obs, [terms[j] for j in index], index)
            if self.backup is not None:
                rows += self.backup.scalar_rows(model, kin, obs, self.backup.scalar_terms(model, kin, obs, index), index)
        qp = self.qp
        offsets = [r[1] + r[3] * r[0] for r in rows]
        if len(rows) <= qp.max_rows and qp.holds_at_clip(u_ref, [r[2] for r in rows], offsets):
            row_offset = self._no_row
            if index:
                per_obstacle = [math.nan] * k
                for j, b in zip(index, offsets[start:start + len(index)]):
                    per_obstacle[j] = b
                row_offset = np.array(per_obstacle)
            return self._held(qp.clip(u_ref), h, lg_norm, inside, row_offset)
        return self._decide(model, x_hat, u_ref, t, obs, sensed, h, lg_norm, inside, Rows.from_scalar(rows, model.m), start)

    def _screened(self, model, obs, sensed, x_hat, u_ref, t, sense=None) -> _Decision:
        """``_scalar`` through the compiled ``row_kernel.screen``: the same numbers. ``sense``: None, or
        (pv (7,), v_rel (k, 2)) for the kernel to sense into ``sensed`` (k,) and write those too."""
        screen, args = self._screen
        k = obs.count
        h, lg, lg_norm, inside, row_offset = np.empty(k), np.empty((k, 2)), np.empty(k), np.empty(k, dtype=bool), np.empty(k)
        rows = np.empty((7, self.qp.max_rows))
        pv, v_rel = (np.empty(7), np.empty((k, 2))) if sense is None else sense
        verdict = screen(x_hat, float(u_ref[0]), float(u_ref[1]), obs.c, obs.cd, obs.cdd, obs.radius, sensed,
                         h, lg, lg_norm, inside, row_offset, rows, -1.0 if sense is None else self.radius,
                         self.perceive.known, pv, v_rel, *args)  # lg_norm: CPython's hypot, as ``_scalar``
        if verdict == _row_kernel.UNFILTERED:
            return self._untouched(model.clip(u_ref), h, lg_norm, inside)
        if verdict == _row_kernel.HOLDS:  # clip(u_ref) = pv[4:6]: SafetyFilter.clip's floats
            return self._held(pv[4:6], h, lg_norm, inside, row_offset)
        near = int(np.count_nonzero(sensed))
        level = self._complete(rows, near)
        start = self._head_levels.size
        if verdict == _row_kernel.VIOLATED and self.qp.exact and self.qp._slack and safety_filter.COMPILED:
            t0 = time.perf_counter()
            out, active = np.empty(5), np.empty(k, dtype=bool)
            code = _row_kernel.decide(rows, level, float(u_ref[0]), float(u_ref[1]), args[1], self.qp._box_rows,
                                      self.qp.slack_weight, 2.0, start - self.fixed.count, start, sensed,
                                      self.evade is not None, out, active)
            if code != _row_kernel.PYTHON:  # settled compiled: _decide's result, float for float
                u0, u1, slack, hold, broken = out.tolist()
                res = FilterResult(np.array((u0, u1)), True, Status.SOLVED if code == _row_kernel.SOLVED else Status.SLACK,
                                   slack, (time.perf_counter() - t0) * 1e6)
                if broken:  # as _decide: a backup row is broken at u*, the evasion is asked
                    move = self.evade(x_hat, t, obs, sensed)
                    if move is not None:
                        res = res._replace(u=move[0], status=Status.EVASION)
                        active = self._row_active(sensed, self._kernel_rows(rows, level).slack_at(res.u), start)
                elif self.evade is not None:
                    self.evade.reset()
                # (the screen's row offsets are the cone rows' b, NaN where not sensed: _decide's row_offset)
                return _Decision(res, h, lg_norm, inside, row_offset, active, hold == 1.0)
        return self._decide(model, x_hat, u_ref, t, obs, sensed, h, lg_norm, inside, self._kernel_rows(rows, level),
                            start)

    def _complete(self, buf: np.ndarray, near: int) -> np.ndarray:
        """Fill the fixed rows into the kernel's buffer (7, R) of a tick with ``near`` obstacles sensed;
        returns the rows' levels (n,) int8 (read-only)."""
        head = self._head_levels.size
        buf[:, head - self.fixed.count:head] = self._fixed_block
        level = self._levels.get(near)
        if level is None:
            per = 2 if self.backup is not None else 1
            level = self._levels[near] = _frozen(np.concatenate([self._head_levels, np.zeros(near, dtype=np.int8),
                                                                 np.ones(near * (per - 1), dtype=np.int8)]))
        return level

    def _kernel_rows(self, buf: np.ndarray, level: np.ndarray) -> Rows:
        """The tick's rows from the kernel's buffer (7, R) (``row_kernel._row``, completed by ``_complete``),
        levels ``level``: those of ``Rows.from_scalar`` on the Python path, float for float."""
        h, lf, lg0, lg1, gamma, inside, offset = buf[:, :level.size]
        out = Rows(h, lf, np.column_stack((lg0, lg1)), gamma, inside == 1.0, level)
        out.__dict__["offset"] = offset  # lf + gamma h, as ``Rows.offset`` computes it
        return out

    def _held(self, u, h, lg_norm, inside, row_offset) -> _Decision:
        """Every row holds at u = clip(u_ref) (m,) by more than 1e-9: the QP does not act (and the evasion rests)."""
        if self.evade is not None:
            self.evade.reset()
        return self._untouched(u, h, lg_norm, inside, row_offset)

    def _untouched(self, u, h, lg_norm, inside, row_offset=None) -> _Decision:
        """The decision of a tick where the QP did not act: u (m,) = clip(u_ref); no row active."""
        return _Decision(FilterResult(u, False, Status.INACTIVE, 0.0, 0.0), h, lg_norm, inside,
                         self._no_row if row_offset is None else row_offset, self._none)

    def _array(self, model, obs, sensed, x_hat, u_ref, t) -> _Decision:
        """Barrier rows through ``value_and_gradient`` / ``rows_from`` (any barrier), then the QP."""
        k, barrier = obs.count, self.barrier
        h = lg_norm = self._no_row
        inside = self._none
        if k:
            h, dh_dx, dh_dt, inside_all = barrier.value_and_gradient(model, x_hat, t, obs)
            inside = inside_all & sensed
            lg_norm = np.linalg.norm(matmul(dh_dx, model.g(x_hat)), axis=1)
        if not self.filtered:
            return self._untouched(model.clip(u_ref), h, lg_norm, inside)
        parts = [self.speed_rows.rows(model, x_hat, t), self.fixed]
        start = parts[0].count + self.fixed.count
        if k and sensed.any():
            near = obs.subset(sensed)
            parts.append(barrier.rows_from(model, x_hat, near, h[sensed], dh_dx[sensed], dh_dt[sensed],
                                           inside_all[sensed]))
            if self.backup is not None:
                parts.append(self.backup.rows(model, x_hat, t, near))
        return self._decide(model, x_hat, u_ref, t, obs, sensed, h, lg_norm, inside, Rows.stack(parts, model.m), start)

    def _decide(self, model, x_hat, u_ref, t, obs, sensed, h, lg_norm, inside, stacked: Rows, start: int) -> _Decision:
        """The QP on ``stacked``: the speed rows, the fixed rows, then from ``start`` one barrier row per
        sensed obstacle (and after them the backup's); h, lg_norm, inside (k,) per obstacle."""
        res = self.qp.solve(u_ref, stacked, lambda: model.brake_input(x_hat, self.dt))  # only if the policy brakes
        near = int(np.count_nonzero(sensed)) if obs.count else 0
        slack = stacked.slack_at(res.u) if near or res.active else None  # each row's residual at u (k,)
        limits_hold = True
        if res.active:
            at_clip = stacked.slack_at(self.qp.clip(u_ref))
            speed = start - self.fixed.count
            limits_hold = bool(np.all(at_clip[:speed] >= 0.0) and np.all(at_clip[speed:start] >= -BINDING))
        if self.evade is not None and res.active and _backup_broken(stacked, slack):
            move = self.evade(x_hat, t, obs, sensed)
            if move is not None:
                res = res._replace(u=move[0], status=Status.EVASION)
                slack = stacked.slack_at(res.u)
        elif self.evade is not None:
            self.evade.reset()
        row_offset, row_active = self._no_row, self._none
        if near:
            row_offset = np.full(obs.count, np.nan)
            row_offset[sensed] = stacked.offset[start:start + near]
            row_active = self._row_active(sensed, slack, start)
        return _Decision(res, h, lg_norm, inside, row_offset, row_active, limits_hold)

    def _row_active(self, sensed: np.ndarray, slack: np.ndarray, start: int) -> np.ndarray:
        """(k,) bool: the sensed obstacles whose row (one each from ``start``, in order) has a residual
        ``slack`` at or below BINDING."""
        active = np.zeros(sensed.size, dtype=bool)
        active[sensed] = slack[start:start + int(np.count_nonzero(sensed))] <= BINDING
        return active


def _engages(h: np.ndarray, sensed: np.ndarray) -> bool:
    """Whether a sensed obstacle has h < 0 (the robot's velocity in its cone); h, sensed (k,)."""
    h = np.asarray(h, dtype=float)
    if h.size > CollisionCone.MANY:
        return bool((sensed & (h < 0.0)).any())
    return any(on and value < 0.0 for value, on in zip(h.tolist(), sensed.tolist()))


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _row_tuples(rows: Rows) -> list[tuple]:
    """Rows as the tuples of ``Rows.from_scalar``."""
    return list(zip(rows.h.tolist(), rows.lf.tolist(), map(tuple, rows.lg.tolist()), rows.gamma.tolist(),
                    rows.inside.tolist(), rows.level.tolist()))


def _backup_broken(rows: Rows, slack: np.ndarray) -> bool:
    """Whether an input with residuals ``slack`` (k,) (``rows.slack_at``) violates a braking-backup row (level 1)."""
    b = rows.level == 1
    return bool(b.any() and np.min(slack[b]) < -1e-9)
