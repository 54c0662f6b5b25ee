"""Perception, latency and actuation delay (issue 11): the tracker, exact delays, validation."""

from __future__ import annotations

import numpy as np
import pytest

from c3bf_mj.errors import ScenarioError
from c3bf_mj.obstacles import Circle, ConstantVelocity, Obstacle, ObstacleField
from c3bf_mj.perception import ConstantVelocityKalman, DelayLine, ObstaclePerceiver
from c3bf_mj.runner import run
from c3bf_mj.scenario import ObstaclePerception, parse_scenario


def _scene(**extra):
    data = {
        "name": "perceived", "robot": "diff_drive_4x4", "plant": "kinematic", "duration": 3.0,
        "initial": {"v": 0.5}, "reference": {"type": "velocity_p", "v_des": 0.5},
        "obstacles": [{"name": "walker", "shape": {"type": "circle", "radius": 0.3},
                       "motion": {"type": "constant_velocity", "position": [4.0, 1.5], "velocity": [0.0, -0.5]}}],
    }
    for key, value in extra.items():
        data[key] = value
    return parse_scenario(data)


@pytest.mark.parametrize("seed", range(10))
def test_tracker_velocity_converges_within_its_own_three_sigma(seed):
    rng = np.random.default_rng(seed)
    v = rng.uniform(-1, 1, 2)
    c0 = rng.uniform(-3, 3, 2)
    kf = None
    for j in range(40):
        t = j / 20.0
        z = c0 + v * t + rng.standard_normal(2) * 0.05
        if kf is None:
            kf = ConstantVelocityKalman(z, t, 0.05, 0.05)
        else:
            kf.update(z, t)
    err = kf.s[2:] - v
    sd = np.sqrt(np.diag(kf.P)[2:])
    assert np.all(np.abs(err) <= 3.0 * sd), (err, sd)
    assert np.all(sd < 0.2)  # and the estimate has become informative


def test_perceiver_waits_for_the_first_measurement_and_then_tracks():
    field = ObstacleField([Obstacle("w", Circle(0.3), ConstantVelocity((0.0, 0.0), (1.0, 0.0)))])
    spec = ObstaclePerception(type="tracker", rate_hz=10.0, position_std=0.0, latency=0.15)
    p = ObstaclePerceiver(field, spec, seed=0)
    p(0.1)
    assert not p.known[0]  # the t = 0 measurement arrives at 0.15 s
    est = p(0.2)
    assert p.known[0] and est.c[0, 0] == pytest.approx(0.0, abs=1e-6)  # one detection: velocity still 0
    est = p(2.0)
    np.testing.assert_allclose(est.c[0], [2.0, 0.0], atol=1e-3)  # exact measurements: predicted to t
    np.testing.assert_allclose(est.cd[0], [1.0, 0.0], atol=1e-3)


def test_dropout_loses_measurements():
    """With 90 % of measurements lost the estimate is less certain than with none lost."""
    field = ObstacleField([Obstacle("w", Circle(0.3), ConstantVelocity((0.0, 0.0), (1.0, 0.0)))])
    sigma = {}
    for dropout in (0.0, 0.9):
        spec = ObstaclePerception(type="tracker", rate_hz=10.0, position_std=0.05, latency=0.0, dropout=dropout)
        p = ObstaclePerceiver(field, spec, seed=3)
        p(10.0)
        sigma[dropout] = p.sigma[0]
    assert 0.0 < sigma[0.0] < sigma[0.9]


def test_delay_line_is_the_shifted_stream():
    d = DelayLine(3, np.zeros(2))
    out = [d.push(np.array([i, -i], float))[0] for i in range(1, 8)]
    assert out == [0, 0, 0, 1, 2, 3, 4]
    same = DelayLine(0, np.zeros(1))
    a = np.ones(1)
    assert same.push(a) is a


def test_robot_latency_shifts_the_estimate_by_whole_ticks():
    scn = _scene(perception={"robot": {"latency": 0.05}})
    tr = run(scn).trace
    np.testing.assert_array_equal(tr.x_hat[5:], tr.x[: tr.x_hat.shape[0] - 5])
    np.testing.assert_array_equal(tr.x_hat[:5], np.repeat(tr.x[:1], 5, axis=0))


def test_actuation_delay_applies_the_filter_output_three_ticks_late():
    from c3bf_mj.robots import load_robot

    scn = _scene(actuation={"delay": 0.03})
    tr = run(scn).trace
    model = load_robot("diff_drive_4x4").control_model()
    applied = np.vstack([np.zeros((3, 2)), tr.u[:-3]])
    for i in range(tr.u.shape[0]):
        np.testing.assert_allclose(tr.x[i + 1], model.step(tr.x[i], applied[i], 0.01), atol=1e-12)


def test_ground_truth_perception_reports_the_true_obstacles():
    tr = run(_scene()).trace
    np.testing.assert_array_equal(tr.obstacle_c_hat, tr.obstacle_c[:-1])
    assert np.all(tr.obstacle_sigma == 0.0)


def test_tracker_run_sees_estimates_not_the_truth():
    scn = _scene(perception={"obstacles": {"type": "tracker", "rate_hz": 20, "position_std": 0.05, "latency": 0.1}})
    tr = run(scn).trace
    assert not tr.sensed[:10].any()  # nothing before the first measurement arrives (0.1 s)
    err = np.linalg.norm(tr.obstacle_c_hat[50:] - tr.obstacle_c[50:-1], axis=2)
    assert 0.0 < err.max() < 0.3
    assert np.all(tr.obstacle_sigma[50:] > 0.0)


def test_uncertainty_margin_grows_the_radius():
    from c3bf_mj.barriers import ObstacleStates
    from c3bf_mj.runner import inflate

    scn = _scene(filter={"margin_policy": "uncertainty", "margin_k": 2.0},
                 perception={"robot": {"latency": 0.02}}, actuation={"delay": 0.03})
    obs = ObstacleStates(np.array([[2.0, 0.0]]), np.array([[-1.0, 0.0]]), np.zeros((1, 2)), np.array([0.3]))
    grown = inflate(obs, scn, np.array([0.1]), np.zeros(2), np.array([1.0, 0.0]))
    assert grown.radius[0] == pytest.approx(0.3 + 2.0 * 0.1 + 2.0 * 0.05)  # closing at 2 m/s, 50 ms


def test_noise_section_still_works_as_robot_perception():
    scn = _scene(noise={"position_std": 0.01})
    assert scn.robot_perception.position_std == 0.01


@pytest.mark.parametrize("extra,field", [
    ({"perception": {"obstacles": {"position_std": -0.1}}}, "perception.obstacles.position_std"),
    ({"perception": {"obstacles": {"rate_hz": 0}}}, "perception.obstacles.rate_hz"),
    ({"perception": {"obstacles": {"dropout": 1.0}}}, "perception.obstacles.dropout"),
    ({"perception": {"obstacles": {"dropout": -0.1}}}, "perception.obstacles.dropout"),
    ({"perception": {"obstacles": {"type": "lidar"}}}, "perception.obstacles.type"),
    ({"perception": {"robot": {"latency": 0.015}}}, "perception.robot.latency"),
    ({"actuation": {"delay": 0.005}}, "actuation.delay"),
    ({"actuation": {"delay": -0.01}}, "actuation.delay"),
    ({"filter": {"margin_policy": "huge"}}, "filter.margin_policy"),
    ({"noise": {"position_std": 0.1}, "perception": {"robot": {"position_std": 0.1}}}, "noise"),
])
def test_bad_perception_fields_name_the_field(extra, field):
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.")):
        _scene(**extra)
