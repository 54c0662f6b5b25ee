"""Inputs that cannot crash or hang the harness: every bad one is one line on stderr
("c3bf-mj: error: ..." naming the field), exit status 2 and nothing written; every
valid one runs. The bad files are a catalogue, tests/data/bad_inputs/index.yaml."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from c3bf_mj.cli import main
from c3bf_mj.input_files import MAX_BYTES
from c3bf_mj.scenario import load_scenario
from conftest import ROOT, SCENARIOS

DATA = Path(__file__).resolve().parent / "data"
BAD = DATA / "bad_inputs"
CATALOGUE = yaml.safe_load((BAD / "index.yaml").read_text())
GOOD = sorted((DATA / "good_inputs").glob("*.yaml"))
TURNING = ROOT / "scenarios" / "unicycle_turning.yaml"


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("c3bf-mj: error: "), err
    return err


def test_every_file_of_the_catalogue_is_listed():
    assert sorted(CATALOGUE) == sorted(p.name for p in BAD.iterdir() if p.name != "index.yaml")


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_bad_input_is_one_line_exit_2_and_writes_nothing(name, tmp_path, capsys):
    command, *fragments = CATALOGUE[name]
    out = tmp_path / "out"
    argv = [command, str(BAD / name), "--out", str(out)] + (["--no-progress"] if command == "sweep" else [])
    assert main(argv) == 2
    err = _one_error_line(capsys)
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert not out.exists(), "a bad input must write nothing"


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.stem)
def test_valid_inputs_run(path, tmp_path, capsys):
    assert main(["run", str(path), "--no-record", "--out", str(tmp_path)]) == 0, capsys.readouterr().err
    (folder,) = tmp_path.iterdir()
    assert json.loads((folder / "summary.json").read_text())["complete"] is True


def test_bom_and_exponents_read_as_the_plain_file():
    plain = load_scenario(DATA / "good_inputs" / "bom.yaml")
    exp = load_scenario(DATA / "good_inputs" / "exponents.yaml")
    assert exp.duration == 3.0 and exp.control_hz == 100.0
    assert plain.model_dump() == exp.model_dump()


def _cli(args: list[str], cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess:
    """In a subprocess with a timeout: what is tested here could block."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="disable")
    return subprocess.run([sys.executable, "-m", "c3bf_mj.cli", *args], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=timeout)


@pytest.mark.parametrize("kind", ["fifo", "dev_zero", "directory"])
def test_fifos_devices_and_folders_are_refused_without_blocking(kind, tmp_path):
    if kind == "fifo":
        path = tmp_path / "scene.yaml"
        os.mkfifo(path)  # nothing ever writes to it: opening it to read would block
    elif kind == "dev_zero":
        path = Path("/dev/zero")  # reading it never ends
    else:
        path = tmp_path / "scene.yaml"
        path.mkdir()
    p = _cli(["run", str(path), "--out", str(tmp_path / "out")], tmp_path)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "not a regular file" in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()


def test_a_huge_file_is_refused(tmp_path, capsys):
    f = tmp_path / "huge.yaml"
    f.write_text(TURNING.read_text() + "#" * MAX_BYTES)
    assert main(["run", str(f), "--out", str(tmp_path / "out")]) == 2
    assert f"cap of {MAX_BYTES} bytes" in _one_error_line(capsys)


def test_duplicate_keys_in_a_nested_mapping_are_an_error(tmp_path, capsys):
    f = tmp_path / "dup.yaml"
    f.write_text(TURNING.read_text().replace("v: 1.0}", "v: 1.0, x: 2.0}"))
    assert main(["run", str(f), "--out", str(tmp_path / "out")]) == 2
    assert "duplicate key 'x'" in _one_error_line(capsys)


OPTIONS = {
    "empty_out": (["run", str(TURNING), "--out", ""], "--out", "empty"),
    "connect_without_recording": (["run", str(TURNING), "--no-record", "--connect"], "--connect", "--no-record"),
    "unknown_plant": (["run", str(TURNING), "--plant", "rails"], "--plant", "kinematic"),
    "scheduler_not_an_address": (["sweep", "spec.yaml", "--scheduler", "my cluster"], "--scheduler", "host:port"),
    "scheduler_bad_port": (["sweep", "spec.yaml", "--scheduler", "tcp://10.0.0.5:99999"], "--scheduler", "host:port"),
    "runs_beyond_the_cap": (["sweep", "spec.yaml", "--runs", "1000000"], "--runs", "10000"),
    "runs_not_a_number": (["sweep", "spec.yaml", "--runs", "many"], "--runs", "whole number"),
    "workers_beyond_the_cap": (["sweep", "spec.yaml", "--workers", "1000"], "--workers", "64"),
    "sweep_empty_out": (["sweep", "spec.yaml", "--out", ""], "--out", "empty"),
    "missing_argument": (["run"], "scenario", "required"),
}


@pytest.mark.parametrize("case", sorted(OPTIONS))
def test_bad_options_are_one_line_exit_2_and_write_nothing(case, tmp_path, capsys, monkeypatch):
    argv, option, words = OPTIONS[case]
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = _one_error_line(capsys)
    assert option in err and words in err, err
    assert list(tmp_path.iterdir()) == []


def test_a_valid_scheduler_address_passes_the_option_check(tmp_path, capsys):
    # a well-formed address gets as far as the (missing) sweep file
    assert main(["sweep", str(tmp_path / "nope.yaml"), "--scheduler", "127.0.0.1:8786"]) == 2
    assert "cannot read" in _one_error_line(capsys)


def test_list_reports_a_bad_file_on_its_own_line_and_lists_the_rest(tmp_path, capsys):
    for p in SCENARIOS[:3]:
        shutil.copy(p, tmp_path)
    shutil.copy(BAD / "binary.yaml", tmp_path / "a_binary.yaml")
    shutil.copy(BAD / "radius_huge.yaml", tmp_path / "z_radius.yaml")
    assert main(["list", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 2 and "a_binary.yaml" in err[0] and "obstacles[0].shape.radius" in err[1], err
    listed = [line.split()[0] for line in captured.out.strip().splitlines()]
    assert listed == [load_scenario(p).name for p in SCENARIOS[:3]]
