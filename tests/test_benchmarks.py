"""The benchmark scripts still run against the library (their figures are measured by
``python benchmarks/run_all.py``, not here): the MuJoCo loop against physics alone, and the
plant-gap replay, each on one short scene."""

from __future__ import annotations

import importlib.util
import sys

import numpy as np

from conftest import ROOT


def _load(name: str):
    path = ROOT / "benchmarks" / f"{name}.py"
    sys.path.insert(0, str(path.parent))
    try:
        spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


def test_mujoco_loop_measures_both_rates(tmp_path):
    import yaml

    scene = yaml.safe_load((ROOT / "scenarios" / "unicycle_overtaking.yaml").read_text())
    scene["duration"] = 4.0  # the script runs a scene three times: 4 s of it exercise every step of it
    (tmp_path / "scene.yaml").write_text(yaml.safe_dump(scene))
    loop, physics, res, steps = _load("mujoco_loop").measure(str(tmp_path / "scene.yaml"), 1)
    assert loop > 0 and physics > 0 and steps > 0 and res.summary["complete"]


def test_plant_gap_replays_the_kinematic_inputs_on_mujoco():
    bench = _load("plant_gap")
    from c3bf_mj.runner import run
    from c3bf_mj.scenario import load_scenario

    scn = load_scenario(ROOT / "scenarios" / "bicycle_braking.yaml")
    kin = run(scn.with_overrides(plant="kinematic"))
    rep = bench.replay(scn, kin.trace.u)
    assert rep.shape == kin.trace.x[:, :2].shape
    assert bench.rms(kin.trace.x[:, :2], rep) < 0.05  # the car's open-loop model mismatch is centimetres
    assert np.all(np.isfinite(rep))


def test_the_two_process_ceiling_is_measured_in_fresh_processes():
    """Spawned processes import the script by its own name, as ``python benchmarks/run_all.py`` does."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        ceiling, t1, t2 = importlib.import_module("run_all").two_process_ceiling(1)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    assert t1 > 0 and t2 > 0 and ceiling == 2 * t1 / t2


def test_the_kernel_benchmark_times_both_paths_of_one_scene_for_each_switch():
    import c3bf_mj.manoeuvres as manoeuvres
    import c3bf_mj.safety_layer as safety_layer
    from c3bf_mj.scenario import load_scenario

    bench = _load("kernels")
    scn = load_scenario(ROOT / "scenarios" / "unicycle_overtaking.yaml").with_overrides(plant="kinematic", duration=3.0)
    for kernel in bench.SWITCHES:
        fast, slow = bench.measure(scn, 1, kernel)
        assert fast > 0 and slow > 0
    assert manoeuvres.COMPILED and safety_layer.COMPILED  # both switches back on
    assert sorted({k for k, _, _ in bench.scenes()}) == sorted(bench.SWITCHES) and len(bench.scenes()) == 7


def test_the_benchmark_table_says_which_commit_when_and_how_much_cpu_the_host_took():
    import re
    import time

    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        run_all = importlib.import_module("run_all")
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    start, cpu0 = time.gmtime(), run_all._cpu_times()
    sum(i * i for i in range(200_000))  # some CPU time between the two readings
    line = run_all._provenance(start, cpu0)
    assert re.match(r"Measured on commit ([0-9a-f]{7,}|an unknown commit)", line), line
    assert re.search(r"\d{4}-\d\d-\d\d \d\d:\d\d-\d\d:\d\d UTC", line), line
    assert re.search(r"took (\d+ %|not known)", line), line
    assert "not known" in run_all._provenance(start, None)


def test_the_qp_benchmark_captures_active_and_inactive_ticks_and_leaves_the_kernel_switch_on():
    import c3bf_mj.safety_layer as safety_layer

    active, inactive = _load("filter_qp").captured_ticks(("unicycle_multi_static",))
    assert len(active) > 50 and len(inactive) > 1000  # the inactive ones: asked on the Python float path
    assert safety_layer.COMPILED
