"""The run's summary (``summary.json``): outcome, contacts, invariance, progress, timing, versions.

Read from the trace (the safety layer's records and the plant's measurements); the contact
oracle and the outcome judge the true state against the true obstacles.
"""

from __future__ import annotations

import functools
import platform
from importlib import metadata

import numpy as np

from c3bf_mj import metrics
from c3bf_mj.barriers import CollisionCone
from c3bf_mj.barriers.collision_cone import robot_cone_radius
from c3bf_mj.controllers import CubicPath
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.metrics import quantiles_us
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.oracle import judge_contact
from c3bf_mj.plant_replay import PhysicsReplay
from c3bf_mj.robots import RobotSpec
from c3bf_mj.scenario import Scenario
from c3bf_mj.status import INFEASIBLE
from c3bf_mj.trace import Trace

#: summary fields that depend on the machine's speed, not on the scenario
TIMING_FIELDS = ("solve_us", "realtime_factor", "wall_s")


def summarize(scn: Scenario, spec: RobotSpec, model: ControlModel, tr: Trace, wall: float,
              field: ObstacleField | None = None) -> dict:
    """The run's ``summary.json`` from its trace; ``wall`` s the loop's wall time."""
    field = scn.obstacle_field() if field is None else field
    sensed_h = tr.h[tr.sensed]
    infeasible = np.isin(tr.status, [int(s) for s in INFEASIBLE])
    confirm = None
    if scn.plant == "mujoco" and tr.contact_steps.any():  # the model's verdict, checked in the physics
        replay = functools.cache(lambda: PhysicsReplay(scn, spec, model, tr, field))  # built on the first witness

        def confirm(i: int, name: str) -> bool:
            return replay().avoids(i, name)
    verdict = judge_contact(spec, model, tr, field, scn.control_hz, scn.filter.margin, confirm)
    route = judge_route(scn)
    v_des = scn.reference.v_des
    radii = CollisionCone(robot_cone_radius(spec, scn.filter.cone_radius), scn.filter.margin, scn.filter.gamma).radius_of(field.radius)
    deadlock_s = scn.expect.deadlock_s if scn.expect is not None else metrics.DEADLOCK_S
    outcome = metrics.judge_outcome(model, tr, field, route, radii, v_des, scn.control_hz, scn.ticks, deadlock_s)
    n = tr.u.shape[0]
    # invariance is judged on the true state (the trace's h is on the estimate)
    true_h = tr.h if np.array_equal(tr.x[:n], tr.x_hat) else tr.h_true
    first_h, cone_breaches = metrics.invariance(true_h, tr.sensed)
    ref_points = model.reference_points(tr.x[:n])
    s_ends, _ = route.project(tr.x[[0, -1], :2])
    made_good = float(s_ends[1] - s_ends[0])
    prog, lost = metrics.progress(made_good, float(tr.t[-1]), scn.initial.v, float(np.clip(v_des, *spec.speed_range)),
                                  scn.reference.k1, metrics.forward_range(model, tr.x[0]))
    first_contact = None
    if verdict is not None:
        first_contact = {**verdict.first.as_dict(), "avoidable_by": verdict.manoeuvre,
                         "avoidable_on_model": verdict.on_model,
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
