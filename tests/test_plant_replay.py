"""The oracle's check in the physics (``plant_replay.PhysicsReplay``): the run's recorded inputs
replayed on a fresh MuJoCo plant give the recorded states bit for bit, and a manoeuvre the control
model clears can still touch in the physics, which the verdict then says."""

from __future__ import annotations

import numpy as np
import pytest

from c3bf_mj.families import all_scenes
from c3bf_mj.input_files import load_yaml
from c3bf_mj.plant_replay import PhysicsReplay
from c3bf_mj.runner import run
from c3bf_mj.scenario import parse_scenario
from conftest import ROOT


def _delayed_tracked_scene():
    """The shipped tracked crosser with robot-state latency and noise and an actuation delay: x_hat
    differs from x and the inputs reach the actuators two ticks late."""
    data = load_yaml(ROOT / "scenarios" / "unicycle_crossing_tracked.yaml")
    data["perception"]["robot"] = {"position_std": 0.01, "latency": 0.02}
    data["actuation"] = {"delay": 0.02}
    data["duration"] = 3.0
    return parse_scenario(data)


def test_replaying_the_recorded_inputs_gives_the_recorded_physics_bit_for_bit():
    scn = _delayed_tracked_scene()
    res = run(scn)
    tr, spec = res.trace, scn.robot_spec()
    assert not np.array_equal(tr.x[:-1], tr.x_hat) and scn.delay_ticks(scn.actuation.delay) == 2
    replay = PhysicsReplay(scn, spec, spec.control_model(heading=scn.initial.theta), tr, scn.obstacle_field())
    ticks = tr.u.shape[0]
    for i in (0, 1, 37, ticks // 2, ticks):
        replay.advance(i)
        snap = replay.plant.snapshot()
        meas = replay.plant.measure(i / scn.control_hz)
        assert np.array_equal(replay.plant.state(), tr.x[i]), i
        assert np.array_equal(meas.clearance, tr.clearance[i]), i
        replay.plant.restore(snap)
    with pytest.raises(ValueError, match="cannot go back"):
        replay.advance(1)


def test_a_manoeuvre_leaves_the_replay_where_it_was():
    scn = _delayed_tracked_scene()
    tr, spec = run(scn).trace, scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    replay = PhysicsReplay(scn, spec, model, tr, scn.obstacle_field())
    assert replay.avoids(20, "brake") in (True, False)
    replay.advance(40)
    replay.plant.measure(40 / scn.control_hz)
    assert np.array_equal(replay.plant.state(), tr.x[40])


def test_a_swerve_the_model_clears_that_slides_into_the_barrel_is_not_avoidable_in_the_physics():
    """The head-on scan at 1.5 m/s, 1.0 m ahead, offset 0.35 m: the unicycle clears the barrel by
    swerving right (by more than the 5 cm margin); the skid-steer slides sideways in that swerve and
    touches, under the filter and under the swerve held from the start alike."""
    label = "diff_drive_4x4-head_on_scan-clearance1.0-offset0.35"
    fs = next(f for f in all_scenes("diff_drive_4x4", "mujoco", "braking", ("head_on_scan",)) if f.label == label)
    s = run(fs.scenario).summary
    assert s["contacts"] > 0
    assert s["first_contact"]["avoidable_on_model"] is True
    assert s["contact_avoidable"] is False and s["first_contact"]["avoidable_by"] is None
    kin = run(fs.scenario.with_overrides(plant="kinematic")).summary
    assert kin["contacts"] == 0
