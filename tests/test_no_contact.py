"""The heart of the harness: on the MuJoCo plant no robot-obstacle contact ever occurs.

Parametrised over every file in ``scenarios/``: with the C3BF there are zero
contacts over every physics step, the minimum clearance (``mj_geomDistance``,
robot geoms to obstacle geoms) is positive and the behaviour is the expected
one. In the same module, the same scenes with filter ``none`` make contacts
that the monitor counts: the check can fail.
"""

from __future__ import annotations

import numpy as np
import pytest

from c3bf_mj.runner import run
from c3bf_mj.scenario import load_scenario
from conftest import scenario_params


@pytest.mark.parametrize("path", scenario_params())
def test_c3bf_never_touches_an_obstacle_on_mujoco(path):
    scn = load_scenario(path).with_overrides(plant="mujoco")
    res = run(scn)
    s, tr = res.summary, res.trace
    assert s["plant"] == "mujoco"
    assert s["contacts"] == 0, "robot-obstacle penetration in some physics step"
    assert s["min_clearance"] > 0.0 and np.all(tr.clearance > 0.0)
    if scn.expected_behavior is not None:  # a scene without ``expect`` has no behaviour check
        assert s["behavior"] == scn.expected_behavior, f"observed {s['behavior']}"


@pytest.mark.parametrize("path", scenario_params())
def test_without_the_filter_the_monitor_counts_contacts(path):
    scn = load_scenario(path).with_overrides(plant="mujoco", filter_type="none")
    if not scn.collides_unfiltered:
        pytest.skip("this scene does not put an obstacle on the unfiltered path")
    s = run(scn).summary
    assert s["contacts"] > 0
    assert s["min_clearance"] < 0.0
