"""Model mismatch (issue 11 item 3): the scales land in the compiled MjModel, and they act.

- Schema: every scale validated with field-path errors; non-applicable fields and the
  kinematic plant are one-line errors naming the field.
- Read-back: each scaled quantity in ``plant.m`` equals nominal x scale; defaults leave the
  compiled model byte-identical; a mass mismatch equals recompiling the MJCF with the masses
  scaled; the drives keep the nominal radius and mass.
- Effects, measured: wheel radius x1.2 (UGV: the integral speed loop removes it, open loop
  drives 1.2 m/s; car: 1.2x speed), mass x2 lengthens the car's braking, friction x0.2 too, the
  puck accelerates at a / s, the steering servo's mean delay grows by s.
"""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from c3bf_mj.errors import ScenarioError
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.plants.mismatch import FIELDS as MISMATCH_FIELDS
from c3bf_mj.plants.mismatch import STEERING, WHEELS
from c3bf_mj.plants.mujoco import MujocoPlant
from c3bf_mj.plants.world import compose_world
from c3bf_mj.robots import load_robot
from c3bf_mj.scenario import Mismatch, Scenario, parse_scenario
from c3bf_mj.vehicles import VEHICLES

ROBOTS = ("diff_drive_4x4", "ackermann_1_10", "point_mass")
FIELDS = tuple(Mismatch.model_fields)


def _data(robot="diff_drive_4x4", v0=0.0, mismatch=None, **extra):
    data = {
        "name": "mismatch_check",
        "robot": robot,
        "duration": 1.0,
        "initial": {"v": v0},
        "reference": {"type": "velocity_p", "v_des": max(v0, 0.1)},
        **extra,
    }
    if mismatch is not None:
        data["mismatch"] = mismatch
    return data


def _plant(robot, v0=0.0, **scales):
    spec = load_robot(robot)
    model = spec.control_model()
    scn = parse_scenario(_data(robot, v0, scales))
    x0 = np.zeros(model.n)
    x0[3 if robot != "point_mass" else 2] = v0
    return MujocoPlant(scn, spec, model, x0), 1.0 / scn.control_hz


def _nominal(robot):
    return compose_world(load_robot(robot), ObstacleField([]), 0.002)


def _drive(plant, dt, u, seconds, stop=None):
    xs = []
    for i in range(int(round(seconds / dt))):
        plant.measure(i * dt)
        x = plant.state()
        xs.append(x)
        if stop is not None and stop(x, i * dt):
            break
        plant.apply(u(x, i * dt), i * dt, dt)
    return np.array(xs)


def _id(m, kind, name):
    return mujoco.mj_name2id(m, kind, name)


def _robot_bodies(m):
    chassis = _id(m, mujoco.mjtObj.mjOBJ_BODY, "chassis")
    mask = m.body_rootid == m.body_rootid[chassis]
    mask[0] = False
    return mask


def _wheel_geoms(m):
    return np.array([g for w in WHEELS for g in np.flatnonzero(m.geom_bodyid == _id(m, mujoco.mjtObj.mjOBJ_BODY, w))])


def _model_arrays(m):
    return {f: getattr(m, f) for f in dir(m) if not f.startswith("_") and isinstance(getattr(m, f), np.ndarray)}


# -- schema -----------------------------------------------------------------------
def test_schema_fields_match_the_plant_fields_and_every_vehicle_lists_known_ones():
    assert FIELDS == MISMATCH_FIELDS
    for kind, vehicle in VEHICLES.items():
        assert vehicle.mismatch_fields and set(vehicle.mismatch_fields) <= set(FIELDS), kind
    assert Scenario.model_fields["mismatch"].default == Mismatch()
    assert Mismatch().is_nominal
    assert list(Scenario.model_fields)[-1] == "mismatch"


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("bad", [0.0, -1.0, 0.05, 20.0, float("nan"), float("inf"), "x", True, None])
def test_invalid_scales_name_the_field(field, bad):
    with pytest.raises(ScenarioError, match=rf"mismatch\.{field}: "):
        parse_scenario(_data("ackermann_1_10", mismatch={field: bad}))


@pytest.mark.parametrize("field, lo, hi", [("mass_scale", 0.1, 10.0), ("friction_scale", 0.1, 10.0),
                                           ("wheel_radius_scale", 0.6, 1.5), ("steering_lag_scale", 0.5, 10.0)])
def test_range_ends_are_valid_and_beyond_them_is_not(field, lo, hi):
    for ok in (lo, hi, 2):  # an int from YAML is a number
        if ok <= hi:
            assert getattr(parse_scenario(_data("ackermann_1_10", mismatch={field: ok})).mismatch, field) == ok
    for bad in (lo * 0.99, hi * 1.01):
        with pytest.raises(ScenarioError, match=rf"mismatch\.{field}: input should be"):
            parse_scenario(_data("ackermann_1_10", mismatch={field: bad}))


def test_unknown_mismatch_key():
    with pytest.raises(ScenarioError, match=r"mismatch\.mass: unknown key"):
        parse_scenario(_data(mismatch={"mass": 2.0}))


@pytest.mark.parametrize("robot, field, robots", [
    ("point_mass", "wheel_radius_scale", "ackermann_1_10, diff_drive_4x4"),
    ("point_mass", "friction_scale", "ackermann_1_10, diff_drive_4x4"),
    ("point_mass", "steering_lag_scale", "ackermann_1_10"), ("diff_drive_4x4", "steering_lag_scale", "ackermann_1_10"),
])
def test_a_field_that_does_not_apply_is_one_line_naming_the_field_and_robots(robot, field, robots):
    with pytest.raises(ScenarioError) as e:
        parse_scenario(_data(robot, mismatch={field: 1.2}))
    msg = str(e.value)
    assert "\n" not in msg
    assert f"mismatch.{field}: applies to {robots} only, not {robot}" in msg
    parse_scenario(_data(robot, mismatch={field: 1.0}))  # the default is fine anywhere


@pytest.mark.parametrize("field", FIELDS)
def test_mismatch_on_the_kinematic_plant_is_an_error(field):
    with pytest.raises(ScenarioError, match=rf"mismatch\.{field}: mismatch applies to the MuJoCo plant only"):
        parse_scenario(_data("ackermann_1_10", mismatch={field: 1.2}, plant="kinematic"))
    parse_scenario(_data("ackermann_1_10", mismatch={field: 1.0}, plant="kinematic"))


# -- the compiled model -------------------------------------------------------------
@pytest.mark.parametrize("robot", ROBOTS)
def test_defaults_leave_the_compiled_model_byte_identical(robot):
    obstacles = [{"name": "post", "shape": {"type": "circle", "radius": 0.3}, "motion": {"type": "static", "position": [4.0, 0.0]}}]
    spec, scn = load_robot(robot), parse_scenario(_data(robot, mismatch={f: 1.0 for f in FIELDS}, obstacles=obstacles))
    plant = MujocoPlant(scn, spec, spec.control_model(), np.zeros(spec.control_model().n))
    assert plant.nominal_m is plant.m  # no copy, no apply_mismatch
    fresh = compose_world(spec, scn.obstacle_field(), scn.physics_dt)
    got, want = _model_arrays(plant.m), _model_arrays(fresh)
    assert got.keys() == want.keys()
    for f in want:
        assert got[f].tobytes() == want[f].tobytes(), f
    for f in ("meanmass", "meaninertia", "meansize", "extent"):
        assert getattr(plant.m.stat, f) == getattr(fresh.stat, f)


@pytest.mark.parametrize("robot", ROBOTS)
def test_mass_scale_reads_back(robot):
    nominal = _nominal(robot)
    plant, _ = _plant(robot, mass_scale=2.0)
    robot_b = _robot_bodies(nominal)
    assert robot_b.sum() >= 1
    np.testing.assert_array_equal(plant.m.body_mass[robot_b], 2.0 * nominal.body_mass[robot_b])
    np.testing.assert_array_equal(plant.m.body_inertia[robot_b], 2.0 * nominal.body_inertia[robot_b])
    np.testing.assert_array_equal(plant.m.body_mass[~robot_b], nominal.body_mass[~robot_b])
    chassis = _id(nominal, mujoco.mjtObj.mjOBJ_BODY, "chassis")
    assert plant.m.body_subtreemass[chassis] == pytest.approx(2.0 * nominal.body_subtreemass[chassis])
    np.testing.assert_array_equal(plant.m.dof_armature, nominal.dof_armature)
    np.testing.assert_array_equal(plant.m.actuator_gainprm, nominal.actuator_gainprm)
    if robot == "point_mass":
        assert plant.drive.mass == pytest.approx(nominal.body_subtreemass[chassis])  # the drive stays nominal


def _scaled_masses_xml(xml: str, s: float) -> str:
    xml = re.sub(r'\bmass="([^"]+)"', lambda m: f'mass="{float(m.group(1)) * s!r}"', xml)
    return re.sub(r'\bdiaginertia="([^"]+)"',
                  lambda m: 'diaginertia="' + " ".join(repr(float(x) * s) for x in m.group(1).split()) + '"', xml)


@pytest.mark.parametrize("robot", ROBOTS)
def test_mass_scale_equals_recompiling_with_scaled_masses(robot):
    """mj_setConst and the refreshed statistics give what the compiler gives."""
    from dm_control import mjcf

    spec = load_robot(robot)
    root = mjcf.from_path(str(spec.model_path.with_name("scene.xml")))
    root.option.timestep = 0.002
    recompiled = mujoco.MjModel.from_xml_string(_scaled_masses_xml(root.to_xml_string(), 2.0), root.get_assets())
    plant, _ = _plant(robot, mass_scale=2.0)
    got, want = _model_arrays(plant.m), _model_arrays(recompiled)
    for f in want:
        if want[f].dtype.kind == "f":
            np.testing.assert_allclose(got[f], want[f], rtol=1e-12, atol=1e-15, err_msg=f)
    for f in ("meanmass", "meaninertia", "meansize"):
        assert getattr(plant.m.stat, f) == pytest.approx(getattr(recompiled.stat, f), rel=1e-12)


@pytest.mark.parametrize("robot", ("diff_drive_4x4", "ackermann_1_10"))
def test_friction_scale_reads_back_on_wheels_and_floor_and_in_the_contacts(robot):
    nominal = _nominal(robot)
    plant, _ = _plant(robot, friction_scale=0.5)
    floor = _id(nominal, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    scaled = np.zeros(nominal.ngeom, dtype=bool)
    scaled[_wheel_geoms(nominal)] = True
    scaled[floor] = True
    f0, f = nominal.geom_friction, plant.m.geom_friction
    np.testing.assert_array_equal(f[scaled, 0], 0.5 * f0[scaled, 0])
    np.testing.assert_array_equal(f[~scaled], f0[~scaled])  # chassis bodies, obstacles
    np.testing.assert_array_equal(f[:, 1:], f0[:, 1:])  # torsional, rolling
    mujoco.mj_forward(plant.m, plant.d)
    con = plant.d.contact
    assert len(con) >= 4 and np.all(con.geom[:, 0] == floor)
    np.testing.assert_allclose(con.friction[:, 0], 0.5 * 0.8)  # max(0.4, 0.4): exactly scaled


@pytest.mark.parametrize("robot, r", [("diff_drive_4x4", 0.15), ("ackermann_1_10", 0.033)])
def test_wheel_radius_scale_reads_back_and_the_robot_starts_on_its_wheels(robot, r):
    s = 1.2
    nominal = _nominal(robot)
    plant, dt = _plant(robot, wheel_radius_scale=s)
    m = plant.m
    wheels = _wheel_geoms(nominal)
    assert len(wheels) == 4
    np.testing.assert_allclose(nominal.geom_size[wheels, 0], r)
    np.testing.assert_array_equal(m.geom_size[wheels, 0], s * nominal.geom_size[wheels, 0])
    np.testing.assert_array_equal(m.geom_size[wheels, 1:], nominal.geom_size[wheels, 1:])
    np.testing.assert_allclose(m.geom_rbound[wheels], np.hypot(s * r, nominal.geom_size[wheels, 1]))
    np.testing.assert_allclose(m.geom_aabb[wheels, 3:5], s * r)
    for w in WHEELS:
        b = _id(m, mujoco.mjtObj.mjOBJ_BODY, w)
        np.testing.assert_allclose(m.bvh_aabb[m.body_bvhadr[b], 3:5], s * r)
    chassis = _id(m, mujoco.mjtObj.mjOBJ_BODY, "chassis")
    assert m.body_pos[chassis, 2] == pytest.approx(nominal.body_pos[chassis, 2] + (s - 1) * r)
    assert m.qpos0[2] == pytest.approx(nominal.qpos0[2] + (s - 1) * r)
    others = np.setdiff1d(np.arange(m.ngeom), wheels)
    np.testing.assert_array_equal(m.geom_size[others], nominal.geom_size[others])
    np.testing.assert_array_equal(m.body_mass, nominal.body_mass)
    assert plant.drive.radius == pytest.approx(r)  # the drive keeps the nominal radius
    # neither floating nor sinking: after 0.5 s at rest the chassis sits as high above its
    # nominal rest height as the wheels grew
    rest = {}
    for name, p in (("nominal", _plant(robot)[0]), ("scaled", plant)):
        _drive(p, dt, _hold, 0.5)
        rest[name] = p.d.qpos[2]
    assert rest["scaled"] - rest["nominal"] == pytest.approx((s - 1) * r, abs=2e-4)


def test_steering_lag_scale_reads_back():
    s = 2.0
    nominal = _nominal("ackermann_1_10")
    plant, _ = _plant("ackermann_1_10", steering_lag_scale=s)
    m = plant.m
    for name in STEERING:
        a = _id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        dof = m.jnt_dofadr[m.actuator_trnid[a, 0]]
        kp, kv = nominal.actuator_gainprm[a, 0], -nominal.actuator_biasprm[a, 2]
        assert (kp, kv) == (10.0, 0.15)
        assert m.actuator_gainprm[a, 0] == kp and m.actuator_biasprm[a, 1] == -kp  # kp stays
        assert -m.actuator_biasprm[a, 2] == pytest.approx(s * kv)
        assert m.dof_damping[dof] == pytest.approx(s * nominal.dof_damping[dof])
        assert m.dof_armature[dof] == pytest.approx(s * s * nominal.dof_armature[dof])
        np.testing.assert_array_equal(m.actuator_forcerange[a], nominal.actuator_forcerange[a])
    drive_dofs = [m.jnt_dofadr[m.actuator_trnid[_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n), 0]] for n in ("wheel_rl", "wheel_rr")]
    np.testing.assert_array_equal(m.dof_damping[drive_dofs], nominal.dof_damping[drive_dofs])


# -- effects, measured -----------------------------------------------------------------
def _hold(x, t):
    return np.zeros(2)


def test_ugv_wheel_radius_integral_loop_removes_it_open_loop_does_not():
    """Commanded 1 m/s with wheels 1.2x: the drive's feed-forward alone drives 1.2 m/s (measured
    1.199); its integral loop on the measured speed brings it back to 1.000 (peak 1.18 on the way)."""
    wheel = None
    out = {}
    for ki in (4.0, 1e-12):
        plant, dt = _plant("diff_drive_4x4", 1.0, wheel_radius_scale=1.2)
        plant.drive.ki = ki
        xs = _drive(plant, dt, _hold, 6.0)
        out[ki] = xs[300:, 3].mean(), xs[:, 3].max()
        if ki == 4.0:
            wheel = plant.d.qvel[plant.m.jnt_dofadr[_id(plant.m, mujoco.mjtObj.mjOBJ_JOINT, "wheel_fl")]]
    (v_loop, peak), (v_open, _) = out[4.0], out[1e-12]
    assert v_loop == pytest.approx(1.0, abs=0.005)
    assert peak > 1.1  # the mismatch shows before the loop catches it
    assert v_open == pytest.approx(1.2, abs=0.01)
    assert wheel == pytest.approx(1.0 / (1.2 * 0.15), rel=0.01)  # the loop asks 1/1.2 of the nominal wheel speed


def test_car_wheel_radius_scales_its_speed():
    """The car's drive is feed-forward only: wheels 1.2x (0.8x) give 1.2x (0.8x) the ground speed."""
    speed = {}
    for s in (1.0, 1.2, 0.8):
        plant, dt = _plant("ackermann_1_10", 1.0, wheel_radius_scale=s)
        speed[s] = _drive(plant, dt, _hold, 4.0)[200:, 3].mean()
    assert speed[1.0] == pytest.approx(1.0, abs=0.01)
    assert speed[1.2] / speed[1.0] == pytest.approx(1.2, rel=0.005)
    assert speed[0.8] / speed[1.0] == pytest.approx(0.8, rel=0.005)


def _braking_distance(**scales) -> float:
    """Car from 1.5 m/s, the drive's target speed ramped down at a_max = 2 m/s^2 to 0; distance to rest."""
    plant, dt = _plant("ackermann_1_10", 1.5, **scales)

    def brake(x, t):
        return np.array([-min(2.0, plant.drive.v_cmd / dt), 0.0])

    xs = _drive(plant, dt, brake, 8.0, stop=lambda x, t: t > 0.1 and abs(x[3]) < 0.01)
    assert abs(xs[-1, 3]) < 0.01
    return float(np.hypot(*(xs[-1, :2] - xs[0, :2])))


def test_mass_scale_lengthens_the_car_braking_distance():
    """Measured: 0.581 m nominal, 0.616 m at mass x2, 0.563 m at x0.5 (the rear-wheel velocity servos
    track the ramp with an error that grows with the load)."""
    d = {s: _braking_distance(mass_scale=s) for s in (1.0, 2.0, 0.5)}
    assert d[2.0] > d[1.0] + 0.02
    assert d[0.5] < d[1.0]


def test_friction_scale_lengthens_the_car_braking_distance():
    """Measured: 0.581 m nominal, 1.37 m at friction x0.2 (the rear tyres slide)."""
    assert _braking_distance(friction_scale=0.2) > 2.0 * _braking_distance()


def test_point_mass_mass_scale_halves_its_acceleration():
    """The force drive keeps F = m_nominal a: at mass x2 the puck accelerates at a / 2."""
    v = {}
    for s in (1.0, 2.0):
        plant, dt = _plant("point_mass", 0.0, mass_scale=s)
        xs = _drive(plant, dt, lambda x, t: np.array([0.5, 0.0]), 1.0)
        plant.measure(1.0)
        v[s] = plant.state()[2]
    assert v[1.0] == pytest.approx(0.5, rel=0.02)
    assert v[2.0] / v[1.0] == pytest.approx(0.5, rel=0.01)


def _steer_mean_delay(s: float, target: float, on_floor: bool) -> float:
    """Integral of (target - q) / target over a step of the steering servo target (s)."""
    plant, _ = _plant("ackermann_1_10", 0.0, steering_lag_scale=s)
    m, d = plant.m, plant.d
    if not on_floor:
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_GRAVITY
    q = m.jnt_qposadr[_id(m, mujoco.mjtObj.mjOBJ_JOINT, "steer_fl")]
    d.ctrl[plant.drive.steer] = target
    err = 0.0
    for _ in range(int(round(3.0 * s / m.opt.timestep))):
        err += (target - d.qpos[q]) / target * m.opt.timestep
        mujoco.mj_step(m, d)
    assert d.qpos[q] == pytest.approx(target, rel=1e-3)
    return err


@pytest.mark.parametrize("target", [0.02, 0.3])  # small signal; a slew at the stall torque
def test_steering_lag_scale_stretches_the_servo_response(target):
    """Off the floor the servo's mean delay grows by s (small step: 0.032 s -> 0.064 s, exactly
    (kv + b) / kp); on the floor the unscaled tyre scrub makes it grow by about 1.8 at s = 2."""
    air = {s: _steer_mean_delay(s, target, on_floor=False) for s in (1.0, 2.0, 0.5)}
    if target == 0.02:
        assert air[1.0] == pytest.approx((0.15 + 0.17) / 10.0, rel=0.01)
    assert air[2.0] / air[1.0] == pytest.approx(2.0, rel=0.01)
    assert air[0.5] / air[1.0] == pytest.approx(0.5, rel=0.01)
    floor = {s: _steer_mean_delay(s, target, on_floor=True) for s in (1.0, 2.0)}
    assert 1.6 < floor[2.0] / floor[1.0] < 2.05


@pytest.mark.parametrize("robot, field, value", [
    (r, f, v) for r in ROBOTS for f in FIELDS if f in load_robot(r).vehicle.mismatch_fields
    for v in ({"wheel_radius_scale": (0.6, 1.5), "steering_lag_scale": (0.5, 10.0)}.get(f, (0.1, 10.0)))
])
def test_range_ends_simulate_without_warnings(robot, field, value):
    plant, dt = _plant(robot, 0.5, **{field: value})
    u = (lambda x, t: np.array([0.5, 0.3])) if robot != "point_mass" else (lambda x, t: np.array([0.5, 0.5]))
    xs = _drive(plant, dt, u, 1.0)
    assert np.isfinite(xs).all()
    assert plant.warnings() == {}


def test_plant_override_onto_kinematic_is_checked_again(tmp_path, capsys):
    from c3bf_mj.cli import main
    from conftest import ROOT

    f = tmp_path / "m.yaml"
    f.write_text((ROOT / "scenarios" / "unicycle_turning.yaml").read_text() + "mismatch: {mass_scale: 2.0}\n")
    assert main(["run", str(f), "--plant", "kinematic", "--no-record", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "mismatch" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
