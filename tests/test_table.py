"""`c3bf-mj table`: the paper's Table I by measurement (issue 5).

- the typed paper table (c3bf_mj/verdicts.py) reads as the paper's Table I, transcribed here
  independently from its LaTeX source;
- the structured comparison: each qualifier (no acceleration, no steering, conservative) and
  "not valid" can disagree with a measurement, and a disagreeing cell shows ``**no**`` in the
  markdown (synthetic cells, no simulation);
- C3BF cells: zero contacts on both robots, static and moving (every scene of every family,
  MuJoCo plant);
- ellipse CBF on the acceleration-controlled unicycle: |Lg h| exactly zero at every tick where
  the obstacle is sensed, and contact in at least one scene;
- ``c3bf-mj table --quick`` (default plant mujoco) exits 0 and writes the markdown table with
  every row.
"""

from __future__ import annotations

import csv
import dataclasses

import numpy as np
import pytest

from c3bf_mj import cli
from c3bf_mj.robots import load_robot
from c3bf_mj.status import Status
from c3bf_mj.table import FILTER_NAME, FILTERS, OBSTACLES, ROBOT_MODEL, ROBOTS, explain, markdown, run_cell, scenes
from c3bf_mj.table_measure import Cell, SceneMetrics
from c3bf_mj.verdicts import PAPER_TABLE_I, Agrees, Measured, Qualifier, Validity, Verdict, agreement
from conftest import shared_runs

#: on one test worker, sharing their runs: the quick table's C3BF and UGV-ellipse scenes (and the
#: unobstructed runs) are scenes of the cells measured below
pytestmark = pytest.mark.xdist_group("table")


@pytest.fixture(scope="module", autouse=True)
def _shared_runs():
    with shared_runs():
        yield

#: the paper's Table I (`table: types of CBFs`), transcribed from its LaTeX source, not from the code:
#: (CBF, vehicle model) -> (static obstacle, moving obstacle); $\mathcal{D}$, $\mathcal{C}$ written D, C
PAPER_TEXT = {
    ("Ellipse CBF", "Acceleration-controlled unicycle"): ("Not a valid CBF", "Not a valid CBF"),
    ("Ellipse CBF", "Bicycle"): ("Valid CBF, No acceleration", "Not a valid CBF"),
    ("HOCBF", "Acceleration-controlled unicycle"): ("Valid CBF, No steering", "Valid CBF, but conservative"),
    ("HOCBF", "Bicycle"): ("Valid CBF", "Not a valid CBF"),
    ("C3BF", "Acceleration-controlled unicycle"): ("Valid CBF in D", "Valid CBF in D"),
    ("C3BF", "Bicycle"): ("Valid CBF in C", "Valid CBF in C"),
}
AGREES = ("yes", "**no**", "partly")


def test_the_typed_paper_table_reads_as_the_paper():
    assert {(FILTER_NAME[fl], ROBOT_MODEL[rb]) for fl, rb in PAPER_TABLE_I} == set(PAPER_TEXT)
    for (fl, rb), row in PAPER_TABLE_I.items():
        assert (row.static.text, row.moving.text) == PAPER_TEXT[(FILTER_NAME[fl], ROBOT_MODEL[rb])], (fl, rb)
        for verdict in (row.static, row.moving):  # an invalid verdict carries no qualifier
            assert verdict.valid or verdict.qualifier is Qualifier.NONE


#: a measurement that agrees with any "valid" verdict: no contact, the CBF condition always satisfiable
CLEAN = Measured(scenes=5, contact_scenes=0, no_input_ticks=0, relaxed_ticks=0, steered=True, accelerated=True,
                 more_conservative=True)


@pytest.mark.parametrize("qualifier, contradiction", [
    (Qualifier.NO_ACCELERATION, {"accelerated": True}),
    (Qualifier.NO_STEERING, {"steered": True}),
    (Qualifier.CONSERVATIVE, {"more_conservative": False}),
    (Qualifier.IN_D, {"contact_scenes": 1}),
    (Qualifier.IN_C, {"no_input_ticks": 3}),
    (Qualifier.NONE, {"contact_scenes": 2}),
])
def test_each_qualifier_can_disagree(qualifier, contradiction):
    paper = Verdict(Validity.VALID, qualifier)
    fitting = dataclasses.replace(CLEAN, accelerated=qualifier is not Qualifier.NO_ACCELERATION,
                                  steered=qualifier is not Qualifier.NO_STEERING)
    assert agreement(paper, fitting).agrees is Agrees.YES
    wrong = agreement(paper, dataclasses.replace(fitting, **contradiction))
    assert wrong.agrees is Agrees.NO and wrong.why


def test_not_valid_needs_a_failure():
    invalid = Verdict(Validity.INVALID)
    assert agreement(invalid, CLEAN).agrees is Agrees.NO
    assert agreement(invalid, dataclasses.replace(CLEAN, relaxed_ticks=4)).agrees is Agrees.PARTLY
    assert agreement(invalid, dataclasses.replace(CLEAN, no_input_ticks=1)).agrees is Agrees.YES
    assert agreement(invalid, dataclasses.replace(CLEAN, contact_scenes=1)).agrees is Agrees.YES


def _scene(**change) -> SceneMetrics:
    """A benign scene: sensed, the filter steered and braked, no contact, reached x_goal 0.5 s late."""
    base = SceneMetrics(scene="s", label="y=0.00", ticks=100, active=10, sensed=50, lg0_active=0, lg0_sensed=0,
                        no_input=0, infeasible=0, changed_ticks=10, steer_ticks=5, accel_ticks=5, min_lg_sensed=0.5,
                        contact_steps=0, min_clearance=0.2, behavior="turning", outcome="passed", t_goal=10.5,
                        path_goal=10.2, t_goal_free=10.0, path_goal_free=10.0)
    return dataclasses.replace(base, **change)


def _synthetic_cells(**c3bf_change) -> dict:
    """Every cell of the grid from benign scenes, made to agree with the paper; ``c3bf_change``
    alters the C3BF's scenes on the unicycle against static obstacles."""
    cells = {}
    for fl in FILTERS:
        for rb in ROBOTS:
            for ob in OBSTACLES:
                paper = PAPER_TABLE_I[(fl, rb)].column(ob)
                change = {}
                if not paper.valid:
                    change = {"contact_steps": 7, "min_clearance": -0.01}
                elif paper.qualifier is Qualifier.NO_ACCELERATION:
                    change = {"accel_ticks": 0}
                elif paper.qualifier is Qualifier.NO_STEERING:
                    change = {"steer_ticks": 0}
                elif paper.qualifier is Qualifier.CONSERVATIVE:
                    change = {"t_goal": 14.0}
                if (fl, rb, ob) == ("c3bf", "diff_drive_4x4", "static"):
                    change.update(c3bf_change)
                cells[(fl, rb, ob)] = Cell(fl, rb, ob, (_scene(**change),))
    return cells


def _verdict_row(md: str, filter_type: str, robot: str) -> list[str]:
    row = [line for line in md.splitlines() if line.startswith(f"| {FILTER_NAME[filter_type]} | {ROBOT_MODEL[robot]} (")]
    assert len(row) == 1
    return [c.strip() for c in row[0].strip().strip("|").split("|")]


def test_a_wrong_measurement_shows_no_in_the_markdown():
    agreeing = markdown(_synthetic_cells(), "kinematic", True, "c3bf-mj table", 0.0)
    assert "- nowhere in this run." in agreeing
    for fl in FILTERS:
        for rb in ROBOTS:
            cells = _verdict_row(agreeing, fl, rb)
            assert (cells[4], cells[7]) == ("yes", "yes"), (fl, rb, cells)
    wrong = markdown(_synthetic_cells(contact_steps=3, min_clearance=-0.02), "kinematic", True, "c3bf-mj table", 0.0)
    cells = _verdict_row(wrong, "c3bf", "diff_drive_4x4")
    assert (cells[2], cells[4], cells[7]) == ("Valid CBF in D", "**no**", "yes"), cells
    assert "**C3BF / diff_drive_4x4 / static**: paper \"Valid CBF in D\", agrees: no (contact in 1/1 scenes)" in wrong
    assert "$" not in wrong  # every template field filled in


@pytest.mark.parametrize("obstacle", OBSTACLES)
@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("filter_type", FILTERS)
def test_every_explanation_is_filled_in(filter_type, robot, obstacle):
    for change in ({}, {"no_input": 4, "contact_steps": 2}):
        text = explain((filter_type, robot, obstacle), Cell(filter_type, robot, obstacle, (_scene(**change),)), "mujoco")
        assert text and "$" not in text


@pytest.fixture(scope="module")
def quick_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("table")
    code = cli.main(["table", "--quick", "--out", str(out)])
    return code, out


def test_scene_families_are_fixed_and_quick_is_one_scene():
    for rb in ROBOTS:
        for ob in OBSTACLES:
            full, quick = scenes(rb, ob), scenes(rb, ob, quick=True)
            assert len(quick) == 1 and len(full) >= 5
            assert len({s.name for s in full}) == len(full)
            assert quick[0].name in {s.name for s in full}


@pytest.mark.parametrize("obstacle", OBSTACLES)
@pytest.mark.parametrize("robot", ROBOTS)
def test_c3bf_cells_make_no_contact(robot, obstacle):
    cell = run_cell("c3bf", robot, obstacle, quick=False, plant="mujoco")
    assert cell.n >= 5
    bad = [(s.label, s.contact_steps, s.min_clearance) for s in cell.scenes if s.contact_steps or s.error]
    assert not bad, f"C3BF {robot}/{obstacle}: contact in {bad}"
    assert cell.min_clearance > 0.0


@pytest.mark.parametrize("obstacle", OBSTACLES)
def test_ellipse_cbf_on_the_unicycle_cannot_act_and_collides(obstacle):
    """Table I, `Not a valid CBF`: Lg h == 0 at every sensed tick; the filter can only relax its row."""
    cell = run_cell("ellipse", "diff_drive_4x4", obstacle, quick=True, plant="mujoco", keep=True)
    for res in cell.results:
        tr = res.trace
        assert res.error is None and res.summary["complete"]
        assert tr.sensed.any()
        assert np.all(tr.lg_norm[tr.sensed] == 0.0), "Lg h must be exactly zero wherever the obstacle is sensed"
        relaxed = np.isin(tr.status, [Status.SLACK, Status.FAILED])
        assert relaxed.any()
        # every other active tick only moved u_ref onto the UGV's coupled-input diamond (its edge)
        projected = tr.active & ~relaxed
        assert np.all(tr.status[projected] == Status.SOLVED)
        used = np.abs(tr.u[projected]) @ (1.0 / load_robot("diff_drive_4x4").u_max)
        np.testing.assert_allclose(used, 1.0, atol=1e-6)
    assert cell.contact_scenes >= 1
    assert cell.frac("lg0_active", "active") == 1.0


def test_ellipse_cbf_on_the_unicycle_full_family_kinematic():
    """The whole family (fast on the kinematic plant): Lg h == 0 everywhere, and contact."""
    for obstacle in OBSTACLES:
        cell = run_cell("ellipse", "diff_drive_4x4", obstacle, quick=False, plant="kinematic", keep=True)
        for res in cell.results:
            assert np.all(res.trace.lg_norm[res.trace.sensed] == 0.0)
        assert cell.contact_scenes >= 1


def test_table_quick_cli_writes_every_row(quick_table):
    code, out = quick_table
    assert code == 0
    md = (out / "table1.md").read_text()
    table_rows = [line for line in md.splitlines() if line.startswith("| ") and " | " in line]
    assert set(PAPER_TEXT) == {(FILTER_NAME[fl], ROBOT_MODEL[rb]) for fl in FILTERS for rb in ROBOTS}
    for (cbf, vehicle), (static, moving) in PAPER_TEXT.items():
        row = [line for line in table_rows if line.startswith(f"| {cbf} | {vehicle} (")]
        assert len(row) == 1, f"no Table I row for {cbf}/{vehicle}"
        cells = [c.strip() for c in row[0].strip().strip("|").split("|")]
        assert len(cells) == 10, cells  # + the probe columns "in D / in C" (static, moving)
        assert all(cells[8:]), cells
        assert (cells[2], cells[5]) == (static, moving), f"{cbf}/{vehicle}: paper columns {cells[2]!r}, {cells[5]!r}"
        assert cells[4] in AGREES and cells[7] in AGREES, cells
        if cbf == "C3BF":  # measured without contact on both robots: agrees with the paper's "valid"
            assert cells[4] == cells[7] == "yes", cells
    with open(out / "table1.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {(r["filter"], r["robot"], r["obstacle"]) for r in rows} == {
        (fl, rb, ob) for fl in FILTERS for rb in ROBOTS for ob in OBSTACLES
    }
    assert all(r["plant"] == "mujoco" and r["scenes"] == "1" and r["agrees"] in ("yes", "no", "partly") for r in rows)
    by = {(r["filter"], r["robot"], r["obstacle"]): r for r in rows}
    for rb in ROBOTS:
        for ob in OBSTACLES:
            assert by[("c3bf", rb, ob)]["contact_scenes"] == "0"
    assert by[("ellipse", "diff_drive_4x4", "static")]["lg0_active_frac"] == "1.0"
    assert by[("hocbf", "diff_drive_4x4", "static")]["steering_changed"] == "False"
    assert by[("ellipse", "ackermann_1_10", "static")]["acceleration_changed"] == "False"
    assert (out / "table1_scenes.csv").exists()
    # outcomes: the C3BF gets past, the HOCBF on the unicycle never does (its stop counts against it)
    assert all(by[("c3bf", rb, ob)]["outcomes"] == "passed 1" for rb in ROBOTS for ob in OBSTACLES)
    assert "passed" not in by[("hocbf", "diff_drive_4x4", "static")]["outcomes"]
    assert by[("ellipse", "diff_drive_4x4", "static")]["outcomes"] == "collision 1"
