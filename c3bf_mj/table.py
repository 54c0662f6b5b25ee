"""The paper's Table I (`table: types of CBFs`) by measurement.

``run_table(quick, plant, out)`` runs the fixed grid filter {ellipse, hocbf, c3bf} x robot
{diff_drive_4x4, ackermann_1_10} x obstacle {static, moving}, each cell over its scene family
(:mod:`c3bf_mj.table_scenes`; one scene with ``quick``), measures it
(:mod:`c3bf_mj.table_measure`), compares the structured verdicts with the paper's
(:mod:`c3bf_mj.verdicts`) and the probe states' in D / in C (:mod:`c3bf_mj.probes`), and writes
``out/table1.md`` (filled into ``templates/table1.md``), ``out/table1.csv`` (one row per cell) and
``out/table1_scenes.csv`` (one row per scene); it returns the markdown.
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path
from string import Template

import numpy as np

from c3bf_mj.probes import CBF_NAMES, probes_markdown
from c3bf_mj.table_measure import Cell, run_cell, scene_fields
from c3bf_mj.table_scenes import OBSTACLES, ROBOT_SETUP, ROBOTS, scenes
from c3bf_mj.verdicts import PAPER_TABLE_I, Agreement, Agrees, agreement, paper_holds_at_probes

__all__ = ["FILTERS", "ROBOTS", "OBSTACLES", "ROBOT_MODEL", "FILTER_NAME", "PAPER_TABLE_I", "run_table", "run_cell",
           "scenes", "all_probes", "cell_verdicts", "verdict_of"]

FILTERS = ("ellipse", "hocbf", "c3bf")
ROBOT_MODEL = {"diff_drive_4x4": "Acceleration-controlled unicycle", "ackermann_1_10": "Bicycle"}
FILTER_NAME = {"ellipse": "Ellipse CBF", "hocbf": "HOCBF", "c3bf": "C3BF"}
SLIP_HOCBFS = ("hocbf_slip_beta0", "hocbf_slip_betamax")  # probed where the input is a slip angle (the bicycle)
TEMPLATES = Path(__file__).parent / "templates"


def run_table(quick: bool, plant: str, out: Path) -> str:
    """Run the grid, write ``out/table1.md``, ``out/table1.csv`` and ``out/table1_scenes.csv``,
    return the markdown."""
    out = Path(out)
    try:  # fail before the grid runs if the table cannot be written
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from c3bf_mj.errors import C3BFError

        raise C3BFError(f"cannot write results to {out}: {exc.strerror or exc}") from None
    cells, free = {}, {}
    wall0 = time.perf_counter()
    keys = [(fl, rb, ob) for fl in FILTERS for rb in ROBOTS for ob in OBSTACLES]
    for i, (fl, rb, ob) in enumerate(keys, start=1):
        c = run_cell(fl, rb, ob, quick, plant, free_cache=free)
        cells[(fl, rb, ob)] = c
        print(
            f"[table {i:2d}/{len(keys)}] {fl:7s} {rb:15s} {ob:6s}: {c.n} scenes, contact {c.contact_scenes}/{c.n}, "
            f"min clearance {c.min_clearance:+.3f} m, lg0 {c.frac('lg0_active', 'active'):.2f}, "
            f"{c.channels()} ({c.wall_s:.1f} s)",
            file=sys.stderr,
            flush=True,
        )
    wall = time.perf_counter() - wall0
    command = "c3bf-mj table" + (" --quick" if quick else "") + f" --plant {plant}"
    md = markdown(cells, plant, quick, command, wall)
    (out / "table1.md").write_text(md)
    _write_csv(out / "table1.csv", csv_rows(cells, plant, quick))
    _write_csv(out / "table1_scenes.csv", scene_rows(cells, plant))
    return md


def verdict_of(cells: dict, key: tuple[str, str, str]) -> Agreement:
    """The measured cell ``key`` = (filter, robot, obstacle) against the paper's verdict."""
    fl, rb, ob = key
    return agreement(PAPER_TABLE_I[(fl, rb)].column(ob), cells[key].verdict(cells.get(("c3bf", rb, ob))))


# --------------------------------------------------------------------------- probes
def all_probes():
    """The probes of both robots (obstacle radius and margin of each robot's static family)."""
    from c3bf_mj.probes import run_probes

    return [p for rb in ROBOTS for p in run_probes(rb, ROBOT_SETUP[rb].static.radius, ROBOT_SETUP[rb].margin)]


def cell_verdicts(probes) -> dict:
    """(robot, cbf, static | moving) -> the probes' "in D / in C" text: bounded verdict, unbounded
    verdict and whether Table I's verdict holds at the probes (unbounded, the paper's definition)."""
    from c3bf_mj import probes as pr

    out = {}
    for rb in ROBOTS:
        for (c, col), (bounded, unbounded) in pr.cell_verdicts([p for p in probes if p.robot == rb]).items():
            text = f"{bounded.text}; unbounded: {unbounded.text}"
            if (c, rb) in PAPER_TABLE_I:
                holds = paper_holds_at_probes(PAPER_TABLE_I[(c, rb)].column(col), unbounded)
                text += f"; paper {'holds' if holds else '**does not hold**'} at the probes"
            out[(rb, c, col)] = text
    return out


# --------------------------------------------------------------------------- the CSV rows
def csv_rows(cells: dict, plant: str, quick: bool) -> list[dict]:
    """One row per cell: the paper's verdict, the measured one, their agreement, the pooled metrics."""
    rows = []
    verdicts = cell_verdicts(all_probes())
    for key, c in cells.items():
        fl, rb, ob = key
        agree = verdict_of(cells, key)
        extra_t, extra_p = c.mean_extra("extra_time"), c.mean_extra("extra_path")
        rows.append({
            "filter": fl, "robot": rb, "model": ROBOT_MODEL[rb], "obstacle": ob, "plant": plant, "quick": quick,
            "scenes": c.n, "paper": PAPER_TABLE_I[(fl, rb)].column(ob).text, "measured": c.measured(),
            "agrees": agree.agrees.value, "why": agree.why,
            "probes_in_d_in_c": verdicts[(rb, fl, ob)],
            "lg0_active_frac": round(c.frac("lg0_active", "active"), 4),
            "lg0_sensed_frac": round(c.frac("lg0_sensed", "sensed"), 4),
            "min_lg_norm": c.min_lg,
            "no_input_ticks": c.total("no_input"), "infeasible_ticks": c.total("infeasible"),
            "active_ticks": c.total("active"), "sensed_ticks": c.total("sensed"),
            "steering_changed": c.steered, "acceleration_changed": c.accelerated,
            "steer_frac": round(c.frac("steer_ticks", "changed_ticks"), 4),
            "accel_frac": round(c.frac("accel_ticks", "changed_ticks"), 4),
            "contact_scenes": c.contact_scenes, "contact_steps": c.total("contact_steps"),
            "min_clearance": round(c.min_clearance, 4),
            "reached": c.reached,
            "extra_time_s": None if extra_t is None else round(extra_t, 3),
            "extra_path_m": None if extra_p is None else round(extra_p, 3),
            "behaviors": " ".join(s.behavior for s in c.scenes),
            "outcomes": c.outcomes(),
            "wall_s": round(c.wall_s, 2),
        })
    return rows


def scene_rows(cells: dict, plant: str) -> list[dict]:
    """One row per simulated scene (what the cells pool)."""
    rows = []
    for (fl, rb, ob), c in cells.items():
        for s in c.scenes:
            d = {"filter": fl, "robot": rb, "obstacle": ob, "plant": plant}
            d.update({k: getattr(s, k) for k in scene_fields()})
            d["extra_time_s"], d["extra_path_m"] = s.extra_time, s.extra_path
            rows.append(d)
    return rows


def _write_csv(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


# --------------------------------------------------------------------------- the markdown
def markdown(cells: dict, plant: str, quick: bool, command: str, wall: float) -> str:
    """``templates/table1.md`` filled in: the verdict table, the per-cell measurements, the
    differences from the paper and the probe states."""
    rows = {(r["filter"], r["robot"], r["obstacle"]): r for r in csv_rows(cells, plant, quick)}
    probes = all_probes()
    verdicts = cell_verdicts(probes)
    agree = {key: Agrees(r["agrees"]).markdown for key, r in rows.items()}
    verdict_rows = []
    for fl in FILTERS:
        for rb in ROBOTS:
            if (fl, rb, "static") not in rows:
                continue
            s, m = rows[(fl, rb, "static")], rows[(fl, rb, "moving")]
            verdict_rows.append(
                f"| {FILTER_NAME[fl]} | {ROBOT_MODEL[rb]} ({rb}) | {s['paper']} | {s['measured']} | {agree[(fl, rb, 'static')]} "
                f"| {m['paper']} | {m['measured']} | {agree[(fl, rb, 'moving')]} "
                f"| {verdicts[(rb, fl, 'static')]} | {verdicts[(rb, fl, 'moving')]} |"
            )
    cell_rows = [
        f"| {FILTER_NAME[fl]} | {rb} | {ob} | {r['scenes']} | {r['lg0_active_frac']:.2f} | {_f(r['min_lg_norm'], '{:.2g}')} "
        f"| {r['no_input_ticks']} | {r['infeasible_ticks']} | {r['steer_frac']:.2f} | {r['accel_frac']:.2f} "
        f"| {r['contact_scenes']}/{r['scenes']}, {r['contact_steps']} | {_f(r['min_clearance'])} | {r['reached']}/{r['scenes']} "
        f"| {_f(r['extra_time_s'], '{:+.2f}')} | {_f(r['extra_path_m'], '{:+.2f}')} | {r['behaviors']} | {r['outcomes']} |"
        for (fl, rb, ob), r in rows.items()
    ]
    differences = [
        f"- **{FILTER_NAME[r['filter']]} / {r['robot']} / {r['obstacle']}**: paper \"{r['paper']}\", "
        f"agrees: {r['agrees']} ({r['why']}). {explain(key, cells[key], plant)}"
        for key, r in rows.items() if r["agrees"] != "yes"
    ]
    slip = [f"- {CBF_NAMES[c]}: static: {verdicts[(rb, c, 'static')]}; moving: {verdicts[(rb, c, 'moving')]}"
            for rb in ROBOTS for c in SLIP_HOCBFS if (rb, c, "static") in verdicts]  # probed where u is a slip angle
    page = Template((TEMPLATES / "table1.md").read_text(encoding="utf-8"))
    return page.substitute(
        command=command, plant=plant, wall=f"{wall:.0f}",
        scope="one scene per cell (--quick)" if quick else "full scene families",
        verdict_rows="\n".join(verdict_rows), cell_rows="\n".join(cell_rows),
        differences="\n".join(differences or ["- nowhere in this run."]),
        slip_hocbf_rows="\n".join(slip), probe_rows="\n".join(probes_markdown(probes)),
    )


def explanations() -> dict[str, Template]:
    """``templates/table1_differences.md``: key -> its paragraph (lines joined into one)."""
    text = (TEMPLATES / "table1_differences.md").read_text(encoding="utf-8")
    out = {}
    for section in text.split("\n## ")[1:]:
        key, _, body = section.partition("\n")
        out[key.strip()] = Template(" ".join(line.strip() for line in body.strip().splitlines()))
    return out


def explain(key: tuple, cell: Cell, plant: str) -> str:
    """Why the measurement differs from Table I in this cell (what was measured, and the mechanism)."""
    fl, rb, ob = key
    text = explanations()
    values = dict(
        lg=_f(cell.min_lg, "{:.2g}"), plant=plant, n=cell.n, reached=cell.reached, channels=cell.channels(),
        no_input=cell.total("no_input"), relaxed=cell.total("infeasible"), measured=cell.measured(),
        contact=(f"contact in {cell.contact_scenes}/{cell.n} scenes" if cell.unsafe
                 else f"no contact (min clearance {cell.min_clearance:.3f} m)"),
        where=", ".join(s.label for s in cell.scenes if s.no_input),
    )
    if (fl, rb) == ("ellipse", "ackermann_1_10"):
        keys = [f"{fl} {rb}", f"{fl} {rb} " + ("failing" if values["where"] else "not failing"), f"{fl} {rb} {ob}"]
    elif f"{fl} {rb}" in text:
        keys = [f"{fl} {rb}"]
    else:
        keys = [fl if fl in text else "other"]
    return " ".join(text[k].substitute(values) for k in keys)


def _f(v, fmt="{:.3f}") -> str:
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else fmt.format(v)
