"""The closed loop: estimate -> reference -> safety layer (sensing, rows, CBF-QP) -> plant.

``run(scenario)`` returns a :class:`RunResult` (the trace and the summary);
``ResultFolder`` (c3bf_mj/result_folder.py, re-exported here) puts ``summary.json``,
``trace.npz`` (and the recording) under ``results/<name>/`` atomically.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from c3bf_mj.barriers import Barrier
from c3bf_mj.controllers import CubicPath, LaneKeeping, Stanley, VelocityP
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.errors import StateError
from c3bf_mj.perception import DelayLine
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.plants import KinematicPlant, Plant
from c3bf_mj.result_folder import ResultFolder, scenario_yaml  # noqa: F401  (re-exported)
from c3bf_mj.robots import RobotSpec
from c3bf_mj.safety_layer import SafetyLayer, backup_barrier, inflate, obstacle_barrier  # noqa: F401  (re-exported)
from c3bf_mj.scenario import Scenario
from c3bf_mj.signals import describe
from c3bf_mj.summary import TIMING_FIELDS, judge_route, summarize, versions  # noqa: F401  (re-exported)
from c3bf_mj.trace import Trace


@dataclass(frozen=True)
class RunResult:
    scenario: Scenario
    trace: Trace
    summary: dict
    error: BaseException | None = None  # what ended the loop early, if anything


def initial_state(scn: Scenario, spec: RobotSpec) -> np.ndarray:
    """x0 (n,) of the robot's vehicle from the scenario's ``initial:`` section."""
    return spec.vehicle.initial_state(scn.initial)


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

    @property
    def exact(self) -> bool:
        """x_hat is x at every tick (no noise, no latency)."""
        return not self.noisy and self.delay.ticks == 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = self.delay.push(x)
        return x + self.std * self.rng.standard_normal(x.size) if self.noisy else x.copy()


class TraceSink:
    """Receives the trace while the loop runs (a recording); every method optional."""

    def start(self, scn: Scenario, spec: RobotSpec, trace: Trace) -> None: ...

    def chunk(self, trace: Trace, start: int, stop: int) -> None:
        """Instants [start, stop) and ticks [start, min(stop, ticks)) are final.
        The last call ends with the last instant (stop = ticks + 1)."""

    def finish(self, trace: Trace, summary: dict) -> None:
        """The loop ended (complete or not); ``trace`` holds what was simulated."""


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
    layer = SafetyLayer(scn, spec, model, field, barrier, estimated=not estimate.exact)
    actuate = DelayLine(scn.delay_ticks(scn.actuation.delay), np.zeros(model.m))

    dt, ticks = 1.0 / scn.control_hz, scn.ticks
    tr = Trace.allocate(ticks, model.n, model.m, len(field), spec.qpos0.size)
    sink = sink or TraceSink()
    sink.start(scn, spec, tr)
    every = max(int(round(chunk_s * scn.control_hz)), 1)
    sent, instants, done, error = 0, 0, 0, None
    records: list = []  # the TickRecords of ticks sent, sent + 1, ...: stored a chunk at a time
    wall0 = time.perf_counter()
    try:
        for i in range(ticks):
            t = i * dt
            x = _record_instant(tr, i, t, plant, field)
            instants = i + 1
            x_hat = estimate(x)
            record = layer.tick(t, x, x_hat, np.array(controller(x_hat, t), dtype=float))  # (a copy: kept a while)
            records.append(record)
            plant.apply(actuate.push(record.u), t, dt, x_hat)
            done = i + 1
            if done % every == 0 and done < ticks:
                tr.store_rows(sent, records)
                records.clear()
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
    tr.store_rows(sent, records[:max(done - sent, 0)])  # (a tick interrupted after its record is not done)
    wall = time.perf_counter() - wall0
    sink.chunk(tr, sent, done + 1)
    summary = summarize(scn, spec, model, tr, wall, field)
    if error is not None:
        summary["complete"] = False
        summary["outcome"] = "incomplete"
        summary["reason"] = _reason(error, tr)
    sink.finish(tr, summary)
    return RunResult(scn, tr, summary, error)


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


