"""Monte Carlo sweeps: validation, determinism across execution paths, failures isolated."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from c3bf_mj.cli import main
from c3bf_mj.sweep import aggregate_rows, clopper_pearson, load_sweep, rate_text, run_seed, write_sweeps_md
from conftest import ROOT

SWEEPS = sorted((ROOT / "scenarios" / "sweeps").glob("*.yaml"))


def _spec(tmp_path: Path, **extra) -> Path:
    """A small, fast sweep on the kinematic plant around unicycle_turning."""
    base = yaml.safe_load((ROOT / "scenarios" / "unicycle_turning.yaml").read_text())
    base.update(plant="kinematic", duration=8.0)
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    spec = {
        "name": "small_mc",
        "base": "base.yaml",
        "runs": 8,
        "seed": 3,
        "filters": ["c3bf", "none"],
        "vary": {
            "obstacles[0].motion.position[1]": {"uniform": [-0.4, 0.4]},
            "initial.v": {"normal": [1.0, 0.05]},
            "filter.gamma": {"grid": [0.5, 1.0]},
        },
    }
    spec.update(extra)
    path = tmp_path / "small_mc.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def _rows(folder: Path) -> list[dict]:
    with open(folder / "runs.csv") as fh:
        return list(csv.DictReader(fh))


def test_shipped_sweeps_load_and_have_enough_runs():
    assert {p.stem for p in SWEEPS} >= {"unicycle_overtaking_mc", "unicycle_crossing_mc", "bicycle_multi_car_mc"}
    assert any("point_mass" in p.stem for p in SWEEPS)
    for p in SWEEPS:
        sw = load_sweep(p)
        if p.stem.endswith("_mc"):  # Monte Carlo: many runs, against the unfiltered robot
            assert sw.spec.runs >= 200, p.name
            assert "none" in sw.spec.filters and "c3bf" in sw.spec.filters
        else:  # a measurement over a grid (cone_radius_*): every cell equally often
            cells = int(np.prod([len(v) for _, v in sw.grid]))
            assert sw.grid and sw.spec.runs % cells == 0 and sw.spec.runs >= 2 * cells, p.name


def test_draws_depend_only_on_seed_and_run(tmp_path):
    path = _spec(tmp_path)
    sw, fresh = load_sweep(path), load_sweep(path)
    later = [fresh.params(i) for i in (7, 6, 5)]  # another object, other runs drawn first
    assert sw.params(5) == later[2] and sw.params(6) == later[1]
    assert sw.params(5) != sw.params(6)
    # run i's draws are numpy's default_rng([seed, i]) in the order the fields are written (grid fields draw nothing)
    rng = np.random.default_rng([3, 5])
    expected = {"obstacles[0].motion.position[1]": rng.uniform(-0.4, 0.4), "initial.v": rng.normal(1.0, 0.05),
                "filter.gamma": 1.0, "seed": run_seed(3, 5)}
    assert sw.params(5) == expected
    assert [sw.params(i)["filter.gamma"] for i in range(4)] == [0.5, 1.0, 0.5, 1.0]
    assert sw.scenario(2, "c3bf").obstacles[0].motion.position[1] == sw.params(2)["obstacles[0].motion.position[1]"]


def _start_cluster(tmp_path):
    """A real Dask scheduler and one worker process on loopback."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    log = open(tmp_path / "dask.log", "w")
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard"], stdout=log, stderr=log, env=env)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nworkers", "2",
                               "--nthreads", "1", "--no-dashboard"], stdout=log, stderr=log, env=env)
    from distributed import Client

    deadline = time.time() + 60
    while True:
        try:
            with Client(addr, timeout=5) as c:
                c.wait_for_workers(2, timeout=30)
            break
        except Exception:
            if time.time() > deadline:
                raise
            time.sleep(0.5)
    return addr, [worker, sched]


def _stop(addr, procs):
    """Shut the cluster down through its scheduler (2-3 s; SIGTERM to the nanny takes 8), else terminate it."""
    from distributed import Client

    try:
        with Client(addr, timeout=5) as c:
            c.shutdown()
    except Exception:
        for p in procs:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


@pytest.fixture(scope="module")
def one_worker_sweep(tmp_path_factory):
    """The small sweep on one worker: (its spec, the out folder); read by two tests."""
    tmp_path = tmp_path_factory.mktemp("small_mc")
    spec = _spec(tmp_path)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "one"), "--no-progress"]) == 0
    return spec, tmp_path / "one"


@pytest.mark.xdist_group("one_worker_sweep")
def test_identical_runs_csv_on_one_worker_local_pool_and_dask_scheduler(one_worker_sweep, tmp_path):
    spec, one = one_worker_sweep
    assert main(["sweep", str(spec), "--workers", "2", "--out", str(tmp_path / "two"), "--no-progress"]) == 0
    addr, procs = _start_cluster(tmp_path)
    try:
        assert main(["sweep", str(spec), "--scheduler", addr, "--out", str(tmp_path / "dask"), "--no-progress"]) == 0
    finally:
        _stop(addr, procs)
    ref = (one / "small_mc" / "runs.csv").read_bytes()
    assert len(_rows(one / "small_mc")) == 16
    assert (tmp_path / "two" / "small_mc" / "runs.csv").read_bytes() == ref
    assert (tmp_path / "dask" / "small_mc" / "runs.csv").read_bytes() == ref
    rows = _rows(one / "small_mc")
    assert all(r["status"] == "ok" for r in rows)
    assert any(int(r["contacts"]) > 0 for r in rows if r["filter"] == "none"), "filter none must be able to fail"
    assert all(int(r["contacts"]) == 0 for r in rows if r["filter"] == "c3bf")
    assert (one / "sweeps.md").read_text().count("small_mc") == 2


def test_a_killed_worker_loses_no_other_run(tmp_path):
    spec = _spec(tmp_path, runs=12)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "ref"), "--no-progress"]) == 0
    addr, procs = _start_cluster(tmp_path)
    from distributed import Client

    try:
        with Client(addr) as c:
            pids = list(c.run(os.getpid).values())
        done = {}
        t = threading.Thread(target=lambda: done.setdefault("rc", main(
            ["sweep", str(spec), "--scheduler", addr, "--out", str(tmp_path / "killed"), "--no-progress"])))
        t.start()
        time.sleep(2.0)
        os.kill(pids[0], signal.SIGKILL)  # the nanny restarts it; Dask reruns what it held
        t.join(timeout=300)
        assert done.get("rc") == 0
    finally:
        _stop(addr, procs)
    rows = _rows(tmp_path / "killed" / "small_mc")
    assert len(rows) == 24
    ok = [r for r in rows if r["status"] == "ok"]
    ref = {(r["run"], r["filter"]): r for r in _rows(tmp_path / "ref" / "small_mc")}
    for r in ok:  # whatever finished is exactly what a clean run gives
        assert r == ref[(r["run"], r["filter"])]
    failed = [r for r in rows if r["status"] != "ok"]
    assert len(failed) <= 2, "only a run that was on the killed worker may be lost"
    agg = json.loads((tmp_path / "killed" / "small_mc" / "aggregate.json").read_text())
    assert sum(len(e["failed_runs"]) for e in agg["filters"].values()) == len(failed)


def test_an_invalid_draw_is_one_error_naming_the_run_before_any_run(tmp_path, capsys):
    radii = [0.3] * 57 + [-1.0] + [0.3] * 2
    spec = _spec(tmp_path, vary={"obstacles[0].shape.radius": {"grid": radii}}, runs=60)
    assert main(["sweep", str(spec), "--workers", "2", "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "run 57: obstacles[0].shape.radius:" in err, err
    assert not (tmp_path / "o").exists()


def test_a_run_that_raises_is_reported_and_the_rest_complete(tmp_path, capsys, monkeypatch):
    import c3bf_mj.runner

    real = c3bf_mj.runner.run

    def flaky(scn, *a, **k):
        if int(scn.name[-5:]) % 2:
            raise RuntimeError("the plant broke")
        return real(scn, *a, **k)

    monkeypatch.setattr(c3bf_mj.runner, "run", flaky)
    spec = _spec(tmp_path, runs=6)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    rows = _rows(tmp_path / "o" / "small_mc")
    assert len(rows) == 12
    bad = [r for r in rows if r["status"] == "failed"]
    assert {int(r["run"]) for r in bad} == {1, 3, 5}
    assert all("the plant broke" in r["error"] for r in bad)
    agg = json.loads((tmp_path / "o" / "small_mc" / "aggregate.json").read_text())
    assert agg["filters"]["c3bf"]["failed_runs"] == [1, 3, 5]
    assert agg["filters"]["c3bf"]["completed"] == 3
    assert "failed [1, 3, 5]" in capsys.readouterr().out


@pytest.mark.xdist_group("one_worker_sweep")
def test_aggregates_from_runs_csv_agree_with_aggregate_json(one_worker_sweep):
    folder = one_worker_sweep[1] / "small_mc"
    agg = json.loads((folder / "aggregate.json").read_text())
    again = aggregate_rows(_rows(folder))
    for f, e in again["filters"].items():
        for key in ("runs", "completed", "contact_runs", "contact_rate", "contact_rate_ci95",
                    "min_clearance_quantiles", "infeasible_rate", "failed_runs", "behaviors", "outcomes",
                    "passed_runs", "passed_rate_ci95", "deadlock_runs", "timeout_runs", "progress_p50", "time_lost_p50"):
            assert agg["filters"][f][key] == e[key], (f, key)
    rows = _rows(folder)
    from c3bf_mj.metrics import OUTCOMES

    assert all(r["outcome"] in OUTCOMES and r["progress"] != "" for r in rows)  # the summaries' outcome flows into runs.csv
    none = [r for r in rows if r["filter"] == "none"]
    assert {r["outcome"] for r in none if int(r["contacts"]) > 0} == {"collision"}
    none = [r for r in rows if r["filter"] == "none"]
    k = sum(int(r["contacts"]) > 0 for r in none)
    assert agg["filters"]["none"]["contact_rate_ci95"] == list(clopper_pearson(k, len(none)))


@pytest.mark.parametrize("k, n", [(0, 200), (1, 200), (50, 100), (7, 7), (3, 10)])
def test_clopper_pearson_is_scipys_exact_interval(k, n):
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(0.95, method="exact")
    assert clopper_pearson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)


def test_rates_are_written_with_their_exact_intervals():
    lo, hi = clopper_pearson(0, 200)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / 200))  # 0.0183
    assert rate_text(0, 200, (lo, hi)) == "≤ 1.8 %"
    assert rate_text(200, 200, clopper_pearson(200, 200)) == "≥ 98.2 %"
    assert rate_text(50, 100, clopper_pearson(50, 100)) == "50.0 % [39.8, 60.2]"
    assert rate_text(0, 0, clopper_pearson(0, 0)) == "n/a"


def _row(i, f, contacts, outcome=None):
    r = {"run": i, "filter": f, "status": "ok", "contacts": contacts, "min_clearance": 0.1, "infeasible_steps": 0,
         "behavior": "turning"}
    return r if outcome is None else {**r, "outcome": outcome}


def test_outcomes_are_counted_with_collision_and_deadlock_rates(tmp_path):
    outcomes = ["passed"] * 190 + ["deadlock"] * 6 + ["timeout"] * 4
    rows = [_row(i, "c3bf", 0, o) for i, o in enumerate(outcomes)]
    e = aggregate_rows(rows)["filters"]["c3bf"]
    assert e["outcomes"] == {"deadlock": 6, "passed": 190, "timeout": 4}
    assert e["collision_runs"] == 0 and e["collision_rate_ci95"] == list(clopper_pearson(0, 200))
    assert e["deadlock_rate"] == 0.03 and e["deadlock_rate_ci95"] == list(clopper_pearson(6, 200))
    (tmp_path / "mc").mkdir()
    (tmp_path / "mc" / "aggregate.json").write_text(json.dumps({"sweep": "mc", **aggregate_rows(rows)}))
    md = write_sweeps_md(tmp_path).read_text()
    assert e["passed_runs"] == 190 and e["passed_rate_ci95"] == list(clopper_pearson(190, 200))
    assert e["timeout_runs"] == 4
    assert "| passed 190, deadlock 6, timeout 4 | 95.0 % [91.0, 97.6] | ≤ 1.8 % | 3.0 % [1.1, 6.4] | n/a | n/a |" in md


def test_without_outcomes_the_aggregate_is_silent_about_them(tmp_path):
    e = aggregate_rows([_row(i, "c3bf", 0) for i in range(200)])["filters"]["c3bf"]
    assert not {"outcomes", "collision_rate", "deadlock_rate"} & set(e)
    (tmp_path / "mc").mkdir()
    (tmp_path / "mc" / "aggregate.json").write_text(json.dumps({"sweep": "mc", **aggregate_rows(
        [_row(i, "c3bf", 0) for i in range(200)])}))
    md = write_sweeps_md(tmp_path).read_text()
    assert "outcome" not in md and "| mc | c3bf | 200 | 0 | 0 | ≤ 1.8 % |" in md


def test_each_run_has_its_own_noise_seed_unless_seed_is_varied(tmp_path):
    sw = load_sweep(_spec(tmp_path))
    seeds = [sw.scenario(i, "c3bf").seed for i in range(8)]
    assert len(set(seeds)) == 8 and seeds == [run_seed(3, i) for i in range(8)]
    assert seeds == [load_sweep(_spec(tmp_path)).params(i)["seed"] for i in range(8)]  # a runs.csv column
    assert run_seed(4, 0) != run_seed(3, 0)
    varied = load_sweep(_spec(tmp_path, vary={"seed": {"grid": [11, 12]}}))
    assert [varied.scenario(i, "c3bf").seed for i in range(3)] == [11, 12, 11]


BAD = {
    "unknown_key": ({"colour": "red"}, "colour", "unknown key"),
    "zero_runs": ({"runs": 0}, "runs", "greater than 0"),
    "bad_distribution": ({"vary": {"initial.y": {"gaussian": [0, 1]}}}, "vary.initial.y", "uniform"),
    "bad_bounds": ({"vary": {"initial.y": {"uniform": [1, 0]}}}, "vary.initial.y", "low <= high"),
    "no_such_obstacle": ({"vary": {"obstacles[3].motion.position[0]": {"uniform": [0, 1]}}},
                         "vary.obstacles[3].motion.position[0]", "no obstacles[3]"),
    "bad_path": ({"vary": {"initial..y": {"uniform": [0, 1]}}}, "vary", "field path"),
    "unknown_filter": ({"filters": ["magic"]}, "filters[0]", "c3bf"),
    "missing_base": ({"base": "nope.yaml"}, "base", "cannot read"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_sweep_exits_2_naming_the_field(case, tmp_path, capsys):
    change, field, words = BAD[case]
    spec = _spec(tmp_path)
    data = yaml.safe_load(spec.read_text())
    data.update(change)
    spec.write_text(yaml.safe_dump(data))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err and words in err, err
    assert not (tmp_path / "out").exists()


def test_recordings_are_kept_only_for_c3bf_runs_that_failed(tmp_path, capsys):
    base = yaml.safe_load((ROOT / "scenarios" / "unicycle_turning.yaml").read_text())
    base.update(plant="kinematic", duration=8.0)
    base["obstacles"][0]["motion"]["position"] = [4.0, 0.0]
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    # run 1 senses the obstacle only within 0.5 m, too late to stop: contact even with the C3BF
    spec = {"name": "rec_mc", "base": "base.yaml", "runs": 2, "filters": ["c3bf", "none"],
            "vary": {"filter.sensing_radius": {"grid": [5.0, 0.5]}}}
    (tmp_path / "rec.yaml").write_text(yaml.safe_dump(spec))
    assert main(["sweep", str(tmp_path / "rec.yaml"), "--out", str(tmp_path), "--no-progress"]) == 1  # c3bf contact
    assert "rec_mc filter=c3bf: 2/2 runs completed, contact runs 1 (50.0 % [1.3, 98.7], 95% CI)" in capsys.readouterr().out
    rows = {(r["run"], r["filter"]): r for r in _rows(tmp_path / "rec_mc")}
    assert int(rows[("0", "c3bf")]["contacts"]) == 0 and int(rows[("1", "c3bf")]["contacts"]) > 0
    kept = sorted(p.name for p in (tmp_path / "rec_mc" / "recordings").iterdir())
    assert kept == ["run_00001_c3bf.rrd"]
    assert (tmp_path / "rec_mc" / "recordings" / kept[0]).stat().st_size > 1000


def test_unreachable_scheduler_exits_2(tmp_path, capsys, monkeypatch):
    import distributed

    real = distributed.Client  # the sweep's 10 s connect timeout cut to 1 s: the same refusal, sooner
    monkeypatch.setattr(distributed, "Client", lambda *a, **k: real(*a, **{**k, "timeout": "1s"}))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again: nothing listens there
    spec = _spec(tmp_path, runs=1)
    assert main(["sweep", str(spec), "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(tmp_path / "o"),
                 "--no-progress"]) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err
    assert not (tmp_path / "o" / "small_mc").exists()
