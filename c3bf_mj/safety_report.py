"""``c3bf-mj safety``: the scene families on every robot and plant, with and without the backup.

Writes ``results/safety.md``: per family x robot x plant x ``filter.backup`` the
number of scenes, of scenes with contact, of those the oracle calls avoidable,
the smallest clearance and the median extra time to pass the obstacles
(against the same robot with no obstacles; scenes where the robot never gets
past are counted in "not past").
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from c3bf_mj.families import FAMILIES, ROBOTS, all_scenes
from c3bf_mj.robots import load_robot

BACKUPS = ("none", "braking")


@dataclass(frozen=True)
class CellResult:
    family: str
    robot: str
    plant: str
    backup: str
    scenes: int
    contact: int
    avoidable: int
    min_clearance: float
    extra_s: float | None  # median extra time to pass, s
    not_past: int


def _t_past(tr, rear: float, field) -> float | None:
    """First time (s) the robot's rear is beyond every obstacle (along +x), or None."""
    return _t_past_free(tr, tr, rear, field)


def _t_past_free(free_tr, tr, rear: float, field) -> float | None:
    """``_t_past`` for the obstacle-free run, against this scene's obstacle trajectories."""
    n = min(free_tr.t.size, tr.t.size)
    ahead = free_tr.x[:n, 0] + rear > (tr.obstacle_c[:n, :, 0] + field.radius[None, :]).max(axis=1)
    i = np.flatnonzero(ahead)
    return float(free_tr.t[i[0]]) if i.size else None


def run_cell(family: str, robot: str, plant: str, backup: str, progress=None) -> CellResult:
    from c3bf_mj.runner import run

    fp = load_robot(robot).footprint
    rear = float(fp.vertices[:, 0].min() - fp.radius)  # m, the rear relative to the state's origin
    free: dict = {}
    contact = avoidable = not_past = 0
    extras, clearances = [], []
    scenes = all_scenes(robot, plant, backup, (family,))
    for fs in scenes:
        res = run(fs.scenario)
        s, tr = res.summary, res.trace
        clearances.append(s["min_clearance"])
        if s["contacts"]:
            contact += 1
            avoidable += bool(s["contact_avoidable"])
        field = fs.scenario.obstacle_field()
        t_obs = _t_past(tr, rear, field)
        key = (fs.scenario.initial.v, fs.scenario.reference.v_des)
        if key not in free:
            free[key] = run(fs.scenario.model_copy(update={"obstacles": []})).trace
        t_free = _t_past_free(free[key], tr, rear, field)
        if t_obs is None or s["contacts"]:
            not_past += 1
        elif t_free is not None:
            extras.append(t_obs - t_free)
        if progress:
            progress()
    return CellResult(family, robot, plant, backup, len(scenes), contact, avoidable, float(min(clearances)),
                      float(np.median(extras)) if extras else None, not_past)


def write_safety_md(out: Path, plants=("kinematic", "mujoco"), robots=ROBOTS, families=tuple(FAMILIES)) -> Path:
    from tqdm import tqdm

    from c3bf_mj.result_folder import writable_folder

    writable_folder(out)  # before the runs, not after
    cells = [(f, r, p, b) for p in plants for r in robots for f in families for b in BACKUPS]
    total = sum(len(all_scenes(r, p, b, (f,))) for f, r, p, b in cells)
    bar = tqdm(total=total, desc="safety", unit="run")
    results = [run_cell(*c, progress=lambda: bar.update(1)) for c in cells]
    bar.close()
    lines = [
        "# Safety on generated scene families",
        "",
        "Written by `c3bf-mj safety` (scenes: `c3bf_mj/families.py`; verdicts: `c3bf_mj/oracle.py`).",
        "`backup: none` is the paper's pure C3BF; `braking` adds the braking-distance rows, the",
        "closing-speed row inside the cone's circle and the verified evasion (README, \"Safety backup\").",
        "A contact is *avoidable* when braking at the bound, braking while turning at the bound, or turning",
        "at the bound without braking (a swerve), from a state after the obstacle was sensed, would have kept",
        "the filter's margin (at least 1 cm) of clearance on the control model and, on MuJoCo, that manoeuvre",
        "driven in the physics from the same instant (the run's inputs replayed up to it) makes no contact.",
        "Extra time: median over scenes the robot got past without contact, against the same robot with no obstacles.",
        "",
        "| family | robot | plant | backup | scenes | contact scenes | avoidable contacts | min clearance (m) | extra time to pass (s) | not past |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in results:
        extra = "-" if c.extra_s is None else f"{c.extra_s:.2f}"
        lines.append(f"| {c.family} | {c.robot} | {c.plant} | {c.backup} | {c.scenes} | {c.contact} | {c.avoidable} "
                     f"| {c.min_clearance:+.3f} | {extra} | {c.not_past} |")
    path = out / "safety.md"
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    return path
