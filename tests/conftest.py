"""Shared fixtures: every scenario file, so a new YAML is covered the moment it lands."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "disable")

ROOT = Path(__file__).resolve().parent.parent
#: every shipped scene: scenarios/*.yaml and the hardware-scale scenes of scenarios/hardware/
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml")) + sorted((ROOT / "scenarios" / "hardware").glob("*.yaml"))


#: modules whose tests take longest, run first so that test workers finish together
SLOW_FIRST = ("test_safety_families.py", "test_table.py", "test_sweep.py", "test_behaviours.py")


def pytest_configure(config):
    """Compile the rollout, QP, row, clearance and MuJoCo kernels once before the test workers start (they then load
    them from the cache instead of each compiling them at once on a fresh checkout)."""
    if not hasattr(config, "workerinput"):
        from c3bf_mj import clearance_kernel, manoeuvre_kernel, mujoco_kernel, qp2_kernel, row_kernel

        manoeuvre_kernel.warm()
        qp2_kernel.warm()
        row_kernel.warm()
        clearance_kernel.warm()
        if mujoco_kernel.AVAILABLE:
            mujoco_kernel.warm()


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the file order otherwise


def scenario_params():
    return [pytest.param(p, id=p.stem) for p in SCENARIOS]


def random_state(model, rng):
    """A state (n,) of ``model`` (a ControlModel): the position x[:2] within 3 m, the heading
    (``model.theta_index``, if any) in [-pi, pi], every other state (speeds, yaw rate) in
    [-1.5, 1.5]; one uniform draw per state, in state order."""
    lo, hi = np.full(model.n, -1.5), np.full(model.n, 1.5)
    lo[:2], hi[:2] = -3.0, 3.0
    if model.theta_index is not None:
        lo[model.theta_index], hi[model.theta_index] = -np.pi, np.pi
    return rng.uniform(lo, hi)


#: scenario (every field, as JSON) -> RunResult: runs shared by the tests that ask for the same scene
_RUNS: dict = {}


@contextlib.contextmanager
def shared_runs():
    """Within the block, ``c3bf_mj.runner.run(scn)`` (no sink) returns the result of the first run
    of an equal scenario in this test process: a run is a function of its scenario (seeded noise),
    so a test that repeats another's scene reads the same result instead of simulating it again."""
    import c3bf_mj.runner as runner

    real = runner.run

    def run(scn, sink=None, *args, **kwargs):
        if sink is not None or args or kwargs:
            return real(scn, sink, *args, **kwargs)
        key = scn.model_dump_json()
        if key not in _RUNS:
            _RUNS[key] = real(scn)
        return _RUNS[key]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(runner, "run", run)
        yield
