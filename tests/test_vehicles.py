"""The vehicle contract (c3bf_mj/vehicles/): every model in models/ declares a registered kind,
and its vehicle builds the control model, the initial state, reads that state back from the
reset MuJoCo plant and writes / reads its qpos consistently. Nothing outside the vehicle
modules dispatches on the kind."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from c3bf_mj.errors import ModelError
from c3bf_mj.robots import MODELS_DIR, ROBOT_KINDS, load_robot, register_robot
from c3bf_mj.runner import initial_state, make_plant
from c3bf_mj.scenario import LaneKeepingRef, parse_scenario
from c3bf_mj.vehicles import VEHICLES, Vehicle, register_vehicle
from c3bf_mj.vehicles.mjcf import declared_kind
from c3bf_mj.vehicles.point_mass import PointMassVehicle
from conftest import ROOT

#: every robot folder of models/ (a new one is covered the moment it lands)
MODELS = sorted(p.parent.name for p in MODELS_DIR.glob("*/robot.xml"))
REFERENCES = ("velocity_p", "lane_keeping", "stanley")


def _scenario(robot: str, plant: str = "mujoco"):
    vehicle = load_robot(robot).vehicle
    initial = {"x": 0.7, "y": -0.4, "theta": 0.6, "v": 0.5}
    if vehicle.has_yaw_rate:
        initial["omega"] = 0.3
    return parse_scenario({"name": f"contract_{robot}", "robot": robot, "plant": plant, "duration": 1.0,
                           "initial": initial, "reference": {"type": "velocity_p", "v_des": 0.5}}, "<test>")


def test_every_model_is_a_shipped_robot_of_a_registered_kind():
    assert MODELS and sorted(ROBOT_KINDS) == MODELS
    for robot in MODELS:
        kind = declared_kind(MODELS_DIR / robot / "robot.xml")
        assert kind in VEHICLES, (robot, kind)
        assert load_robot(robot).kind == kind and load_robot(robot).vehicle is VEHICLES[kind]


@pytest.mark.parametrize("robot", MODELS)
def test_vehicle_builds_the_control_model_and_the_initial_state(robot):
    spec = load_robot(robot)
    vehicle = spec.vehicle
    model = vehicle.control_model(spec, heading=0.6)
    scn = _scenario(robot)
    x0 = initial_state(scn, spec)
    assert x0.shape == (model.n,) and np.all(np.isfinite(x0))
    assert vehicle.pose(x0)[:2] == (0.7, -0.4)
    assert np.isclose(model.speed(x0), 0.5)  # moving forward (along theta) at initial.v
    assert model.u_min.shape == model.u_max.shape == (model.m,) and np.all(model.u_min < model.u_max)
    limits = vehicle.speed_limits(spec)
    assert limits and all(0 <= i < model.n and lo < hi for i, (lo, hi) in limits.items())
    if vehicle.has_yaw_rate:
        assert model.yaw_rate_index is not None and x0[model.yaw_rate_index] == 0.3


@pytest.mark.parametrize("robot", MODELS)
def test_reset_mujoco_plant_reads_back_the_initial_state(robot):
    spec = load_robot(robot)
    scn = _scenario(robot)
    model = spec.control_model(heading=scn.initial.theta)
    x0 = initial_state(scn, spec)
    plant = make_plant(scn, spec, model, x0)
    np.testing.assert_allclose(plant.state(), x0, atol=1e-9)
    # the plant's qpos carries the pose the vehicle reads from a qpos
    np.testing.assert_allclose(spec.vehicle.read_pose(plant.qpos(), spec), spec.vehicle.pose(x0), atol=1e-9)


@pytest.mark.parametrize("robot", MODELS)
def test_qpos_write_and_read_agree(robot):
    spec = load_robot(robot)
    vehicle = spec.vehicle
    x0 = initial_state(_scenario(robot, plant="kinematic"), spec)
    q = spec.qpos(x0)
    assert q.shape == spec.qpos0.shape
    np.testing.assert_allclose(vehicle.read_pose(q, spec), vehicle.pose(x0), atol=1e-12)
    cols = spec.root_qpos_columns
    others = np.setdiff1d(np.arange(q.size), cols)
    np.testing.assert_array_equal(q[others], spec.qpos0[others])  # only the root moves
    t, quat = vehicle.root_transforms(q[cols][None])
    px, py, th = vehicle.pose(x0)
    np.testing.assert_allclose(t[0, :2], [px, py], atol=1e-12)
    np.testing.assert_allclose(quat[0], [np.cos(th / 2), 0.0, 0.0, np.sin(th / 2)], atol=1e-12)
    assert vehicle.identity_root.shape == (cols.size,)


@pytest.mark.parametrize("robot", MODELS)
def test_vehicle_capabilities_are_valid_choices(robot):
    vehicle = load_robot(robot).vehicle
    assert "velocity_p" in vehicle.references and set(vehicle.references) <= set(REFERENCES)
    assert set(vehicle.lane_keeping_gains) <= set(LaneKeepingRef.model_fields)
    assert ("lane_keeping" in vehicle.references) == bool(vehicle.lane_keeping_gains)
    model = load_robot(robot).control_model()
    assert ("stanley" in vehicle.references) == model.slip_input


def test_the_validator_asks_the_vehicle():
    from c3bf_mj.errors import ScenarioError

    base = {"name": "x", "duration": 1.0, "reference": {"type": "stanley", "v_des": 1.0,
                                                          "path": {"type": "spline", "points": [[0, 0], [2, 0], [5, 0]]}}}
    with pytest.raises(ScenarioError, match=r"reference\.type: 'stanley' needs ackermann_1_10, not point_mass; "
                                            r"valid here: 'velocity_p'"):
        parse_scenario({**base, "robot": "point_mass"}, "<t>")
    with pytest.raises(ScenarioError, match=r"initial\.omega: applies to diff_drive_4x4 only"):
        parse_scenario({**base, "robot": "ackermann_1_10", "initial": {"omega": 0.5}}, "<t>")


@pytest.fixture
def _registries(monkeypatch):
    """Robots and vehicles registered by a test are gone after it (both are process-wide)."""
    from c3bf_mj import robots, vehicles

    monkeypatch.setattr(robots, "_REGISTERED", dict(robots._REGISTERED))
    saved = dict(vehicles.VEHICLES)
    yield
    vehicles.VEHICLES.clear()
    vehicles.VEHICLES.update(saved)


def test_a_new_kind_is_one_class_and_one_folder(tmp_path, _registries):
    class Hovercraft(PointMassVehicle):
        kind = "hovercraft"
        mismatch_fields = ("mass_scale", "friction_scale")  # its skirt touches the floor

    assert register_vehicle(Hovercraft()).kind == "hovercraft"
    with pytest.raises(ModelError, match="already registered as Hovercraft"):
        register_vehicle(type("Other", (PointMassVehicle,), {"kind": "hovercraft"})())
    with pytest.raises(ModelError, match="expected a c3bf_mj.vehicles.Vehicle"):
        register_vehicle(object())
    folder = tmp_path / "hover"
    shutil.copytree(ROOT / "models" / "point_mass", folder)
    xml = folder / "robot.xml"
    xml.write_text(xml.read_text().replace('data="point_mass"', 'data="hovercraft"'))
    spec = register_robot("hover", folder)  # the kind comes from the MJCF
    assert spec.kind == "hovercraft" and isinstance(spec.vehicle, Hovercraft)
    # the validator asks the new vehicle what applies to it, and names it among the robots that can
    mismatched = {"name": "h", "duration": 1.0, "reference": {"type": "velocity_p", "v_des": 0.5},
                  "mismatch": {"friction_scale": 1.2}}
    assert parse_scenario({**mismatched, "robot": "hover"}, "<t>").mismatch.friction_scale == 1.2
    from c3bf_mj.errors import ScenarioError

    with pytest.raises(ScenarioError, match=r"mismatch\.friction_scale: applies to ackermann_1_10, diff_drive_4x4, "
                                            r"hover only, not point_mass"):
        parse_scenario({**mismatched, "robot": "point_mass"}, "<t>")
    with pytest.raises(ModelError, match="kind 'point_mass' given, but .* declares 'hovercraft'"):
        register_robot("hover2", folder, kind="point_mass")
    xml.write_text(xml.read_text().replace('<text name="c3bf_vehicle" data="hovercraft"/>', ""))
    with pytest.raises(ModelError, match="no kind given and robot.xml declares none"):
        register_robot("hover3", folder)


# the kind dispatch the registry replaces: comparing a kind, or the control model's class
DISPATCH = re.compile(r"\bkind\s*[!=]=|[!=]=\s*[\"'](unicycle|bicycle|point_mass)[\"']|"
                      r"isinstance\([^)]*\b(Unicycle|Bicycle|PointMass)\b")


# the robot-name dispatch the vehicles' capabilities replace: comparing a robot's name (a name used
# as data, e.g. a key of the paper's Table I or a tuple of robots to iterate over, is not dispatch)
NAME_DISPATCH = re.compile(r"[!=]=\s*[\"'](" + "|".join(MODELS) + r")[\"']|\bin\s*\(\s*[\"'](" + "|".join(MODELS) + ")")
#: the package outside the vehicle modules, and the test helpers every test module shares
#: (the compiled rollout and row kernels mirror the control models in Numba, which cannot call a model
#: object: they are the modules beside them that select by model; see manoeuvre_kernel's comment)
CHECKED = sorted(p for p in (ROOT / "c3bf_mj").rglob("*.py") if ROOT / "c3bf_mj" / "vehicles" not in p.parents
                 and p.name not in ("manoeuvre_kernel.py", "row_kernel.py")) + [ROOT / "tests" / "conftest.py", ROOT / "tests" / "fd.py"]


@pytest.mark.parametrize("pattern", [DISPATCH, NAME_DISPATCH], ids=["kind", "robot_name"])
def test_no_kind_dispatch_outside_the_vehicle_modules(pattern):
    found = [f"{p.relative_to(ROOT)}:{i}: {line.strip()}"
             for p in CHECKED for i, line in enumerate(p.read_text().splitlines(), 1) if pattern.search(line)]
    assert not found, "\n".join(found)
    assert DISPATCH.search('if spec.kind == "bicycle":') and DISPATCH.search("isinstance(m, Unicycle)")
    assert NAME_DISPATCH.search('SLIP if rb == "ackermann_1_10" else ()')
    assert NAME_DISPATCH.search('if scn.robot not in ("diff_drive_4x4", "ackermann_1_10"):')
    assert not NAME_DISPATCH.search('("hocbf", "diff_drive_4x4"): PaperRow(...)')


def test_vehicle_interface_is_abstract():
    with pytest.raises(TypeError):
        Vehicle()  # type: ignore[abstract]
    assert all(isinstance(v, Vehicle) and v.kind == k for k, v in VEHICLES.items())
