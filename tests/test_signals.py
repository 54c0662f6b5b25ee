"""Signals and files: SIGTERM, SIGHUP and Ctrl-C end a run with its results committed
(``complete: false``, exit 130); no hidden staging folder survives; a stale one (SIGKILL)
is removed by the next run of that name; commits are atomic file by file."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from c3bf_mj.result_folder import ResultFolder, remove_stale, write_atomic
from c3bf_mj.signals import Terminated, deferred, terminate_as_interrupt
from conftest import ROOT

NAME = "long_run"
#: s: long enough that a signal lands mid-run (the kinematic plant runs this scene at about 150x real time)
LONG_S = 3600.0  # (the cap on durations)


def _scene(tmp_path: Path, duration: float) -> Path:
    """unicycle_turning on the kinematic plant, long enough to be interrupted."""
    data = yaml.safe_load((ROOT / "scenarios" / "unicycle_turning.yaml").read_text())
    data.update(name=NAME, plant="kinematic", duration=duration)
    f = tmp_path / f"{NAME}_{duration:g}.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


def _start(tmp_path: Path, out: Path, duration: float = LONG_S) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="disable")
    return subprocess.Popen([sys.executable, "-m", "c3bf_mj.cli", "run", str(_scene(tmp_path, duration)),
                             "--out", str(out)], env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_until_running(p: subprocess.Popen, out: Path, timeout: float = 60.0) -> None:
    """Until the staging folder holds a growing recording (the loop runs), then ~1 s more."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        rrd = [f for f in out.glob(f".{NAME}-*/recording.rrd") if f.stat().st_size > 0]
        if rrd:
            time.sleep(1.0)
            return
        assert p.poll() is None, p.communicate()
        time.sleep(0.1)
    pytest.fail("the run did not start")


def _hidden(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=lambda s: s.name)
def test_a_signal_ends_the_run_with_its_results_committed(sig, tmp_path):
    out = tmp_path / "out"
    p = _start(tmp_path, out)
    _wait_until_running(p, out)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "Traceback" not in err
    s = json.loads((out / NAME / "summary.json").read_text())
    assert s["complete"] is False and "interrupted" in s["reason"]
    assert (signal.Signals(sig).name if sig != signal.SIGINT else "Ctrl-C") in s["reason"]
    assert 0 < s["ticks"] < LONG_S * 100  # (100 Hz control)
    assert {f.name for f in (out / NAME).iterdir()} == {"summary.json", "trace.npz", "scenario.yaml", "recording.rrd"}
    assert _hidden(out) == []


def test_two_ctrl_c_leave_no_staging_folder_and_no_truncated_file(tmp_path):
    out = tmp_path / "out"
    p = _start(tmp_path, out)
    _wait_until_running(p, out)
    p.send_signal(signal.SIGINT)
    time.sleep(0.05)  # the second one lands while the run is being written
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    # 130, or killed by SIGINT (-2, which a shell shows as 130) when the second one came
    # after main() returned, while the interpreter shut down
    assert p.returncode in (130, -signal.SIGINT), err
    assert "Traceback" not in err
    assert _hidden(out) == []
    if (out / NAME).exists():  # committed before the second Ctrl-C: then every file is whole
        assert json.loads((out / NAME / "summary.json").read_text())["complete"] is False
        from c3bf_mj.trace import Trace

        Trace.load(out / NAME / "trace.npz")


def test_a_stale_staging_folder_is_removed_by_the_next_run_of_that_name(tmp_path):
    out = tmp_path / "out"
    p = _start(tmp_path, out)
    _wait_until_running(p, out)
    p.kill()  # SIGKILL: nothing can clean up
    p.communicate(timeout=60)
    stale = _hidden(out)
    assert len(stale) == 1 and stale[0].startswith(f".{NAME}-{p.pid}-")
    other = out / ".another_run-1-abcdefgh"  # another name's folder is not touched
    other.mkdir()
    q = _start(tmp_path, out, duration=1.0)
    _, err = q.communicate(timeout=120)
    assert q.returncode == 0, err
    assert _hidden(out) == [other.name]
    assert json.loads((out / NAME / "summary.json").read_text())["complete"] is True


def test_remove_stale_spares_live_processes_and_other_names(tmp_path):
    mine = tmp_path / f".{NAME}-{os.getpid()}-abcdefgh"
    dead = tmp_path / f".{NAME}-999999999-abcdefgh"
    old = tmp_path / f".{NAME}-old-999999999"
    legacy = tmp_path / f".{NAME}-k2j4_x9q"
    longer = tmp_path / f".{NAME}-x-999999999-abcdefgh"  # staging of the scene named long_run-x
    for d in (mine, dead, old, legacy, longer):
        d.mkdir()
    assert sorted(p.name for p in remove_stale(tmp_path, NAME)) == sorted([dead.name, old.name, legacy.name])
    assert mine.exists() and longer.exists()


def test_discard_removes_the_staging_folder(tmp_path):
    f = ResultFolder(tmp_path, NAME)
    (f.path / "recording.rrd").write_bytes(b"partial")
    f.discard()
    assert list(tmp_path.iterdir()) == []


def test_write_atomic_keeps_the_old_file_when_the_write_fails(tmp_path):
    path = tmp_path / "summary.json"
    path.write_text("old")

    def broken(fh):
        fh.write(b"half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, broken)
    assert path.read_text() == "old"
    write_atomic(path, lambda fh: fh.write(b"new"))
    assert path.read_text() == "new"


def test_deferred_holds_signals_until_the_block_ends():
    done, before = [], signal.getsignal(signal.SIGTERM)
    with terminate_as_interrupt():
        with pytest.raises(Terminated, match="SIGTERM"):
            with deferred():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.05)
                done.append(True)  # reached: the signal waited
        with pytest.raises(KeyboardInterrupt):
            with deferred():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                done.append(True)
    assert done == [True, True]
    assert signal.getsignal(signal.SIGTERM) == before


def test_the_compiled_kernels_run_no_python_in_which_a_signal_could_raise():
    """A signal's handler raises where Python runs; a kernel that returned an array called back into
    Python to box it (``_numba_unpickle``), and a signal landing there became a SystemError instead of
    the interruption. The kernels return scalars only: a run with the guard, the row and clearance
    kernels at work calls no Python from compiled code."""
    import cProfile
    import pstats

    from c3bf_mj.runner import run
    from c3bf_mj.scenario import load_scenario

    scn = load_scenario(ROOT / "scenarios" / "unicycle_overtaking.yaml").with_overrides(plant="kinematic", duration=8.0)
    run(scn)  # compiled (or loaded) first
    profile = cProfile.Profile()
    profile.runcall(run, scn)
    called = {f[2]: v[0] for f, v in pstats.Stats(profile).stats.items()}
    assert called.get("clear_until", 0) > 0 and called.get("_screen_unicycle", 0) > 0  # the kernels ran
    assert called.get("box_clearances", 0) > 0
    assert called.get("_numba_unpickle", 0) == 0
