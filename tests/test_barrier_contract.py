"""The contract every barrier keeps, on every vehicle kind (DESIGN section 3 and 8).

Barriers are enumerated from the schema, not listed here: every ``filter.type`` a scenario may
name (``FilterSpec.type``) with every ``filter.backup``, built the way the runner builds them
(``obstacle_barrier``, ``backup_barrier``), plus the speed-limit rows and the barrier of
examples/custom_barrier.py, on every shipped robot (one per control model kind). A new filter
type is covered the moment the schema accepts it.

1. ``value_and_gradient``: shapes (k,), (k, n), (k,), (k,) bool, finite; dh/dx and dh/dt equal
   central finite differences (tests/fd.py) at random states, obstacles moving with acceleration.
2. ``rows``: k rows of m inputs, equal to ``rows_from`` on the same ``value_and_gradient``; and
   along short simulated trajectories (RK4, constant u, obstacles moving) the numerical dh/dt of
   each row's own h equals ``lf + lg u`` (= Lf h + Lg h u + dh/dt), wherever the row is not
   flagged inside the obstacle's geometry.
"""

from __future__ import annotations

import zlib
from typing import get_args

import numpy as np
import pytest

from c3bf_mj.barriers import Barrier, ObstacleStates, Rows, SpeedLimits
from c3bf_mj.robots import KINDS, ROBOT_KINDS, load_robot
from c3bf_mj.runner import backup_barrier, obstacle_barrier
from c3bf_mj.scenario import FilterSpec, parse_scenario
from conftest import random_state
from fd import advance, barrier_gradients, close

FILTER_TYPES = tuple(t for t in get_args(FilterSpec.model_fields["type"].annotation) if t != "none")
BACKUPS = get_args(FilterSpec.model_fields["backup"].annotation)
ROBOTS = tuple(ROBOT_KINDS)
MARGIN = 0.05


def _scenario(robot: str, filter_type: str, backup: str):
    return parse_scenario({"name": "contract", "robot": robot, "plant": "kinematic", "duration": 1.0,
                           "reference": {"type": "velocity_p", "v_des": 1.0},
                           "filter": {"type": filter_type, "backup": backup, "margin": MARGIN, "gamma": 0.8}})


def _barriers(robot: str) -> dict[str, Barrier]:
    """label -> barrier, every distinct one the runner can build for this robot."""
    spec = load_robot(robot)
    model = spec.control_model(heading=0.3)
    out, seen = {}, set()
    for ftype in FILTER_TYPES:
        for backup in BACKUPS:
            scn = _scenario(robot, ftype, backup)
            parts = {"obstacle": obstacle_barrier(scn, spec), "backup": backup_barrier(scn, spec, model)}
            for part, b in parts.items():
                if b is None:
                    continue
                key = (type(b).__name__, repr(sorted((k, repr(v)) for k, v in vars(b).items())))
                if key not in seen:
                    seen.add(key)
                    out[f"{ftype}-{backup}-{part}"] = b
    out["speed_limits"] = SpeedLimits(spec.speed_limits(), gamma=5.0)
    out["example-distance_cbf"] = _example("custom_barrier").DistanceCBF(spec.robot_radius, MARGIN, kappa=1.0)
    return out


def _example(name: str):
    """A module of examples/ (the Python API's barrier example keeps the same contract)."""
    import importlib.util

    from conftest import ROOT

    loader = importlib.util.spec_from_file_location(f"example_{name}", ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(module)
    return module


CASES = [pytest.param(robot, label, id=f"{robot}-{label}") for robot in ROBOTS for label in _barriers(robot)]


def test_every_kind_has_a_robot_and_every_filter_type_a_barrier():
    assert {load_robot(r).kind for r in ROBOTS} == set(KINDS)
    for robot in ROBOTS:
        labels = _barriers(robot)
        for ftype in FILTER_TYPES:
            assert any(label.startswith(f"{ftype}-") for label in labels), (robot, ftype)


def _obstacles(spec, model, x, rng, k=None) -> ObstacleStates:
    """1-3 ellipses (random yaw) 0.1-4 m clear of anything the robot's footprint covers, moving and accelerating."""
    k = int(rng.integers(1, 4)) if k is None else k
    axes = rng.uniform(0.1, 0.5, (k, 2))
    radius = axes.max(axis=1)
    p_ref, _ = model.reference_point(x)
    reach = radius + spec.robot_radius + np.abs(spec.reference_offset).max() + MARGIN + 0.1
    bearing = rng.uniform(-np.pi, np.pi, k)
    c = p_ref + (reach + rng.uniform(0.0, 4.0, k))[:, None] * np.c_[np.cos(bearing), np.sin(bearing)]
    return ObstacleStates(c, rng.uniform(-1.5, 1.5, (k, 2)), rng.uniform(-1.0, 1.0, (k, 2)), radius, axes,
                          rng.uniform(-np.pi, np.pi, k))


@pytest.mark.parametrize("robot, label", CASES)
def test_gradients_match_finite_differences(robot, label):
    spec = load_robot(robot)
    model = spec.control_model(heading=0.3)
    barrier = _barriers(robot)[label]
    rng = np.random.default_rng([41, _seed(robot), len(label)])
    checked = 0
    for trial in range(150):
        x = random_state(model, rng)
        obs = _obstacles(spec, model, x, rng)
        t = float(rng.uniform(0.0, 5.0))
        if isinstance(barrier, SpeedLimits):
            continue  # a barrier of the state alone: its rows are checked below
        h, dh_dx, dh_dt, inside = barrier.value_and_gradient(model, x, t, obs)
        k, n = obs.count, model.n
        assert h.shape == (k,) and dh_dx.shape == (k, n) and dh_dt.shape == (k,) and inside.shape == (k,)
        assert inside.dtype == bool
        assert np.all(np.isfinite(h)) and np.all(np.isfinite(dh_dx)) and np.all(np.isfinite(dh_dt))
        if inside.any():
            continue
        fd_x, fd_t = barrier_gradients(barrier, model, x, t, obs)
        ok, err = close(dh_dx, fd_x)
        assert ok, f"{label}/{robot} trial {trial}: dh/dx {dh_dx} vs finite differences {fd_x} (err {err:.1e}) at x={x}"
        ok, err = close(dh_dt, fd_t)
        assert ok, f"{label}/{robot} trial {trial}: dh/dt {dh_dt} vs finite difference {fd_t} (err {err:.1e})"
        checked += 1
    assert checked >= 100 or isinstance(barrier, SpeedLimits), checked


def _seed(robot: str) -> int:
    """A robot's seed from its name: adding a model to models/ leaves the others' draws alone."""
    return zlib.crc32(robot.encode())


def _rows(barrier, model, x, t, obs) -> Rows:
    return barrier.rows(model, x, t, obs)


@pytest.mark.parametrize("robot, label", CASES)
def test_rows_match_the_closed_loop_derivative_along_trajectories(robot, label):
    spec = load_robot(robot)
    model = spec.control_model(heading=0.3)
    barrier = _barriers(robot)[label]
    rng = np.random.default_rng([43, _seed(robot), len(label)])
    dt, steps, compared = 1e-4, 100, 0
    for trajectory in range(8):
        x = random_state(model, rng)
        obs0 = _obstacles(spec, model, x, rng, k=2)
        u = rng.uniform(model.u_min, model.u_max)  # held along the trajectory
        xs, rows = [x], []
        for i in range(steps):
            rows.append(_rows(barrier, model, xs[-1], i * dt, advance(obs0, i * dt)))
            xs.append(model.step(xs[-1], u, dt))
        k = rows[0].count
        for r in rows:
            assert isinstance(r, Rows) and r.lg.shape == (k, model.m) and r.h.shape == r.lf.shape == (k,)
            assert np.all(r.gamma > 0) and np.all(np.isfinite(r.offset)) and np.all(np.isfinite(r.lg))
        if not isinstance(barrier, SpeedLimits):  # rows are built from value_and_gradient
            vg = barrier.value_and_gradient(model, xs[0], 0.0, obs0)
            again = barrier.rows_from(model, xs[0], obs0, *vg)
            np.testing.assert_array_equal(again.offset, rows[0].offset)
            np.testing.assert_array_equal(again.lg, rows[0].lg)
        for i in range(1, steps - 1):
            ok_rows = ~(rows[i - 1].inside | rows[i].inside | rows[i + 1].inside)
            if not ok_rows.any():
                continue
            h_dot = (rows[i + 1].h - rows[i - 1].h) / (2 * dt)  # numerical, along the simulated trajectory
            predicted = rows[i].lf + rows[i].lg @ u  # Lf h + Lg h u + dh/dt
            ok, err = close(predicted[ok_rows], h_dot[ok_rows], rtol=1e-4, atol=1e-4)
            assert ok, (f"{label}/{robot} trajectory {trajectory} step {i}: lf + lg u = {predicted[ok_rows]}, "
                        f"numerical dh/dt = {h_dot[ok_rows]} (err {err:.1e})")
            compared += int(ok_rows.sum())
    assert compared >= 200, compared
