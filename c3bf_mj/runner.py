"""The closed loop: estimate -> reference -> barrier rows -> CBF-QP -> plant.

``run(scenario)`` returns a :class:`RunResult` (the trace and the summary);
``ResultFolder`` (c3bf_mj/result_folder.py, re-exported here) puts ``summary.json``,
``trace.npz`` (and the recording) under ``results/<name>/`` atomically.
"""

from __future__ import annotations

import functools
import math
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from importlib import metadata

import numpy as np

from c3bf_mj.barriers import Barrier, BrakingBackup, CollisionCone, InputCoupling, ObstacleStates, Rows, SpeedLimits
from c3bf_mj.barriers.collision_cone import robot_cone_radius
from c3bf_mj.controllers import CubicPath, LaneKeeping, Stanley, VelocityP
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.errors import StateError
from c3bf_mj.evasion import Evasion
from c3bf_mj.oracle import judge_contact
from c3bf_mj.perception import DelayLine, ObstaclePerceiver
from c3bf_mj import metrics
from c3bf_mj.metrics import quantiles_us
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.plants import KinematicPlant, Plant
from c3bf_mj.result_folder import ResultFolder, scenario_yaml  # noqa: F401  (re-exported)
from c3bf_mj.robots import RobotSpec, load_robot
from c3bf_mj.safety_filter import FilterResult, SafetyFilter
from c3bf_mj.scenario import Scenario
from c3bf_mj.signals import describe
from c3bf_mj.status import INFEASIBLE, Status
from c3bf_mj.trace import Trace

#: summary fields that depend on the machine's speed, not on the scenario
TIMING_FIELDS = ("solve_us", "realtime_factor", "wall_s")


@dataclass(frozen=True)
class RunResult:
    scenario: Scenario
    trace: Trace
    summary: dict
    error: BaseException | None = None  # what ended the loop early, if anything


def initial_state(scn: Scenario, spec: RobotSpec) -> np.ndarray:
    i = scn.initial
    if spec.kind == "unicycle":
        return np.array([i.x, i.y, i.theta, i.v, i.omega])
    if spec.kind == "bicycle":
        return np.array([i.x, i.y, i.theta, i.v])
    return np.array([i.x, i.y, i.v * np.cos(i.theta), i.v * np.sin(i.theta)])


def make_controller(scn: Scenario, model: ControlModel):
    ref = scn.reference
    if ref.type == "velocity_p":
        return VelocityP(model, ref.v_des, ref.k1, ref.k2)
    if ref.type == "lane_keeping":
        return LaneKeeping(model, ref, length=max(ref.v_des * scn.duration, 1.0))
    return Stanley(model, CubicPath(ref.path.points), ref.v_des, ref.k, ref.k_soft, ref.k1)


def make_plant(scn: Scenario, spec: RobotSpec, model: ControlModel, x0: np.ndarray,
               field: ObstacleField | None = None) -> Plant:
    """The scenario's plant from x0 (n,); ``field``: the run's obstacles (built from scn if None)."""
    field = scn.obstacle_field() if field is None else field
    if scn.plant == "kinematic":
        return KinematicPlant(model, x0, spec, field)
    from c3bf_mj.plants.mujoco import MujocoPlant

    return MujocoPlant(scn, spec, model, x0, field)


class Estimator:
    """x_hat = x(t - latency) + Gaussian noise on position, heading and velocities (seeded);
    ``perception.robot`` (or the older ``noise``) of the scenario."""

    def __init__(self, scn: Scenario, model: ControlModel, x0: np.ndarray):
        spec, n = scn.robot_perception, model.n
        std = np.full(n, spec.velocity_std)
        std[:2] = spec.position_std
        if model.theta_index is not None:
            std[model.theta_index] = spec.heading_std
        self.std = std
        self.rng = np.random.default_rng(scn.seed)
        self.noisy = bool(np.any(std > 0))
        self.delay = DelayLine(scn.delay_ticks(spec.latency), x0)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = self.delay.push(x)
        return x + self.std * self.rng.standard_normal(x.size) if self.noisy else x.copy()


def inflate(obs: ObstacleStates, scn: Scenario, sigma: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray) -> ObstacleStates:
    """``filter.margin_policy: uncertainty``: every obstacle's radius grown by k sigma (m) plus its
    closing speed (m/s) times the total latency (obstacle + robot latency + actuation delay, s)."""
    lat = scn.perception.robot.latency + scn.actuation.delay
    if scn.perception.obstacles.type == "tracker":
        lat += scn.perception.obstacles.latency
    p = obs.c - p_ref
    closing = np.maximum(-np.einsum("ij,ij->i", p, obs.cd - v_ref) / np.maximum(np.linalg.norm(p, axis=1), 1e-9), 0.0)
    grown = obs.radius + scn.filter.margin_k * sigma + closing * lat
    return ObstacleStates(obs.c, obs.cd, obs.cdd, grown, obs.axes, obs.yaw)


class TraceSink:
    """Receives the trace while the loop runs (a recording); every method optional."""

    def start(self, scn: Scenario, spec: RobotSpec, trace: Trace) -> None: ...

    def chunk(self, trace: Trace, start: int, stop: int) -> None:
        """Instants [start, stop) and ticks [start, min(stop, ticks)) are final.
        The last call ends with the last instant (stop = ticks + 1)."""

    def finish(self, trace: Trace, summary: dict) -> None:
        """The loop ended (complete or not); ``trace`` holds what was simulated."""


def obstacle_barrier(scn: Scenario, spec: RobotSpec):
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


def run(scn: Scenario, sink: TraceSink | None = None, chunk_s: float = 0.5, *,
        reference: Callable[[np.ndarray, float], np.ndarray] | None = None,
        barrier: Barrier | None = None) -> RunResult:
    """Simulate ``scn`` on its plant with its filter; raises C3BFError on bad input.

    ``reference`` (a callable ``u_ref = reference(x_hat, t)``) replaces the scenario's
    reference controller and ``barrier`` the obstacle barrier of ``filter.type``; both
    unchecked here (``c3bf_mj.api.run_scenario`` checks them and is the documented way).
    ``sink`` gets the trace in chunks of ``chunk_s`` simulated seconds. An exception
    or Ctrl-C inside the loop ends it early: the result then holds what was
    simulated, ``summary["complete"]`` is False with the reason, and
    ``result.error`` is the exception (the caller decides how to report it).
    """
    spec = scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    x0 = initial_state(scn, spec)
    field = scn.obstacle_field()
    plant = make_plant(scn, spec, model, x0, field)  # one ObstacleField per run
    controller = make_controller(scn, model) if reference is None else reference
    estimate = Estimator(scn, model, x0)
    perceive = ObstaclePerceiver(field, scn.perception.obstacles, scn.seed)
    actuate = DelayLine(scn.delay_ticks(scn.actuation.delay), np.zeros(model.m))
    robust = scn.filter.margin_policy == "uncertainty"
    barrier = obstacle_barrier(scn, spec) if barrier is None else barrier
    backup = backup_barrier(scn, spec, model)
    evade = Evasion(spec, model, field, scn.filter.margin, 1.0 / scn.control_hz) if backup else None
    # with the backup the speed limits (what the actuators can give) are relaxed last of all
    speed_rows = SpeedLimits(spec.speed_limits(), scn.filter.speed_gamma, level=2 if backup else 0)
    coupling = InputCoupling(model)  # the coupled-input diamond (no rows for a box)
    filtered = scn.filter.type != "none"
    max_rows = len(field) * (2 if backup else 1) + 2 * len(spec.speed_limits()) + coupling.count
    qp = SafetyFilter(model.u_min, model.u_max, max_rows, scn.filter.infeasible, solver=scn.filter.solver)
    radius = scn.filter.sensing_radius
    # the barriers' float paths (same numbers as the array paths) when every barrier has one
    scalar = model.m == 2 and all(b is None or type(b).scalar_terms is not Barrier.scalar_terms for b in (barrier, backup))
    fixed = coupling.rows(model, x0, 0.0)  # state-independent: built once per run
    constant_rows = (fixed, _row_tuples(fixed))

    dt, ticks, k = 1.0 / scn.control_hz, scn.ticks, len(field)
    tr = Trace.allocate(ticks, model.n, model.m, k, spec.qpos0.size)
    sink = sink or TraceSink()
    sink.start(scn, spec, tr)
    every = max(int(round(chunk_s * scn.control_hz)), 1)
    sent, instants, done, error = 0, 0, 0, None
    wall0 = time.perf_counter()
    try:
        for i in range(ticks):
            t = i * dt
            x = _record_instant(tr, i, t, plant, field)
            instants = i + 1
            x_hat = estimate(x)
            u_ref = controller(x_hat, t)
            t0 = time.perf_counter()
            obs = perceive(t)
            if scalar:  # the same numbers in plain floats (numpy costs more than the arithmetic here)
                kin = model.kinematics(x_hat)
                px, py = kin.p
                sensed = np.array([math.sqrt((cx - px) * (cx - px) + (cy - py) * (cy - py)) <= radius
                                   for cx, cy in obs.scalar[0]], dtype=bool)
            else:
                p_ref, _ = model.reference_point(x_hat)
                sensed = np.linalg.norm(obs.c - p_ref, axis=1) <= radius
            if perceive.tracking:
                sensed &= perceive.known
            if robust:
                p_ref, _ = model.reference_point(x_hat)
                obs = inflate(obs, scn, perceive.sigma, p_ref, model.reference_velocity(x_hat)[0])
            if k:
                tr.obstacle_c_hat[i], tr.obstacle_cd_hat[i], tr.obstacle_sigma[i] = obs.c, obs.cd, perceive.sigma
            if scalar:
                res = _scalar_tick(tr, i, model, kin, obs, sensed, barrier, backup, speed_rows, qp, evade,
                                   x_hat, u_ref, t, dt, filtered, constant_rows)
            else:
                res = _array_tick(tr, i, model, obs, sensed, barrier, backup, speed_rows, qp, evade,
                                  x_hat, u_ref, t, dt, filtered, constant_rows)
            if evade is not None and res.status != Status.EVASION and k:
                engaged = np.full(k, True) if res.status.infeasible else tr.h[i] < 0.0
                move = evade.guard(x_hat, t, res.u, obs, sensed, engaged)
                if move is not None:
                    res = replace(res, u=move[0], active=True, status=Status.EVASION)
            tr.filter_us[i] = (time.perf_counter() - t0) * 1e6
            tr.x_hat[i], tr.u_ref[i], tr.u[i], tr.sensed[i] = x_hat, u_ref, res.u, sensed
            tr.active[i], tr.status[i], tr.slack[i] = res.active, res.status, res.slack
            plant.apply(actuate.push(res.u), t, dt, x_hat)
            done = i + 1
            if done % every == 0 and done < ticks:
                sink.chunk(tr, sent, done)
                sent = done
        _record_instant(tr, ticks, ticks * dt, plant, field)
        instants = ticks + 1
    except (Exception, KeyboardInterrupt) as exc:  # keep what was simulated
        error = exc
        if instants == done:  # the state after the last finished tick is not recorded yet
            try:
                _record_instant(tr, done, done * dt, plant, field)
                instants += 1
            except Exception:  # the plant itself is broken: drop that tick
                pass
        done = max(min(done, instants - 1), 0)
        tr = tr.truncated(done)
    wall = time.perf_counter() - wall0
    sink.chunk(tr, sent, done + 1)
    summary = summarize(scn, spec, model, tr, wall, barrier, field)
    if error is not None:
        summary["complete"] = False
        summary["outcome"] = "incomplete"
        summary["reason"] = _reason(error, tr)
    sink.finish(tr, summary)
    return RunResult(scn, tr, summary, error)


def _scalar_tick(tr, i, model, kin, obs, sensed, barrier, backup, speed_rows, qp, evade, x_hat, u_ref, t, dt,
                 filtered, constant_rows) -> FilterResult:
    """The tick through the barriers' scalar paths when clip(u_ref) clearly satisfies every row;
    otherwise (the QP binds, 5-10 % of ticks) through ``_array_tick``, so the QP sees exactly the
    rows of the array path (the MuJoCo loop turns 1e-18 in u into 1e-9 in h within seconds).
    ``constant_rows``: (Rows, their tuples) of the state-independent rows (the input coupling)."""
    k = obs.count
    if k:
        terms = barrier.scalar_terms(model, kin, obs)
        tr.h[i] = [term[0] for term in terms]
        tr.inside[i] = np.array([term[3] for term in terms], dtype=bool) & sensed
        tr.lg_norm[i] = [math.hypot(*term[2]) for term in terms]
    if not filtered:
        return FilterResult(model.clip(u_ref), False, Status.INACTIVE, 0.0, 0.0)
    rows = speed_rows.scalar_rows(model, kin) + constant_rows[1]
    index = np.flatnonzero(sensed).tolist() if k else []
    if index:
        rows += barrier.scalar_rows(model, kin, obs, [terms[j] for j in index], index)
        if backup is not None:
            rows += backup.scalar_rows(model, kin, obs, backup.scalar_terms(model, kin, obs, index), index)
    if len(rows) <= qp.max_rows and qp.holds_at_clip(u_ref, [r[2] for r in rows], [r[1] + r[3] * r[0] for r in rows]):
        if evade is not None:
            evade.reset()
        return FilterResult(qp.clip(u_ref), False, Status.INACTIVE, 0.0, 0.0)
    return _array_tick(tr, i, model, obs, sensed, barrier, backup, speed_rows, qp, evade, x_hat, u_ref, t, dt,
                       filtered, constant_rows)


def _array_tick(tr, i, model, obs, sensed, barrier, backup, speed_rows, qp, evade, x_hat, u_ref, t, dt,
                filtered, constant_rows) -> FilterResult:
    """Barrier rows through ``value_and_gradient`` / ``rows_from`` (any barrier), then the QP."""
    k = obs.count
    if k:
        h, dh_dx, dh_dt, inside = barrier.value_and_gradient(model, x_hat, t, obs)
        tr.h[i], tr.inside[i] = h, inside & sensed
        tr.lg_norm[i] = np.linalg.norm(dh_dx @ model.g(x_hat), axis=1)
    if not filtered:
        return FilterResult(model.clip(u_ref), False, Status.INACTIVE, 0.0, 0.0)
    rows = [speed_rows.rows(model, x_hat, t), constant_rows[0]]
    if k and sensed.any():
        near = obs.subset(sensed)
        rows.append(barrier.rows_from(model, x_hat, near, h[sensed], dh_dx[sensed], dh_dt[sensed], inside[sensed]))
        if backup is not None:
            rows.append(backup.rows(model, x_hat, t, near))
    stacked = Rows.stack(rows, model.m)
    res = qp.solve(u_ref, stacked, model.brake_input(x_hat, dt))
    if evade is not None and res.active and _backup_broken(stacked, res.u):
        move = evade(x_hat, t, obs, sensed)
        if move is not None:
            res = replace(res, u=move[0], status=Status.EVASION)
    elif evade is not None:
        evade.reset()
    return res


def _row_tuples(rows: Rows) -> list[tuple]:
    """Rows as the tuples of ``Rows.from_scalar``."""
    return list(zip(rows.h.tolist(), rows.lf.tolist(), map(tuple, rows.lg.tolist()), rows.gamma.tolist(),
                    rows.inside.tolist(), rows.level.tolist()))


def _backup_broken(rows: Rows, u: np.ndarray) -> bool:
    """Whether u violates a braking-backup row (level 1)."""
    b = rows.level == 1
    return bool(b.any() and np.min(rows.slack_at(u)[b]) < -1e-9)


def _reason(exc: BaseException, tr: Trace) -> str:
    what = f"interrupted ({describe(exc)})" if isinstance(exc, KeyboardInterrupt) else f"{type(exc).__name__}: {exc}"
    return f"{what} after {tr.u.shape[0]} ticks (t = {tr.t[-1]:.3f} s)"


def _record_instant(tr: Trace, i: int, t: float, plant: Plant, field) -> np.ndarray:
    """Measure the plant at t (contacts, clearance), read its state, record both; returns x."""
    meas = plant.measure(t)
    x = plant.state()
    _check_finite(x, t)
    tr.t[i], tr.x[i] = t, x
    tr.clearance[i], tr.contact_steps[i] = meas.clearance, meas.contact_steps
    tr.qpos[i] = plant.qpos()
    if len(field):
        st = field.states(t)
        tr.obstacle_c[i], tr.obstacle_yaw[i] = st.c, st.yaw
    return x


def _check_finite(x: np.ndarray, t: float) -> None:
    if not all(map(math.isfinite, x.tolist())):
        raise StateError(f"the plant's state became non-finite at t={t:.3f} s: {x}")


def summarize(scn: Scenario, spec: RobotSpec, model: ControlModel, tr: Trace, wall: float,
              barrier: Barrier | None = None, field: ObstacleField | None = None) -> dict:
    field = scn.obstacle_field() if field is None else field
    sensed_h = tr.h[tr.sensed]
    infeasible = np.isin(tr.status, [int(s) for s in INFEASIBLE])
    verdict = judge_contact(spec, model, tr, field, scn.control_hz, scn.filter.margin)
    route = judge_route(scn)
    v_des = scn.reference.v_des
    radii = CollisionCone(robot_cone_radius(spec, scn.filter.cone_radius), scn.filter.margin, scn.filter.gamma).radius_of(field.radius)
    deadlock_s = scn.expect.deadlock_s if scn.expect is not None else metrics.DEADLOCK_S
    outcome = metrics.judge_outcome(model, tr, field, route, radii, v_des, scn.control_hz, scn.ticks, deadlock_s)
    first_h, cone_breaches = metrics.invariance(_true_h(scn, spec, model, tr, field, barrier), tr.sensed)
    n = tr.u.shape[0]
    ref_points = model.reference_points(tr.x[:n])
    s_ends, _ = route.project(tr.x[[0, -1], :2])
    made_good = float(s_ends[1] - s_ends[0])
    prog, lost = metrics.progress(made_good, float(tr.t[-1]), scn.initial.v, float(np.clip(v_des, *spec.speed_range)),
                                  scn.reference.k1, metrics.forward_range(model, tr.x[0]))
    first_contact = None
    if verdict is not None:
        first_contact = {**verdict.first.as_dict(), "avoidable_by": verdict.manoeuvre,
                         "robot_approach": outcome.robot_approach, "obstacle_approach": outcome.obstacle_approach}
    return {
        "scenario": scn.name,
        "robot": scn.robot,
        "plant": scn.plant,
        "filter": scn.filter.type,
        "complete": True,
        "outcome": outcome.name,
        "duration": scn.duration,
        "ticks": int(n),
        "seed": scn.seed,
        "contacts": int(tr.contact_steps.sum()),
        "min_clearance": _round(tr.clearance.min()) if tr.clearance.size else None,
        "min_h": _round(sensed_h.min()) if sensed_h.size else None,
        "first_sensed_h": {o.name: None if h is None else _round(h) for o, h in zip(field.obstacles, first_h)},
        "cone_breaches": cone_breaches,
        "contact_avoidable": None if verdict is None else verdict.avoidable,
        "first_contact": first_contact,
        "margin_breaches": metrics.margin_breaches(ref_points, tr.obstacle_c[:n], radii, tr.sensed),
        "filter_active_fraction": _round(tr.active.mean()) if tr.active.size else 0.0,
        "infeasible_steps": int(infeasible.sum()),
        "max_slack": _round(tr.slack.max()) if tr.slack.size else 0.0,
        "behavior": metrics.classify_behavior(model, tr, field, route, v_des),
        "expected_behavior": scn.expected_behavior,
        "progress": None if prog is None else round(float(prog), 4),
        "time_lost": None if lost is None else round(float(lost), 3),
        "robot_radius": _round(spec.robot_radius),
        "final_state": [_round(v) for v in tr.x[-1]],
        "solve_us": quantiles_us(tr.filter_us),
        "realtime_factor": round(scn.duration / wall, 2) if wall > 0 else None,
        "wall_s": round(wall, 4),
        "versions": versions(),
    }


def judge_route(scn: Scenario) -> metrics.Route:
    """The route a run is judged along: the Stanley spline, else the initial heading."""
    ref = scn.reference
    if ref.type == "stanley":
        path = CubicPath(ref.path.points)
        return metrics.Route.path(path.xy, path.heading, path.s)
    if ref.type == "lane_keeping":
        return metrics.Route.line(tuple(ref.lane_point), ref.lane_heading)
    return metrics.Route.line((scn.initial.x, scn.initial.y), scn.initial.theta)


def _true_h(scn: Scenario, spec: RobotSpec, model: ControlModel, tr: Trace, field, barrier=None) -> np.ndarray:
    """h (ticks, k) on the true state on sensed ticks (the trace's h is on the estimate)."""
    n = tr.u.shape[0]
    if np.array_equal(tr.x[:n], tr.x_hat):
        return tr.h
    h = tr.h.copy()
    barrier = obstacle_barrier(scn, spec) if barrier is None else barrier
    for i in np.flatnonzero(tr.sensed.any(axis=1)):
        h[i] = barrier.value_and_gradient(model, tr.x[i], float(tr.t[i]), field.states(float(tr.t[i])))[0]
    return h


def _round(v) -> float:
    return round(float(v), 9)


def versions() -> dict[str, str]:
    """The versions of Python and the packages a result depends on (read once per process)."""
    return dict(_versions())


@functools.lru_cache(maxsize=1)
def _versions() -> tuple:
    out = {"python": platform.python_version()}
    for pkg in ("c3bf-mj", "numpy", "piqp", "mujoco", "dm-control", "rerun-sdk"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return tuple(out.items())
