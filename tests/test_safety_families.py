"""Issue 9: the filter never drives into an obstacle it could still avoid.

Generated scene families (``c3bf_mj.families``) on both plants for all three
robots: wherever a run makes contact, the avoidability oracle must say the
contact was unavoidable (no manoeuvre on the control model would have kept the
filter's margin, or, on MuJoCo, none that did also missed in the physics:
``tests/test_plant_replay.py``). The same
machinery can fail: with ``backup: none`` (the paper's pure C3BF) a head-on scan
collides where the oracle says braking would have avoided it, and the oracle
calls a stopped robot hit by a faster obstacle unavoidable.
"""

from __future__ import annotations

import pytest

from c3bf_mj.families import FAMILIES, ROBOTS, all_scenes
from c3bf_mj.runner import run
from c3bf_mj.scenario import parse_scenario


def _cases():
    """One case per generated scene (plant, robot, family, index in the family), so the scenes spread
    over test workers; the scene list does not depend on the plant."""
    for plant in ("kinematic", "mujoco"):
        for robot in ROBOTS:
            for family in FAMILIES:
                for index, fs in enumerate(all_scenes(robot, "kinematic", "braking", (family,))):
                    yield pytest.param(robot, plant, family, index, fs.label, id=f"{plant}-{fs.label}")


CASES = list(_cases())


@pytest.mark.parametrize("robot,plant,family,index,label", CASES)
def test_no_avoidable_contact_in_generated_families(robot, plant, family, index, label):
    fs = all_scenes(robot, plant, "braking", (family,))[index]
    assert fs.label == label and fs.scenario.plant == plant
    s = run(fs.scenario).summary
    assert s["complete"]
    if s["contacts"]:
        assert s["contact_avoidable"] in (True, False) and s["first_contact"]["obstacle"]
        assert s["contact_avoidable"] is False, f"avoidable contact: {label} {s['min_clearance']} {s['first_contact']}"
    else:
        assert s["contact_avoidable"] is None and s["first_contact"] is None


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
def test_pure_c3bf_collides_where_braking_would_have_avoided_it(plant):
    """The issue's scan: the UGV at 1 m/s, 0.7 m from a barrel dead ahead (braking needs 0.5 m)."""
    scenes = {b: _ugv_scan(plant, b) for b in ("none", "braking")}
    pure, backed = run(scenes["none"]).summary, run(scenes["braking"]).summary
    assert pure["contacts"] > 0 and pure["contact_avoidable"] is True
    assert pure["first_contact"]["closing_speed"] > 0.1
    assert backed["contacts"] == 0 and backed["min_clearance"] > 0.0


def test_pure_c3bf_is_struck_in_traffic_where_the_backup_is_not():
    """The traffic family can fail: the puck's first draw with ``backup: none`` is struck where a manoeuvre
    would have escaped; with the backup (and its guard against moving obstacles) it makes no contact."""
    pure, backed = (next(fs for fs in all_scenes("point_mass", "kinematic", b, ("traffic",)) if fs.params["draw"] == 0)
                    for b in ("none", "braking"))
    p, b = run(pure.scenario).summary, run(backed.scenario).summary
    assert p["contacts"] > 0 and p["contact_avoidable"] is True
    assert b["contacts"] == 0 and b["min_clearance"] > 0.0


def _ugv_scan(plant, backup):
    from c3bf_mj.families import _front

    return parse_scenario({
        "name": "ugv_scan", "robot": "diff_drive_4x4", "plant": plant, "duration": 6.0,
        "initial": {"v": 1.0}, "reference": {"type": "velocity_p", "v_des": 1.0},
        "filter": {"type": "c3bf", "backup": backup},
        "obstacles": [{"name": "barrel", "shape": {"type": "circle", "radius": 0.3},
                       "motion": {"type": "static", "position": [_front("diff_drive_4x4") + 0.7 + 0.3, 0.0]}}],
        "expect": {"behavior": "braking"},
    })


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
def test_oracle_calls_a_stopped_robot_struck_by_a_faster_obstacle_unavoidable(plant):
    scn = parse_scenario({
        "name": "struck", "robot": "diff_drive_4x4", "plant": plant, "duration": 4.0,
        "initial": {"v": 0.0}, "reference": {"type": "velocity_p", "v_des": 0.0},
        "filter": {"type": "c3bf"},
        "obstacles": [{"name": "rammer", "shape": {"type": "circle", "radius": 0.3},
                       "motion": {"type": "constant_velocity", "position": [3.0, 0.0], "velocity": [-1.5, 0.0]}}],
        "expect": {"behavior": "braking", "collides_unfiltered": False},
    })
    s = run(scn).summary
    assert s["contacts"] > 0
    assert s["contact_avoidable"] is False
    assert s["first_contact"]["obstacle"] == "rammer" and abs(s["first_contact"]["robot_speed"]) < 0.6


def test_the_shipped_failure_scene_collides_and_its_twin_with_the_backup_does_not():
    from conftest import ROOT
    from c3bf_mj.scenario import load_scenario

    folder = ROOT / "scenarios" / "failures"
    for plant in ("kinematic", "mujoco"):
        pure = run(load_scenario(folder / "unicycle_pure_c3bf_collides.yaml").with_overrides(plant=plant)).summary
        backed = run(load_scenario(folder / "unicycle_backup_stops.yaml").with_overrides(plant=plant)).summary
        assert pure["contacts"] > 0 and pure["contact_avoidable"] is True, plant
        assert backed["contacts"] == 0 and backed["min_clearance"] > 0.0, plant


def test_the_car_keeps_clear_of_fast_traffic_in_the_physics():
    """Found by a random search on MuJoCo: 15 crossing and oncoming obstacles at up to 0.83 m/s. While the
    guard accepted plans that kept half the margin on the control model, the car was struck (avoidable:
    braking early enough misses in the physics too); plans that keep the margin keep it clear. Without a
    filter the car collides, so the scene does test something."""
    from conftest import ROOT
    from c3bf_mj.scenario import load_scenario

    scn = load_scenario(ROOT / "tests" / "data" / "bicycle_fast_traffic.yaml")
    assert scn.plant == "mujoco" and scn.filter.backup == "braking"
    s = run(scn).summary
    assert s["contacts"] == 0 and s["min_clearance"] > 0.0
    bare = run(scn.with_overrides(filter_type="none")).summary
    assert bare["contacts"] > 0 and bare["outcome"] == "collision"


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
def test_the_car_escapes_oncoming_traffic_it_was_struck_in(plant):
    """Found by a random search: the car was struck by an oncoming obstacle while backing away, on both
    plants, where a swerve seconds earlier escapes; the guard's swerve plans were verified for a horizon
    only and were dropped when nothing verified. Swerve-then-brake plans verified for good keep it clear;
    without a filter it collides."""
    from conftest import ROOT
    from c3bf_mj.scenario import load_scenario

    scn = load_scenario(ROOT / "tests" / "data" / "bicycle_oncoming_traffic.yaml").with_overrides(plant=plant)
    s = run(scn).summary
    assert s["contacts"] == 0 and s["min_clearance"] > 0.0
    bare = run(scn.with_overrides(filter_type="none")).summary
    assert bare["contacts"] > 0
