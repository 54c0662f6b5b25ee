"""The command line: bad files give exit 2 and one line naming the field; nothing is written."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import yaml

from c3bf_mj.cli import main
from conftest import ROOT, SCENARIOS

BASE = ROOT / "scenarios" / "unicycle_turning.yaml"


def _base() -> dict:
    return yaml.safe_load(BASE.read_text())


def _mutate(change):
    d = _base()
    change(d)
    return d


BAD = {
    "missing_field": (lambda d: d.pop("duration"), "duration", "required"),
    "wrong_type": (lambda d: d.update(duration="fast"), "duration", "number"),
    "unknown_key": (lambda d: d["obstacles"][0].update(colour="red"), "obstacles[0].colour", "unknown key"),
    "unknown_robot": (lambda d: d.update(robot="tank"), "robot", "diff_drive_4x4"),
    "negative_radius": (lambda d: d["obstacles"][0]["shape"].update(radius=-0.3), "obstacles[0].shape.radius", "greater than 0"),
    "nan_velocity": (
        lambda d: d["obstacles"][0].update(motion={"type": "constant_velocity", "position": [1, 0], "velocity": [float("nan"), 0]}),
        "obstacles[0].motion.velocity[0]",
        "finite",
    ),
    "unknown_shape": (lambda d: d["obstacles"][0]["shape"].update(type="square"), "obstacles[0].shape", "circle"),
    "missing_shape_type": (lambda d: d["obstacles"][0]["shape"].pop("type"), "obstacles[0].shape", "'ellipse'"),
    "unknown_behavior": (lambda d: d["expect"].update(behavior="dancing"), "expect.behavior", "overtaking"),
    "unknown_filter": (lambda d: d["filter"].update(type="magic"), "filter.type", "c3bf"),
    "waypoints_not_increasing": (
        lambda d: d["obstacles"][0].update(motion={"type": "waypoints", "points": [[0, 0, 0], [0, 1, 1]]}),
        "obstacles[0].motion.points",
        "increasing",
    ),
    "duplicate_obstacle": (lambda d: d["obstacles"].append(dict(d["obstacles"][0])), "obstacles[1].name", "twice"),
    "stanley_on_ugv": (
        lambda d: d.update(reference={"type": "stanley", "path": {"type": "spline", "points": [[0, 0], [1, 0]]}, "v_des": 1.0}),
        "reference.type",
        "ackermann_1_10",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_exits_2_naming_the_field(case, tmp_path, capsys):
    change, field, words = BAD[case]
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_mutate(change)))
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert f"{field}:" in err, err
    assert words in err, err
    assert not out.exists(), "a bad scenario must write nothing"


@pytest.mark.parametrize(
    "text, words",
    [("name: [unclosed\n", "not valid YAML"), ("- just\n- a list\n", "mapping"), ("", "mapping")],
)
def test_malformed_yaml(text, words, tmp_path, capsys):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    assert main(["run", str(f), "--out", str(tmp_path / "out")]) == 2
    assert words in capsys.readouterr().err


def test_missing_file(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.yaml")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_console_script_prints_no_traceback(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_mutate(lambda d: d.update(robot="tank"))))
    p = subprocess.run([sys.executable, "-m", "c3bf_mj.cli", "run", str(f)], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr and "robot" in p.stderr
    assert not (tmp_path / "results").exists()


def test_run_writes_summary_with_the_design_fields(tmp_path, capsys):
    assert main(["run", str(BASE), "--plant", "kinematic", "--out", str(tmp_path)]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("PASSED unicycle_turning") and "behavior=turning" in line
    s = json.loads((tmp_path / "unicycle_turning" / "summary.json").read_text())
    for key in (
        "scenario robot plant filter contacts min_clearance min_h filter_active_fraction "
        "infeasible_steps max_slack solve_us realtime_factor behavior outcome first_sensed_h cone_breaches "
        "margin_breaches progress time_lost versions"
    ).split():
        assert key in s, key
    assert set(s["solve_us"]) == {"p50", "p99"}
    assert (tmp_path / "unicycle_turning" / "trace.npz").exists()
    # a rerun replaces the folder as a whole
    assert main(["run", str(BASE), "--plant", "kinematic", "--filter", "none", "--out", str(tmp_path)]) == 1  # contact
    s2 = json.loads((tmp_path / "unicycle_turning" / "summary.json").read_text())
    assert s2["filter"] == "none" and s2["contacts"] > 0
    assert [p.name for p in tmp_path.iterdir()] == ["unicycle_turning"]


def test_list_prints_every_scenario(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for p in SCENARIOS:
        assert p.stem in out
    assert "diff_drive_4x4" in out and "braking" in out


def test_unwritable_results_folder_is_one_line_not_a_traceback(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["run", str(BASE), "--plant", "kinematic", "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot write results" in err


def _write(tmp_path, change, name="scene.yaml"):
    f = tmp_path / name
    f.write_text(yaml.safe_dump(_mutate(change)))
    return f


def test_exit_status_is_1_with_contact_and_the_line_says_so(tmp_path, capsys):
    assert main(["run", str(BASE), "--plant", "kinematic", "--filter", "none", "--no-record", "--out", str(tmp_path)]) == 1
    line = capsys.readouterr().out
    assert line.startswith("COLLISION (avoidable by brake: first at t=") and " unicycle_turning: " in line


def test_a_scene_without_obstacles_runs_end_to_end_with_its_recording(tmp_path, capsys):
    """MuJoCo plant, recording on: there is no clearance to print (min_clearance null)."""
    f = _write(tmp_path, lambda d: d.update(obstacles=[], duration=1.0))
    assert main(["run", str(f), "--out", str(tmp_path / "out")]) == 0
    line = capsys.readouterr().out
    assert line.startswith("PASSED unicycle_turning") and "min_clearance=n/a" in line
    folder = tmp_path / "out" / "unicycle_turning"
    assert json.loads((folder / "summary.json").read_text())["min_clearance"] is None
    assert (folder / "recording.rrd").stat().st_size > 0


def test_expect_is_optional(tmp_path, capsys):
    f = _write(tmp_path, lambda d: d.pop("expect"))
    assert main(["run", str(f), "--plant", "kinematic", "--no-record", "--out", str(tmp_path / "out")]) == 0
    assert "(expected" not in capsys.readouterr().out
    s = json.loads((tmp_path / "out" / "unicycle_turning" / "summary.json").read_text())
    assert s["expected_behavior"] is None and s["behavior"] == "turning"
    from c3bf_mj.scenario import load_scenario

    scn = load_scenario(f)
    assert scn.expect is None and scn.expected_behavior is None and not scn.collides_unfiltered
    assert main(["list", str(tmp_path)]) == 0
    assert capsys.readouterr().out.split()[:3] == ["unicycle_turning", "diff_drive_4x4", "-"]
