"""The public Python API (docs/api.md): your own reference, barrier and robot, and what a wrong
one is told. Short kinematic runs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import c3bf_mj
from c3bf_mj.barriers import CollisionCone
from c3bf_mj.errors import C3BFError, ContractError, ModelError
from c3bf_mj.robots import load_robot, register_robot
from c3bf_mj.runner import run
from conftest import ROOT

TURNING = ROOT / "scenarios" / "unicycle_turning.yaml"


def _scene(duration=2.0, **changes):
    return c3bf_mj.load_scenario(TURNING).with_overrides(plant="kinematic", duration=duration, **changes)


def test_the_top_level_names_are_the_documented_api():
    for name in c3bf_mj.__all__:
        assert getattr(c3bf_mj, name) is not None
    with pytest.raises(AttributeError):
        c3bf_mj.no_such_thing  # noqa: B018


def test_importing_the_library_sets_no_environment_variable():
    code = ("import os; before = dict(os.environ); import c3bf_mj.runner, c3bf_mj.recording, c3bf_mj.plants.mujoco, "
            "c3bf_mj.api; assert dict(os.environ) == before, set(os.environ) ^ set(before)")
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr


def test_a_scenario_is_a_scenario_a_path_or_a_mapping():
    import yaml

    data = yaml.safe_load(TURNING.read_text())
    for form in (TURNING, str(TURNING), data, c3bf_mj.load_scenario(TURNING)):
        assert c3bf_mj.as_scenario(form) == c3bf_mj.load_scenario(TURNING)
    with pytest.raises(ContractError, match="scenario: expected a Scenario, a path .* got int"):
        c3bf_mj.run_scenario(3)
    with pytest.raises(C3BFError, match="robot: 'tank' is not valid"):
        c3bf_mj.run_scenario({**data, "robot": "tank"})


def test_the_scenarios_own_reference_through_the_api_is_the_plain_run():
    scn = _scene()
    a, b = c3bf_mj.run_scenario(scn).trace, run(scn).trace
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.u, b.u)


def test_a_callable_reference_is_called_every_tick_and_filtered():
    scn = _scene(duration=3.0)
    calls = []

    def full_throttle(x_hat, t):
        calls.append(t)
        assert x_hat.shape == (5,) and not x_hat.flags.writeable
        return [5.0, 0.0]  # beyond the bound: the filter clips it

    res = c3bf_mj.run_scenario(scn, reference=full_throttle)
    tr = res.trace
    assert len(calls) == scn.ticks and calls[:2] == [0.0, 0.01]
    np.testing.assert_array_equal(tr.u_ref, np.tile([5.0, 0.0], (scn.ticks, 1)))
    spec = load_robot(scn.robot)
    assert np.all(tr.u <= spec.u_max) and tr.u[0, 0] == spec.u_max[0]
    assert res.summary["complete"] and res.error is None


@pytest.mark.parametrize("output, message", [
    (lambda x, t: np.zeros(3), r"reference bad returned shape \(3,\) at t=0.000 s; expected \(2,\) = \(a, alpha\)"),
    (lambda x, t: [0.0, np.nan] if t > 0.05 else [0.0, 0.0], r"non-finite u_ref \[0.0, nan\] at t=0.060 s"),
    (lambda x, t: None, r"returned NoneType at t=0.000 s; expected 2 numbers \(a, alpha\)"),
    (lambda x, t: "fast", r"returned str at t=0.000 s"),
])
def test_a_wrong_reference_is_one_error_naming_what_is_wrong(output, message):
    def bad(x, t):
        return output(x, t)

    with pytest.raises(ContractError, match=message):
        c3bf_mj.run_scenario(_scene(), reference=bad)


def test_a_reference_that_is_not_callable_or_writes_into_x_hat_is_refused():
    with pytest.raises(ContractError, match="reference: expected a callable u_ref = f\\(x_hat, t\\), got list"):
        c3bf_mj.run_scenario(_scene(), reference=[1.0, 0.0])

    def writes(x, t):
        x[0] = 0.0
        return [0.0, 0.0]

    res = c3bf_mj.run_scenario(_scene(), reference=writes)
    assert not res.summary["complete"] and "read-only" in res.summary["reason"]


def test_a_barrier_instance_replaces_the_obstacle_rows():
    scn = _scene(duration=6.0)
    spec = load_robot(scn.robot)
    same = CollisionCone(spec.robot_radius, scn.filter.margin, scn.filter.gamma, inside="brake")
    # a passed barrier goes through its checked array rows, the built-in one through the float rows:
    # the same rows to rounding
    np.testing.assert_allclose(c3bf_mj.run_scenario(scn, barrier=same).trace.u, run(scn).trace.u, rtol=0, atol=1e-9)
    wider = CollisionCone(spec.robot_radius + 0.5, scn.filter.margin, scn.filter.gamma, inside="brake")
    a, b = c3bf_mj.run_scenario(scn, barrier=wider).trace, run(scn).trace
    first = int(np.flatnonzero(b.sensed[:, 0])[0])  # nothing acted before: the same state in both runs
    np.testing.assert_array_equal(a.x[first], b.x[first])
    assert a.h[first, 0] < b.h[first, 0], "a wider cone has a smaller h"
    assert not np.array_equal(a.u, b.u)


class _Shaped(c3bf_mj.Barrier):
    gamma = 1.0

    def __init__(self, n_cols=5, value=0.5, k_extra=0):
        self.n_cols, self.value, self.k_extra = n_cols, value, k_extra

    def value_and_gradient(self, model, x, t, obstacles):
        k = obstacles.count + self.k_extra
        return np.full(k, self.value), np.zeros((k, self.n_cols)), np.zeros(k), np.zeros(k, bool)


@pytest.mark.parametrize("barrier, message", [
    (_Shaped(n_cols=4), r"barrier _Shaped.value_and_gradient at t=0.000 s: dh_dx has shape \(1, 4\); expected \(1, 5\) "
                        r"\(k=1 obstacles, n=5 states \(x, y, theta, v, omega\)\)"),
    (_Shaped(k_extra=1), r"h has shape \(2,\); expected \(1,\)"),
    (_Shaped(value=np.nan), r"h is not finite: \[nan\]"),
])
def test_a_wrong_barrier_output_is_one_error_naming_it(barrier, message):
    with pytest.raises(ContractError, match=message):
        c3bf_mj.run_scenario(_scene(), barrier=barrier)


def test_a_barrier_must_be_a_barrier_with_a_gain_and_a_filter_to_enforce_it():
    with pytest.raises(ContractError, match="barrier: expected a c3bf_mj.barriers.Barrier .* got function"):
        c3bf_mj.run_scenario(_scene(), barrier=lambda model, x, t, obs: None)
    no_gain = _Shaped()
    no_gain.gamma = -1.0
    with pytest.raises(ContractError, match=r"needs a class-K gain gamma \(1/s\), a finite number > 0; got -1.0"):
        c3bf_mj.run_scenario(_scene(), barrier=no_gain)
    with pytest.raises(ContractError, match="filter.type is 'none'"):
        c3bf_mj.run_scenario(_scene(), barrier=_Shaped(), filter_type="none")


# --------------------------------------------------------------------------- your own robot
@pytest.fixture(autouse=True)
def _registry(monkeypatch):
    """Robots registered by a test are gone after it (the registry is process-wide)."""
    from c3bf_mj import robots

    monkeypatch.setattr(robots, "_REGISTERED", dict(robots._REGISTERED))


def test_a_registered_robot_runs_and_is_found_by_scenarios(tmp_path):
    folder = tmp_path / "puck_copy"
    shutil.copytree(ROOT / "models" / "point_mass", folder)
    spec = register_robot("puck_copy", folder, kind="point_mass")
    assert register_robot("puck_copy", folder, kind="point_mass") is spec  # again: the same cached spec
    ship = load_robot("point_mass")
    assert spec.kind == "point_mass" and spec.model_path == folder.resolve() / "robot.xml"
    np.testing.assert_array_equal(spec.u_max, ship.u_max)
    base = c3bf_mj.load_scenario(ROOT / "scenarios" / "point_mass_overtaking.yaml")
    data = {**base.model_dump(exclude_defaults=True), "robot": "puck_copy", "duration": 2.0}
    for plant in ("kinematic", "mujoco"):
        a = c3bf_mj.run_scenario({**data, "plant": plant}).trace
        b = c3bf_mj.run_scenario({**data, "plant": plant, "robot": "point_mass"}).trace
        np.testing.assert_array_equal(a.x, b.x)
    with pytest.raises(C3BFError, match="'tank' is not valid; valid: .*'point_mass' or 'puck_copy'"):
        c3bf_mj.run_scenario({**data, "robot": "tank"})


def test_register_robot_refuses_what_breaks_the_conventions(tmp_path):
    with pytest.raises(ModelError, match="kind 'tank' is not valid; valid: bicycle, point_mass, unicycle"):
        register_robot("r1", ROOT / "models" / "point_mass", kind="tank")
    with pytest.raises(ModelError, match="'point_mass' is a shipped robot"):
        register_robot("point_mass", ROOT / "models" / "point_mass", kind="point_mass")
    with pytest.raises(ModelError, match="has no robot.xml"):
        register_robot("r2", tmp_path, kind="point_mass")
    folder = tmp_path / "no_reference"
    shutil.copytree(ROOT / "models" / "point_mass", folder)
    xml = folder / "robot.xml"
    xml.write_text(xml.read_text().replace('name="reference_point"', 'name="somewhere"'))
    with pytest.raises(ModelError, match="model has no site named 'reference_point'"):
        register_robot("r3", folder, kind="point_mass")
    with pytest.raises(C3BFError, match="robot: 'r3' is not valid"):  # a failed registration leaves nothing
        c3bf_mj.as_scenario({"name": "x", "robot": "r3", "duration": 1.0,
                             "reference": {"type": "velocity_p", "v_des": 1.0}})
    xml.write_text("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>")
    with pytest.raises(ModelError, match="does not compile"):
        register_robot("r4", folder, kind="point_mass")


# --------------------------------------------------------------------------- shared state
@pytest.mark.parametrize("name", ["diff_drive_4x4", "ackermann_1_10", "point_mass"])
def test_cached_robot_specs_and_what_aliases_them_are_read_only(name):
    spec = load_robot(name)
    model = spec.control_model()
    from c3bf_mj.safety_filter import SafetyFilter

    qp = SafetyFilter(model.u_min, model.u_max, 4)
    for arr in (spec.u_min, spec.u_max, spec.reference_offset, spec.qpos0, spec.footprint.vertices,
                model.u_min, model.u_max, qp.u_min, qp.u_max):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 99.0
    assert load_robot(name).u_max[0] != 99.0


def test_a_callable_that_is_the_scenarios_p_law_reproduces_the_plain_run_exactly():
    scn = _scene(duration=8.0)  # velocity_p with v_des = k1 = k2 = 1

    def p_law(x_hat, t):
        return [1.0 * (1.0 - x_hat[3]), -1.0 * x_hat[4]]

    a, b = c3bf_mj.run_scenario(scn, reference=p_law), run(scn)
    np.testing.assert_array_equal(a.trace.u, b.trace.u)
    assert a.summary["min_clearance"] == b.summary["min_clearance"] and a.summary["behavior"] == "turning"
