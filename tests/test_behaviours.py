"""Behaviour labels mean what they say and do not depend on where the run stops.

Every shipped scene keeps its expected label with its duration doubled, on both
plants, and stays contact-free; and the labels' definitions (c3bf_mj/metrics.py)
are each checked with a scene that would have fooled the old ones: a start from
rest is not braking, a reference that reverses by itself is not reversing, a run
with contact gets no avoidance label.
"""

from __future__ import annotations

import pytest

from c3bf_mj.runner import run
from c3bf_mj.scenario import load_scenario, parse_scenario
from conftest import SCENARIOS


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem) for p in SCENARIOS])
def test_the_label_survives_a_run_twice_as_long(path, plant):
    scn = load_scenario(path)
    if scn.expected_behavior is None:
        pytest.skip("no expected behaviour")
    s = run(scn.with_overrides(plant=plant, duration=2 * scn.duration)).summary
    assert s["contacts"] == 0
    assert s["behavior"] == scn.expected_behavior, f"{s['behavior']} at {2 * scn.duration} s ({s['outcome']})"


def _scene(**changes):
    data = {
        "name": "probe", "robot": "diff_drive_4x4", "plant": "kinematic", "duration": 12.0,
        "initial": {"v": 1.0}, "reference": {"type": "velocity_p", "v_des": 1.0},
        "obstacles": [{"name": "barrel", "shape": {"type": "circle", "radius": 0.3},
                       "motion": {"type": "static", "position": [6.0, 0.25]}}],
    }
    data.update(changes)
    return parse_scenario(data)


def test_a_start_from_rest_is_not_braking():
    """Driving off from rest towards an obstacle beyond reach: no label (the old rule said braking)."""
    s = run(_scene(duration=4.0, initial={"v": 0.0}, obstacles=[
        {"name": "far", "shape": {"type": "circle", "radius": 0.3}, "motion": {"type": "static", "position": [30.0, 0.0]}}
    ])).summary
    assert s["behavior"] == "none" and s["outcome"] == "timeout"


def test_braking_from_rest_still_counts_once_the_robot_has_moved():
    """From rest to 0.98 m/s before the barrel (8 m ahead, sensed at 5 m), then braked to rest."""
    s = run(_scene(duration=16.0, initial={"v": 0.0}, obstacles=[
        {"name": "barrel", "shape": {"type": "circle", "radius": 0.3}, "motion": {"type": "static", "position": [8.0, 0.0]}}
    ])).summary
    assert s["behavior"] == "braking" and s["contacts"] == 0 and s["outcome"] == "deadlock"


def test_a_reference_that_reverses_by_itself_is_not_reversing():
    s = run(_scene(duration=4.0, initial={"v": -0.3}, reference={"type": "velocity_p", "v_des": -0.3})).summary
    assert s["behavior"] == "none"


def test_being_shoved_back_is_not_reversing():
    """On MuJoCo a robot at rest rammed by a faster obstacle is pushed backwards (the old rule said
    reversing): contact, so no avoidance label."""
    res = run(_scene(plant="mujoco", duration=4.0, initial={"v": 0.0}, reference={"type": "velocity_p", "v_des": 0.0},
                   filter={"type": "none"}, obstacles=[
        {"name": "rammer", "shape": {"type": "circle", "radius": 0.3},
         "motion": {"type": "constant_velocity", "position": [3.0, 0.0], "velocity": [-1.5, 0.0]}}
    ]))
    s = res.summary
    assert res.trace.x[:, 3].min() < -0.05, "the robot should have been shoved backwards"
    assert s["contacts"] > 0 and s["behavior"] == "none" and s["outcome"] == "struck"


def test_driving_through_an_obstacle_is_not_turning():
    """Filter none on the kinematic plant drives through the barrel and ends beyond it: contact, no label."""
    s = run(_scene(filter={"type": "none"})).summary
    assert s["contacts"] > 0 and s["behavior"] == "none" and s["outcome"] == "collision"
