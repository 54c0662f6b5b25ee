"""Stress files and robustness curves (issue 11): validation, common random numbers, the report."""

from __future__ import annotations

import csv

import pytest

from c3bf_mj.errors import ScenarioError
from c3bf_mj.stress import Job, execute, load_stress, write_robustness_md
from conftest import ROOT, shared_runs

STRESS = sorted((ROOT / "scenarios" / "stress").glob("*.yaml"))


def _spec(tmp_path, body: str):
    f = tmp_path / "s.yaml"
    f.write_text(body.replace("SCN", str(ROOT / "scenarios")))
    return f


GOOD = """name: tiny
perturbation: perception.obstacles.position_std
levels: [0.0, 0.1]
fixed: {perception.obstacles.type: tracker}
bases: {point_mass: [SCN/point_mass_overtaking.yaml, SCN/point_mass_turning.yaml]}
runs: 2
plant: kinematic
jitter: {initial.y: {normal: [0.0, 0.05]}}
"""


@pytest.mark.parametrize("path", STRESS, ids=[p.stem for p in STRESS])
def test_every_shipped_stress_file_validates_every_level(path):
    s = load_stress(path)
    assert len(s.spec.levels) >= 4 and s.spec.runs >= 100 and len(s.bases) >= 2
    assert all(len(b) >= 3 for b in s.bases.values())


def test_runs_share_their_scene_across_levels_and_policies(tmp_path):
    s = load_stress(_spec(tmp_path, GOOD))
    a = s.scenario(Job("point_mass", 0, "fixed", 1))[1]
    b = s.scenario(Job("point_mass", 1, "uncertainty", 1))[1]
    assert a.initial == b.initial and a.seed == b.seed
    assert a.perception.obstacles.position_std == 0.0 and b.perception.obstacles.position_std == 0.1
    assert b.filter.margin_policy == "uncertainty" and a.perception.obstacles.type == "tracker"
    assert s.scenario(Job("point_mass", 0, "fixed", 0))[0] == "point_mass_overtaking"
    assert s.scenario(Job("point_mass", 0, "fixed", 1))[0] == "point_mass_turning"


@pytest.mark.xdist_group("stress_runs")  # with the resume test: the same runs, simulated once (``shared_runs``)
def test_a_tiny_stress_run_writes_rows_and_the_report(tmp_path):
    s = load_stress(_spec(tmp_path, GOOD))
    with shared_runs():
        path = execute(s, tmp_path / "out", workers=1, progress=False)
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 2 * 2 * 2 and all(r["status"] == "ok" for r in rows)
    md = write_robustness_md(tmp_path / "out").read_text()
    assert "## tiny: `perception.obstacles.position_std`" in md and "| point_mass | 0.1 | uncertainty | 2 |" in md


@pytest.mark.parametrize("edit,fragment", [
    (lambda t: t.replace("point_mass: [", "tank: ["), "unknown robot 'tank'"),
    (lambda t: t.replace("levels: [0.0, 0.1]", "levels: [0.0, -0.1]"), "perception.obstacles.position_std"),
    (lambda t: t.replace("perturbation: perception.obstacles.position_std", "perturbation: obstacles[3].name"),
     "obstacles[3].name"),
    (lambda t: t.replace("runs: 2", "runs: 0"), "runs"),
    (lambda t: t + "policies: [fixed, paranoid]\n", "paranoid"),
    (lambda t: t.replace("point_mass_turning.yaml", "unicycle_turning.yaml"), "is a scene for 'diff_drive_4x4'"),
])
def test_bad_stress_files_name_the_problem(tmp_path, edit, fragment):
    with pytest.raises(ScenarioError, match=fragment.replace("[", r"\[").replace(".", r"\.")):
        load_stress(_spec(tmp_path, edit(GOOD)))


@pytest.mark.parametrize("argv", [["safety", "--plant", "kinematic"], ["stress", str(STRESS[0]), "--runs", "1"]])
def test_an_unwritable_out_is_one_line_before_any_run(argv, capsys):
    from c3bf_mj.cli import main

    assert main(argv + ["--out", "/proc/no_such_folder"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("c3bf-mj: error: cannot write results") and err.count("\n") == 1


GROUND_TRUTH = """name: delay
perturbation: actuation.delay
levels: [0.0, 0.05]
bases: {point_mass: [SCN/point_mass_overtaking.yaml]}
runs: 2
plant: kinematic
jitter: {initial.y: {normal: [0.0, 0.05]}}
"""


def test_an_uncertainty_margin_that_cannot_grow_reuses_the_fixed_run_and_that_run_is_the_same(tmp_path):
    """Without a tracker or a latency the uncertainty margin is zero: the stress copies the fixed row
    (marked) instead of running it again, and running it gives that very row."""
    from c3bf_mj.safety_layer import margin_grows
    from c3bf_mj.stress import run_job

    s = load_stress(_spec(tmp_path, GROUND_TRUTH))
    assert s.same_as_fixed(Job("point_mass", 0, "uncertainty", 1))
    assert not s.same_as_fixed(Job("point_mass", 1, "uncertainty", 1))  # 50 ms of delay: the margin grows
    assert not s.same_as_fixed(Job("point_mass", 0, "fixed", 1))
    assert margin_grows(load_stress(_spec(tmp_path, GOOD)).scenario(Job("point_mass", 0, "uncertainty", 0))[1])
    rows = list(csv.DictReader(execute(s, tmp_path / "out", workers=1, progress=False).open()))
    assert len(rows) == 2 * 2 * 2
    copied = [r for r in rows if r["same_run_as"]]
    assert {(r["level"], r["policy"]) for r in copied} == {("0.0", "uncertainty")} and len(copied) == 2
    for r in copied:
        ran = run_job(s, Job("point_mass", 0, "uncertainty", int(r["run"])))
        assert {k: "" if v is None else str(v) for k, v in ran.items()} == {k: v for k, v in r.items() if k != "same_run_as"}
    md = write_robustness_md(tmp_path / "out").read_text()
    note = "`uncertainty` rows that are the `fixed` runs (no tracker and no latency, so that margin is zero): point_mass at 0."
    assert note in md and md.index(note) < md.index("| robot | level |"), "the note comes before its table"


@pytest.mark.xdist_group("stress_runs")
def test_an_interrupted_stress_run_resumes_and_gives_the_rows_of_an_uninterrupted_one(tmp_path, monkeypatch):
    """Each row reaches ``<name>.partial.csv`` as its run ends; the next execute makes only the
    missing runs, and the CSV equals a run made in one go. Another spec discards the checkpoint.
    (What is checked is which runs are made: a run is a function of its scenario, so each scene
    is simulated once, ``shared_runs``.)"""
    with shared_runs():
        _interrupted_stress_run_resumes(tmp_path, monkeypatch)


def _interrupted_stress_run_resumes(tmp_path, monkeypatch):
    import c3bf_mj.stress as stress_mod

    s = load_stress(_spec(tmp_path, GOOD))
    whole = (execute(s, tmp_path / "whole", workers=1, progress=False)).read_text()
    real, calls, die = stress_mod.run_job, [], [5]

    def dies_on_the_fifth(stress, job):
        calls.append(job)
        if len(calls) == die[0]:
            raise KeyboardInterrupt
        return real(stress, job)

    monkeypatch.setattr(stress_mod, "run_job", dies_on_the_fifth)
    with pytest.raises(KeyboardInterrupt):
        execute(s, tmp_path / "out", workers=1, progress=False)
    partial = tmp_path / "out" / "stress" / "tiny.partial.csv"
    assert len(list(csv.DictReader(partial.open()))) == 4 and not (tmp_path / "out" / "stress" / "tiny.csv").exists()
    lines = partial.read_text().splitlines(keepends=True)
    lines[-1] = lines[-1].replace(",ok,", ",failed,")  # a failed run is made again
    partial.write_text("".join(lines) + "point_mass,0.1,fixed,1,point_mass_turn")  # and a line cut short by a kill
    calls.clear()
    die[0] = None
    execute(load_stress(_spec(tmp_path, GROUND_TRUTH)), tmp_path / "out", workers=1, progress=False)
    assert "## delay" in write_robustness_md(tmp_path / "out").read_text(), "a checkpoint beside does not break the report"
    calls.clear()
    path = execute(s, tmp_path / "out", workers=1, progress=False)
    assert len(calls) == 8 - 3 and path.read_text() == whole
    assert not partial.exists() and not partial.with_suffix(".json").exists()

    calls.clear()  # a checkpoint of another spec is not reused
    die[0] = 5
    with pytest.raises(KeyboardInterrupt):
        execute(s, tmp_path / "again", workers=1, progress=False)
    other = load_stress(_spec(tmp_path, GOOD.replace("levels: [0.0, 0.1]", "levels: [0.0, 0.2]")))
    calls.clear()
    die[0] = None
    execute(other, tmp_path / "again", workers=1, progress=False)
    assert len(calls) == 8
    with pytest.raises(KeyboardInterrupt):  # an empty checkpoint (killed before its header) is discarded too
        die[0], calls[:] = 5, []
        execute(s, tmp_path / "empty", workers=1, progress=False)
    (tmp_path / "empty" / "stress" / "tiny.partial.csv").write_text("")
    die[0], calls[:] = None, []
    assert execute(s, tmp_path / "empty", workers=1, progress=False).read_text() == whole and len(calls) == 8
