"""State estimation and low-level mapping on the MuJoCo plant.

- In steady turning the UGV's achieved yaw rate is within 10% of the commanded one.
- At low speed the car's achieved path curvature is within 10% of the bicycle model's.
- The estimate x_hat from the chassis sensors matches the simulator's own state.
"""

from __future__ import annotations

import numpy as np
import pytest

from c3bf_mj.plants.mujoco import MujocoPlant
from c3bf_mj.robots import load_robot
from c3bf_mj.scenario import parse_scenario


def _empty_scene(robot: str, v0: float):
    return parse_scenario(
        {
            "name": "drive_check",
            "robot": robot,
            "duration": 1.0,
            "initial": {"v": v0},
            "reference": {"type": "velocity_p", "v_des": v0},
            "expect": {"behavior": "passing", "collides_unfiltered": False},
        }
    )


def _plant(robot: str, v0: float):
    spec = load_robot(robot)
    model = spec.control_model()
    scn = _empty_scene(robot, v0)
    x0 = np.zeros(model.n)
    x0[3 if robot != "point_mass" else 2] = v0
    return MujocoPlant(scn, spec, model, x0), model, 1.0 / scn.control_hz


def _drive(plant, dt, inputs_at, seconds):
    xs = []
    for i in range(int(seconds / dt)):
        plant.measure(i * dt)
        x = plant.state()
        xs.append(x)
        plant.apply(inputs_at(x, i * dt), i * dt, dt)
    return np.array(xs)


@pytest.mark.parametrize("v, omega", [(0.5, 0.4), (0.5, 1.0), (1.0, 0.6), (0.0, 0.8), (1.2, -1.2)])
def test_ugv_steady_turn_yaw_rate_within_10_percent(v, omega):
    plant, model, dt = _plant("diff_drive_4x4", v)
    ramp = 1.0  # s to reach the commanded yaw rate with alpha = omega / ramp

    def u(x, t):
        return np.array([0.0, omega / ramp if t < ramp else 0.0])

    xs = _drive(plant, dt, u, 6.0)
    steady = xs[int(3.0 / dt) :]
    achieved = steady[:, 4].mean()
    assert abs(achieved - omega) <= 0.1 * abs(omega), f"achieved {achieved:.3f} rad/s for {omega}"
    assert abs(steady[:, 3].mean() - v) <= 0.05 + 0.1 * v
    assert not plant.warnings()


@pytest.mark.parametrize("beta", [0.05, -0.1, 0.15])
def test_car_low_speed_curvature_within_10_percent_of_bicycle(beta):
    plant, model, dt = _plant("ackermann_1_10", 0.5)
    xs = _drive(plant, dt, lambda x, t: np.array([0.0, beta]), 5.0)
    steady = xs[int(2.0 / dt) :]
    curvature = np.mean(np.gradient(np.unwrap(steady[:, 2]), dt) / steady[:, 3])
    expected = np.sin(beta) / model.l_r  # bicycle: theta' = v sin(beta) / l_r
    assert abs(curvature - expected) <= 0.1 * abs(expected), f"{curvature:.3f} vs {expected:.3f} 1/m"
    assert not plant.warnings()


@pytest.mark.parametrize("robot", ["diff_drive_4x4", "ackermann_1_10", "point_mass"])
def test_sensor_estimate_matches_the_simulator(robot):

    plant, model, dt = _plant(robot, 0.6)
    rng = np.random.default_rng(1)
    lo, hi = model.u_min, model.u_max
    for i in range(150):
        plant.measure(i * dt)
        x = plant.state()
        m, d = plant.m, plant.d
        if robot == "point_mass":
            assert np.allclose(x[:2], d.xpos[plant.chassis][:2], atol=1e-9)
        else:
            jid = m.body_jntadr[plant.chassis]
            q = d.qpos[m.jnt_qposadr[jid] : m.jnt_qposadr[jid] + 7]
            assert np.allclose(x[:2], q[:2], atol=1e-9)
            yaw = np.arctan2(2 * (q[3] * q[6] + q[4] * q[5]), 1 - 2 * (q[5] ** 2 + q[6] ** 2))
            assert abs(np.angle(np.exp(1j * (x[2] - yaw)))) < 1e-9
        plant.apply(rng.uniform(lo, hi) * 0.5, i * dt, dt)
    assert np.all(np.isfinite(x))


def test_filter_bounds_come_from_the_model_numerics():
    import mujoco

    for name in ("diff_drive_4x4", "ackermann_1_10", "point_mass"):
        spec = load_robot(name)
        m = mujoco.MjModel.from_xml_path(str(spec.model_path))
        num = {m.numeric(i).name: np.array(m.numeric(i).data) for i in range(m.nnumeric)}
        assert tuple(num["c3bf_speed_range"]) == spec.speed_range
        if spec.kind == "bicycle":
            a_max, delta_max = num["c3bf_input_max"]
            assert spec.u_max[0] == a_max
            assert np.isclose(spec.u_max[1], np.arctan(spec.l_r / (spec.l_f + spec.l_r) * np.tan(delta_max)))
        else:
            assert np.array_equal(spec.u_max, num["c3bf_input_max"])
        assert np.array_equal(spec.u_min, -spec.u_max)


def test_stored_skid_factor_matches_a_fresh_calibration():
    import mujoco

    from c3bf_mj.plants.calibration import calibrate_skid_factor
    from c3bf_mj.plants.mujoco import skid_factor_of

    spec = load_robot("diff_drive_4x4")
    chi, samples = calibrate_skid_factor(spec)
    stored = skid_factor_of(mujoco.MjModel.from_xml_path(str(spec.model_path)))
    assert all(s.omega > 0 for s in samples)
    assert abs(stored / chi - 1.0) < 0.10, f"stored {stored}, fresh {chi:.3f}: recalibrate the model"
    assert chi > 1.2, "a skid-steer robot yaws slower than its geometric track predicts"


def _car_targets(drive, u, dt):
    """The car's actuator targets as arrays (the formulation its float path replaced)."""
    v_cmd = float(np.clip(drive.v_cmd + u[0] * dt, *drive.v_range))
    delta = float(np.clip(drive.bicycle.delta_from_beta(u[1]), -drive.delta_max, drive.delta_max))
    left, right = drive.steering_angles(delta)
    kappa = np.tan(delta) / drive.bicycle.wheelbase
    wheels = np.array([1.0 - kappa * 0.5 * drive.track, 1.0 + kappa * 0.5 * drive.track]) * v_cmd / drive.radius
    ctrl = np.zeros(drive.model.nu)
    ctrl[drive.steer] = np.clip([left, right], drive.lo[drive.steer], drive.hi[drive.steer])
    ctrl[drive.drive] = np.clip(wheels, drive.lo[drive.drive], drive.hi[drive.drive])
    return v_cmd, ctrl


def _puck_targets(drive, u, x_hat):
    return np.clip(drive.mass * np.asarray(u) + drive.damping * x_hat[2:4], drive.lo, drive.hi)


@pytest.mark.parametrize("robot", ["ackermann_1_10", "point_mass"])
def test_the_drives_in_floats_give_the_array_formulas_bits(robot):
    """The car's and the puck's drives map u to actuator targets in floats; the same bits as their array
    formulas (numpy's clip, its tan and arctan), saturated, zero and signed-zero inputs included."""
    plant, model, dt = _plant(robot, 0.5)
    drive, data = plant.drive, plant.d
    rng = np.random.default_rng(6)
    for i in range(3000):
        u = rng.uniform(-1.0, 1.0, 2) * rng.choice([0.1, 1.0, 30.0])
        if i % 40 == 0:
            u = np.array([-0.0, 0.0])
            if robot == "ackermann_1_10":
                drive.v_cmd = 0.0
        x_hat = rng.normal(size=model.n) * rng.choice([0.0, 1.0])
        if robot == "ackermann_1_10":
            v_cmd, want = _car_targets(drive, u, dt)
            drive(u, x_hat, dt, data)
            assert drive.v_cmd == v_cmd
            got = data.ctrl
        else:
            want = _puck_targets(drive, u, x_hat)
            drive(u, x_hat, dt, data)
            got = data.ctrl[drive.ids]
        assert got.tobytes() == want.tobytes(), (u, got, want)
