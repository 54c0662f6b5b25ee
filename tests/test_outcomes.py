"""Each outcome (c3bf_mj/metrics.py) from a small scene that produces it.

Scenes are built from dicts on the kinematic plant (quick); the struck scene also
runs on MuJoCo, where the obstacle shoves the robot.
"""

from __future__ import annotations

import pytest

from c3bf_mj.runner import TraceSink, run
from c3bf_mj.scenario import parse_scenario

BARREL = {"type": "circle", "radius": 0.3}


def _scene(**changes):
    data = {
        "name": "outcome", "robot": "diff_drive_4x4", "plant": "kinematic", "duration": 12.0,
        "initial": {"v": 1.0}, "reference": {"type": "velocity_p", "v_des": 1.0},
        "obstacles": [{"name": "barrel", "shape": BARREL, "motion": {"type": "static", "position": [6.0, 0.25]}}],
    }
    data.update(changes)
    return parse_scenario(data)


def _dead_ahead(**changes):
    return _scene(obstacles=[{"name": "barrel", "shape": BARREL, "motion": {"type": "static", "position": [3.0, 0.0]}}],
                  **changes)


def test_driving_into_an_obstacle_is_a_collision():
    s = run(_scene(filter={"type": "none"})).summary
    assert s["outcome"] == "collision" and s["contacts"] > 0
    assert s["first_contact"]["robot_approach"] > 0.9  # it drove in at about v_des


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
def test_an_obstacle_driving_into_a_robot_at_rest_strikes_it(plant):
    s = run(_scene(plant=plant, duration=4.0, initial={"v": 0.0}, reference={"type": "velocity_p", "v_des": 0.0},
                   obstacles=[{"name": "rammer", "shape": BARREL,
                               "motion": {"type": "constant_velocity", "position": [3.0, 0.0], "velocity": [-1.5, 0.0]}}])
            ).summary
    assert s["outcome"] == "struck" and s["contacts"] > 0
    fc = s["first_contact"]
    assert fc["robot_approach"] <= 0.05 and fc["obstacle_approach"] > 1.0


def test_standing_before_a_barrel_dead_ahead_while_asked_to_move_is_a_deadlock():
    s = run(_dead_ahead()).summary
    assert s["outcome"] == "deadlock" and s["behavior"] == "braking" and s["contacts"] == 0
    assert s["progress"] < 0.2 and s["time_lost"] > 9.0


def test_the_deadlock_window_is_expect_deadlock_s():
    """The robot stands from about 3.5 s: 8 s of standing is not the last 10 s."""
    s = run(_dead_ahead(expect={"behavior": "braking", "deadlock_s": 10.0})).summary
    assert s["outcome"] == "timeout"


def test_a_robot_told_to_stand_is_not_deadlocked():
    s = run(_dead_ahead(initial={"v": 0.0}, reference={"type": "velocity_p", "v_des": 0.0})).summary
    assert s["outcome"] == "timeout" and s["progress"] is None and s["behavior"] == "none"


def test_getting_past_every_obstacle_is_passed():
    s = run(_scene()).summary
    assert s["outcome"] == "passed" and s["behavior"] == "turning"
    assert 0.9 < s["progress"] < 1.0 and 0.0 < s["time_lost"] < 1.5


def test_still_short_of_the_obstacle_at_the_end_is_a_timeout():
    s = run(_scene(duration=3.0)).summary
    assert s["outcome"] == "timeout" and s["contacts"] == 0


def test_an_obstacle_off_the_route_need_not_be_passed():
    """A barrel 3 m to the side and far ahead is not on the route: the run passed."""
    s = run(_scene(duration=6.0, obstacles=[
        {"name": "aside", "shape": BARREL, "motion": {"type": "static", "position": [30.0, 3.0]}}])).summary
    assert s["outcome"] == "passed"


class _Interrupt(TraceSink):
    """Ctrl-C once, 2 s into the run."""

    fired = False

    def chunk(self, trace, start, stop):
        if stop > 200 and not self.fired:
            self.fired = True
            raise KeyboardInterrupt


def test_an_interrupted_run_is_incomplete():
    s = run(_scene(), _Interrupt()).summary
    assert s["complete"] is False and s["outcome"] == "incomplete"


@pytest.mark.parametrize("when", ["controller", "sink"])
def test_a_run_ended_by_an_exception_keeps_every_tick_it_finished(when):
    """The loop stores a chunk's tick records at a time: a run ended mid-chunk (a reference that raises
    at tick 437) or at a chunk's end (a sink that raises) keeps, column for column, the ticks of the
    uninterrupted run up to there, and no tick past them."""
    from dataclasses import fields

    import numpy as np

    from c3bf_mj.runner import make_controller
    from c3bf_mj.trace import Trace

    scn = _dead_ahead()
    full = run(scn).trace
    spec = scn.robot_spec()
    control = make_controller(scn, spec.control_model(heading=scn.initial.theta))
    calls = {"n": 0}

    def reference(x_hat, t):
        calls["n"] += 1
        if calls["n"] == 438 and when == "controller":
            raise RuntimeError("reference broke")
        return control(x_hat, t)

    class Breaks(TraceSink):
        def chunk(self, trace, start, stop):
            if stop == 450 and when == "sink":
                raise RuntimeError("sink broke")

    res = run(scn, Breaks(), reference=reference)
    kept = 437 if when == "controller" else 450
    assert res.summary["complete"] is False and res.trace.u.shape[0] == kept
    for f in fields(Trace):
        if f.name != "filter_us":
            got, want = getattr(res.trace, f.name), getattr(full, f.name)
            np.testing.assert_array_equal(got, want[:got.shape[0]], err_msg=f.name)
