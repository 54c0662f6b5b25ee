"""Invariance against recovery, margin breaches on the true state, and progress
(c3bf_mj/metrics.py), on hand-made arrays and on runs."""

from __future__ import annotations

import numpy as np
import pytest

from c3bf_mj.metrics import Route, free_distance, invariance, margin_breaches, progress
from c3bf_mj.runner import run
from c3bf_mj.scenario import Noise, load_scenario, parse_scenario
from conftest import ROOT


def test_first_sensed_h_and_breaches_after_recovery_only():
    #            not sensed, recovering (h < 0), recovered, breach, ok, gone, back below 0 (a new recovery)
    h = np.array([-5.0, -0.4, -0.1, 0.2, -0.05, 0.1, -3.0, -0.2, 0.3])[:, None]
    sensed = np.array([0, 1, 1, 1, 1, 1, 0, 1, 1], dtype=bool)[:, None]
    first, breaches = invariance(h, sensed)
    assert first == [-0.4] and breaches == 1
    never, none = invariance(h, np.zeros_like(sensed))
    assert never == [None] and none == 0


def test_breaches_are_ticks_with_any_obstacle_breaching():
    h = np.array([[0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]])
    first, breaches = invariance(h, np.ones_like(h, dtype=bool))
    assert first == [0.1, 0.1] and breaches == 2


def test_margin_breaches_count_sensed_ticks_inside_the_circle():
    p = np.array([[0.0, 0.0], [0.5, 0.0], [0.9, 0.0]])
    c = np.ones((3, 1, 2)) * [1.0, 0.0]
    assert margin_breaches(p, c, np.array([0.6]), np.ones((3, 1), dtype=bool)) == 2
    assert margin_breaches(p, c, np.array([0.6]), np.array([[1], [0], [0]], dtype=bool)) == 0


def test_margin_breaches_are_counted_on_the_true_state_not_the_estimate():
    """With position noise the estimate enters the cone's circle while the true state stays out."""
    scn = load_scenario(ROOT / "scenarios" / "bicycle_turning.yaml").with_overrides(
        plant="kinematic", noise=Noise(position_std=0.05, velocity_std=0.05))
    res = run(scn)
    assert res.trace.inside.any(axis=1).sum() > 0, "the estimate should breach (else the test cannot fail)"
    assert res.summary["margin_breaches"] == 0


def test_free_distance_is_the_speed_law_integrated():
    t = np.linspace(0.0, 6.0, 60001)
    for v0, k1 in ((0.0, 1.0), (0.0, 3.0), (1.5, 2.0), (1.0, 1.0)):
        v, s = v0, [0.0]
        for _ in t[1:]:
            a = np.clip(k1 * (1.0 - v), -1.0, 1.0)
            s.append(s[-1] + (v + 0.5 * a * 1e-4) * 1e-4)
            v += a * 1e-4
        assert free_distance(t, v0, 1.0, k1, -1.0, 1.0) == pytest.approx(np.array(s), abs=1e-3), (v0, k1)


def test_progress_and_time_lost():
    assert progress(10.0, 10.0, 1.0, 1.0, 1.0, (-1.0, 1.0)) == pytest.approx((1.0, 0.0), abs=1e-9)
    assert progress(7.0, 10.0, 1.0, 1.0, 1.0, (-1.0, 1.0)) == pytest.approx((0.7, 3.0), abs=1e-9)
    assert progress(-2.0, 10.0, 1.0, 1.0, 1.0, (-1.0, 1.0)) == pytest.approx((-0.2, 10.0))
    assert progress(3.0, 10.0, 0.0, 0.0, 1.0, (-1.0, 1.0)) == (None, None)


def _free(path, plant, **initial):
    scn = load_scenario(path)
    return scn.model_copy(update={"obstacles": [], "plant": plant,
                                  "initial": scn.initial.model_copy(update=initial)})


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
@pytest.mark.parametrize("name, initial", [("unicycle_turning", {}), ("unicycle_turning", {"v": 0.0}),
                                           ("bicycle_stanley_spline", {}), ("point_mass_turning", {"v": 0.0})])
def test_without_obstacles_nothing_is_lost(name, initial, plant):
    """Straight routes and the Stanley spline, from v_des and from rest: progress as the speed law
    allows, time lost ~ 0 (Stanley cuts the spline by a few cm; MuJoCo's drives lag the control model)."""
    s = run(_free(ROOT / "scenarios" / f"{name}.yaml", plant, **initial)).summary
    assert abs(s["time_lost"]) < (0.05 if plant == "kinematic" else 0.15), s["time_lost"]
    assert s["progress"] > (0.99 if not initial else 0.9) and s["outcome"] == "passed"


def test_route_coordinate_along_a_path_continues_past_its_end():
    r = Route.path(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), np.zeros(3), np.array([0.0, 1.0, 2.0]))
    along, off = r.project(np.array([[1.2, 0.3], [5.0, -1.0], [-1.0, 0.0]]))
    assert along == pytest.approx([1.2, 5.0, -1.0]) and off == pytest.approx([0.3, 1.0, 0.0])
    line = Route.line((1.0, 1.0), np.pi / 2)
    along, off = line.project(np.array([[1.0, 3.0], [0.0, 0.0]]))
    assert along == pytest.approx([2.0, -1.0]) and off == pytest.approx([0.0, 1.0])


def test_a_parsed_scene_has_a_default_deadlock_window():
    data = {"name": "x", "robot": "point_mass", "duration": 1.0, "reference": {"type": "velocity_p", "v_des": 1.0},
            "expect": {"behavior": "braking"}}
    assert parse_scenario(data).expect.deadlock_s == 5.0
