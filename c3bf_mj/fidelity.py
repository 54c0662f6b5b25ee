"""``c3bf-mj fidelity``: the paper's experiments beside ours -> ``results/fidelity.md`` (issue 14).

Gathers, with the paper's numbers beside the measured ones:

1. the hardware-scale scenes (``scenarios/hardware/``) on both plants: behaviour, contacts, minimum
   clearance, minimum centre distance (robot body origin to obstacle centre), the largest lateral
   deviation from the lane, the final lateral offset and whether the robot is back in its lane
   (|offset| <= ``LANE_TOLERANCE`` at the end);
2. every shipped behaviour scene (``scenarios/*.yaml`` with ``expect``): its gamma, and its label at
   the shipped and at twice the duration on both plants; for the scenes issue 14 changed, the old
   settings beside the new;
3. the cone-radius sweeps (``results/cone_radius_*/runs.csv``, written by ``c3bf-mj sweep
   scenarios/sweeps/cone_radius_*.yaml``), per radius and apex offset l;
4. Table I's probe states (``c3bf_mj/probes.py``): the in D / in C verdict per CBF and robot;
5. the gamma study: every behaviour scene of the UGV and the car at gamma in ``GAMMAS`` on both
   plants (label kept, outcome, contacts, clearance, relaxed ticks), the smallest and largest gamma
   where each robot collides or deadlocks, and ``fidelity_gamma.png`` (needs matplotlib);
6. the plant gap split (read from ``results/plant_gap.json``, written by
   ``python benchmarks/plant_gap.py --json results/plant_gap.json``): open-loop model mismatch
   against closed-loop divergence, and the car cornering at the slip bound up to 0.8 mu g.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
HARDWARE = ROOT / "scenarios" / "hardware"
SCENES = ROOT / "scenarios"
#: m, the robot is back in its lane when its final lateral offset is at most this
LANE_TOLERANCE = 0.05
#: the authors' published run logs (issue 14): TurtleBot-class UGV and the 1/10 car at 0.15-0.2 m/s
PAPER_CENTRE_DISTANCE = (0.27, 0.52)  # m
PAPER_LATERAL = (0.24, 0.52)  # m
#: the shipped scenes issue 14 item 2 changed, and the settings they had before (field path -> value)
CHANGED = {
    "unicycle_braking": {"filter.gamma": 0.5},
    "bicycle_braking": {"filter.sensing_radius": 1.5, "initial.v": 0.8, "reference.v_des": 0.8},
}
PLANTS = ("kinematic", "mujoco")
#: 1/s, the class-K gains of the gamma study (the paper's gamma = 1 in the middle)
GAMMAS = (0.25, 0.5, 1.0, 2.0, 4.0)
#: the gamma study's robots: the paper's UGV and car (Table I's rows; named as data, not dispatched on)
GAMMA_ROBOTS = ("diff_drive_4x4", "ackermann_1_10")


def _run(scn):
    """``runner.run`` that raises what ended a run early (Ctrl-C, SIGTERM, a failure) instead of going on."""
    from c3bf_mj.runner import run

    res = run(scn)
    if res.error is not None:
        raise res.error
    return res


def lane_measures(result) -> dict:
    """Min centre distance (m), largest |lateral offset| (m) and final |offset| (m) from the route
    (the lane for ``lane_keeping``) of one run."""
    from c3bf_mj.runner import judge_route

    scn, tr = result.scenario, result.trace
    xy = tr.x[:, :2]
    centre = float(np.linalg.norm(tr.obstacle_c - xy[:, None, :], axis=2).min()) if tr.obstacle_c.size else None
    route = judge_route(scn)
    lateral = np.asarray(route.project(xy)[1], dtype=float)
    return {"centre": centre, "lateral": float(np.max(np.abs(lateral))), "final": float(lateral[-1])}


def _with(scn, changes: dict):
    from c3bf_mj.scenario import parse_scenario
    from c3bf_mj.sweep import set_path

    data = scn.model_dump(mode="python", exclude_none=True)
    for path, value in changes.items():
        set_path(data, path, value, prefix="")
    return parse_scenario(data, f"<{scn.name} with {changes}>")


def hardware_rows() -> list[dict]:
    from c3bf_mj.scenario import load_scenario

    rows = []
    for path in sorted(HARDWARE.glob("*.yaml")):
        scn = load_scenario(path)
        for plant in PLANTS:
            res = _run(scn.with_overrides(plant=plant))
            s, m = res.summary, lane_measures(res)
            rows.append({"scene": scn.name, "robot": scn.robot, "plant": plant, "hz": scn.control_hz,
                         "v": scn.reference.v_des, "expected": scn.expected_behavior, "behavior": s["behavior"],
                         "outcome": s["outcome"], "contacts": s["contacts"], "clearance": s["min_clearance"],
                         **m, "back": abs(m["final"]) <= LANE_TOLERANCE})
    return rows


def behaviour_rows() -> list[dict]:
    from c3bf_mj.scenario import load_scenario

    rows = []
    for path in sorted(SCENES.glob("*.yaml")):
        scn = load_scenario(path)
        if scn.expected_behavior is None:
            continue
        variants = [("now", scn)] + ([("before issue 14", _with(scn, CHANGED[scn.name]))] if scn.name in CHANGED else [])
        for label, v in variants:
            for plant in PLANTS:
                one = _run(v.with_overrides(plant=plant)).summary
                two = _run(v.with_overrides(plant=plant, duration=2 * v.duration)).summary
                rows.append({"scene": scn.name, "settings": label, "plant": plant, "gamma": v.filter.gamma,
                             "sensing": v.filter.sensing_radius, "v": v.initial.v, "expected": scn.expected_behavior,
                             "behavior": one["behavior"], "behavior_2x": two["behavior"], "outcome": one["outcome"],
                             "outcome_2x": two["outcome"], "contacts": one["contacts"] + two["contacts"],
                             "clearance": one["min_clearance"], "infeasible": one["infeasible_steps"]})
    return rows


def gamma_rows() -> list[dict]:
    """Every behaviour scene of the UGV and the car at every gamma of ``GAMMAS``, on both plants."""
    from c3bf_mj.scenario import load_scenario

    rows = []
    for path in sorted(SCENES.glob("*.yaml")):
        scn = load_scenario(path)
        if scn.expected_behavior is None or scn.robot not in GAMMA_ROBOTS:
            continue
        for plant in PLANTS:
            for g in GAMMAS:
                s = _run(_with(scn, {"filter.gamma": g}).with_overrides(plant=plant)).summary
                rows.append({"scene": scn.name, "robot": scn.robot, "plant": plant, "gamma": g,
                             "expected": scn.expected_behavior, "behavior": s["behavior"], "outcome": s["outcome"],
                             "contacts": s["contacts"], "clearance": s["min_clearance"],
                             "infeasible": s["infeasible_steps"]})
    return rows


def gamma_limits(rows: list[dict]) -> list[str]:
    """Per robot and plant: where contacts, unexpected deadlocks and lost labels start."""
    out = []
    for robot in GAMMA_ROBOTS:
        for plant in PLANTS:
            sub = [r for r in rows if r["robot"] == robot and r["plant"] == plant]
            if not sub:
                continue

            def where(pred):
                gs = sorted({r["gamma"] for r in sub if pred(r)})
                return ", ".join(f"{g:g}" for g in gs) if gs else "none"

            contact = where(lambda r: r["contacts"] > 0)
            dead = where(lambda r: r["outcome"] == "deadlock" and r["expected"] != "braking")
            lost = where(lambda r: r["behavior"] != r["expected"])
            kept = {g: sum(r["behavior"] == r["expected"] for r in sub if r["gamma"] == g) for g in GAMMAS}
            n = len(sub) // len(GAMMAS)
            out.append(f"- **{robot}, {plant}**: contact at γ = {contact}; deadlock in a scene not meant to brake at "
                       f"γ = {dead}; some label lost at γ = {lost}; labels kept per γ: "
                       + ", ".join(f"{g:g}: {kept[g]}/{n}" for g in GAMMAS) + ".")
    return out


def gamma_figure(rows: list[dict], path: Path) -> Path | None:
    """``path`` (PNG): per robot, min clearance and relaxed ticks against gamma (one line per scene and
    plant), and the share of scenes that kept their label; None without matplotlib."""
    try:
        from c3bf_mj.figures import _pyplot

        plt = _pyplot()
    except Exception:  # matplotlib is optional
        return None
    robots = GAMMA_ROBOTS
    fig, axes = plt.subplots(len(robots), 3, figsize=(15, 8), squeeze=False)
    for i, robot in enumerate(robots):
        sub = [r for r in rows if r["robot"] == robot]
        if not sub:
            continue
        for (scene, plant) in dict.fromkeys((r["scene"], r["plant"]) for r in sub):
            line = [r for r in sub if r["scene"] == scene and r["plant"] == plant]
            style = "-" if plant == "mujoco" else "--"
            g = [r["gamma"] for r in line]
            axes[i, 0].plot(g, [r["clearance"] for r in line], style, marker="o", label=f"{scene} ({plant[:3]})")
            axes[i, 1].plot(g, [r["infeasible"] for r in line], style, marker="o")
        for plant in PLANTS:
            share = [np.mean([r["behavior"] == r["expected"] and r["contacts"] == 0 for r in sub
                              if r["plant"] == plant and r["gamma"] == g]) for g in GAMMAS]
            axes[i, 2].plot(GAMMAS, share, "-" if plant == "mujoco" else "--", marker="o", label=plant)
        for j, (title, ylabel) in enumerate((("min clearance", "m"), ("relaxed ticks", "ticks"),
                                             ("label kept, no contact", "share of scenes"))):
            ax = axes[i, j]
            ax.set_xscale("log", base=2)
            ax.set_xlabel("γ (1/s)")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{robot}: {title}")
            ax.axvline(1.0, color="grey", lw=0.8)
        axes[i, 0].legend(fontsize=6)
        axes[i, 2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sweep_rows(results: Path) -> list[dict]:
    """Per sweep, cone radius and l: runs, contact runs, passed runs, clearance p0 / p50."""
    out = []
    for runs in sorted(Path(results).glob("cone_radius_*/runs.csv")):
        with open(runs) as fh:
            rows = [r for r in csv.DictReader(fh) if r["status"] == "ok"]
        keys = sorted({(r["filter.cone_radius"], r.get("filter.l", "")) for r in rows},
                      key=lambda k: (k[0], float(k[1]) if k[1] else 0.0))
        for radius, l in keys:
            sub = [r for r in rows if r["filter.cone_radius"] == radius and r.get("filter.l", "") == l]
            clr = np.array([float(r["min_clearance"]) for r in sub])
            out.append({"sweep": runs.parent.name, "cone_radius": radius, "l": l or "model", "runs": len(sub),
                        "contact_runs": sum(int(r["contacts"]) > 0 for r in sub),
                        "passed": sum(r["outcome"] == "passed" for r in sub),
                        "deadlock": sum(r["outcome"] == "deadlock" for r in sub),
                        "clearance_p0": float(clr.min()), "clearance_p50": float(np.median(clr))})
    return out


def _in(v: float | None, lo_hi: tuple[float, float]) -> str:
    if v is None:
        return "-"
    lo, hi = lo_hi
    return f"{v:.3f}" + ("" if lo <= v <= hi else (" (below)" if v < lo else " (above)"))


def plant_gap_md(path: Path) -> list[str]:
    """Section 6 from ``plant_gap.json`` (benchmarks/plant_gap.py), or how to make it."""
    import json

    if not Path(path).is_file():
        return ["Not measured: run `python benchmarks/plant_gap.py --json results/plant_gap.json` first."]
    data = json.loads(Path(path).read_text())
    out = ["`python benchmarks/plant_gap.py --json results/plant_gap.json`. Model mismatch: the kinematic run's "
           "inputs u*(t) replayed open loop on MuJoCo, RMS position difference to the kinematic run; closed loop: "
           "both plants in closed loop; divergence: replay against the MuJoCo closed loop (what the loop's feedback "
           "and the filter's decisions add or remove). Open loop has no feedback, so its error grows with time "
           "where the closed loop corrects it.", "",
           "| scene | behaviour MuJoCo / kinematic | model mismatch RMS (m) | closed-loop RMS (m) | divergence RMS (m) |",
           "|---|---|---|---|---|"]
    out += [f"| {g['scene']} | {g['behaviour']} | {g['model_mismatch']:.3f} | {g['closed_loop']:.3f} | {g['divergence']:.3f} |"
            for g in data["gaps"]]
    out += ["", f"Cornering (the 1/10 car at the slip bound β_max open loop, μ = {data['mu']}; the paper trusts the "
            "small-slip model up to 0.5 μg of lateral acceleration): steady yaw rate on MuJoCo against the model's "
            "v β / l_r.", "",
            "| speed (m/s) | yaw rate (rad/s) | model (rad/s) | measured / model | a_lat / μg (model) | a_lat / μg (MuJoCo) |",
            "|---|---|---|---|---|---|"]
    out += [f"| {c['speed']:.2f} | {c['yaw_rate']:.3f} | {c['model_yaw_rate']:.3f} | {c['ratio']:.3f} "
            f"| {c['lat_g_model']:.2f} | {c['lat_g']:.2f} |" for c in data["cornering"]]
    return out


def markdown(hw: list[dict], beh: list[dict], sweeps: list[dict], probes_md: list[str], wall: float,
             gammas: list[dict] | None = None, figure: str | None = None, gap_md: list[str] | None = None) -> str:
    out = [
        "# Fidelity to the paper's experiments",
        "",
        f"Written by `c3bf-mj fidelity` ({wall:.0f} s wall). Issue 14: hardware-scale scenes, behaviour scenes at the "
        "paper's γ = 1, the cone radius and l measured, Table I's in D / in C from probe states, the γ study, "
        "the plant gap split.",
        "",
        "## 1. Hardware-scale scenes (`scenarios/hardware/`)",
        "",
        f"Paper (the authors' published run logs, TurtleBot-class UGV and the 1/10 car at 0.15–0.2 m/s against "
        f"obstacles at about 0.05 m/s, logged at 20 Hz / 10 Hz): minimum centre distance "
        f"{PAPER_CENTRE_DISTANCE[0]}–{PAPER_CENTRE_DISTANCE[1]} m, lateral deviation {PAPER_LATERAL[0]}–{PAPER_LATERAL[1]} m, "
        f"robot back in its lane afterwards. Ours: centre distance = robot body origin to obstacle centre; lateral "
        f"deviation = largest |offset| from the lane; back in lane = final |offset| <= {LANE_TOLERANCE} m. "
        "(below)/(above): outside the paper's range (marked for the scenes that pass the obstacle only). The UGV here is the 0.86 × 0.76 m Copernicus, larger than a "
        "TurtleBot, so its centre distances are expected above the range (its cone radius is obstacle + w/2 + "
        "margin = 0.63 m about the apex); the braking scenes have no lateral deviation by design.",
        "",
        "| scene | plant | control Hz | v (m/s) | behaviour (expected) | outcome | contacts | min clearance (m) "
        "| min centre distance (m) | lateral deviation (m) | final abs(offset) (m) | back in lane |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in hw:
        passes = r["expected"] not in ("braking", "reversing")  # the paper's ranges are for runs that pass the obstacle
        centre = _in(r["centre"], PAPER_CENTRE_DISTANCE) if passes else f"{r['centre']:.3f}"
        lateral = _in(r["lateral"], PAPER_LATERAL) if passes else f"{r['lateral']:.3f}"
        out.append(f"| {r['scene']} | {r['plant']} | {r['hz']:g} | {r['v']:g} | {r['behavior']} ({r['expected']}) "
                   f"| {r['outcome']} | {r['contacts']} | {r['clearance']:.3f} | {centre} "
                   f"| {lateral} | {r['final']:.3f} | {'yes' if r['back'] else '**no**'} |")
    out += [
        "",
        "## 2. Behaviour scenes at γ = 1, labels at twice the duration",
        "",
        "Every shipped scene with `expect`, on both plants, at its duration and at twice it (the label must not "
        "depend on where the run stops). \"before issue 14\": the settings the changed scenes had "
        + "; ".join(f"`{k}`: " + ", ".join(f"{p} = {v}" for p, v in c.items()) for k, c in CHANGED.items()) + ".",
        "",
        "| scene | settings | plant | γ | sensing (m) | v0 (m/s) | behaviour (expected) | at 2× | outcome / at 2× "
        "| contacts (1× + 2×) | min clearance (m) | infeasible ticks |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in beh:
        ok = r["behavior"] == r["expected"] and r["behavior_2x"] == r["expected"]
        out.append(f"| {r['scene']} | {r['settings']} | {r['plant']} | {r['gamma']:g} | {r['sensing']:g} | {r['v']:g} "
                   f"| {r['behavior']} ({r['expected']}) | {r['behavior_2x'] if ok else '**' + r['behavior_2x'] + '**'} "
                   f"| {r['outcome']} / {r['outcome_2x']} | {r['contacts']} | {r['clearance']:.3f} | {r['infeasible']} |")
    out += [
        "",
        "## 3. Cone radius and l (`scenarios/sweeps/cone_radius_*.yaml`)",
        "",
        "`filter.cone_radius`: covering = the radius about the apex covering the footprint (0.693 m for the UGV at "
        "l = 0.15 m, 0.221 m for the car); paper = w/2 (0.43 m, 0.20 m), the paper's r = max(c1, c2) + w/2. "
        "`filter.l`: the unicycle's apex, the paper's body centre, ahead of the drive axle (the model's "
        "`reference_point` site: 0.15 m; the authors' code uses 0.05 m). Obstacle offset from the lane drawn per run "
        "(see the specs). Pass = outcome passed.",
        "",
    ]
    if sweeps:
        out += ["| sweep | cone radius | l (m) | runs | contact runs | passed | deadlock | min clearance p0 / p50 (m) |",
                "|---|---|---|---|---|---|---|---|"]
        out += [f"| {r['sweep']} | {r['cone_radius']} | {r['l']} | {r['runs']} | {r['contact_runs']} | {r['passed']} "
                f"| {r['deadlock']} | {r['clearance_p0']:.3f} / {r['clearance_p50']:.3f} |" for r in sweeps]
    else:
        out.append("No sweep results found: run `c3bf-mj sweep scenarios/sweeps/cone_radius_ugv.yaml` and "
                   "`... cone_radius_car.yaml` first.")
    out += ["", "## 4. Table I: in D / in C from probe states", ""] + probes_md
    if gammas:
        out += ["", "## 5. γ study", "",
                f"Every behaviour scene of the UGV and the car (`scenarios/*.yaml` with `expect`) at γ = "
                + ", ".join(f"{g:g}" for g in GAMMAS) + " 1/s on both plants, the rest of each scene unchanged "
                "(the paper uses γ = 1). A deadlock counts against the filter only in a scene not meant to brake.", ""]
        out += gamma_limits(gammas)
        if figure:
            out += ["", f"![γ study]({figure})"]
        out += ["", "| scene | plant | γ | behaviour (expected) | outcome | contacts | min clearance (m) | relaxed ticks |",
                "|---|---|---|---|---|---|---|---|"]
        out += [f"| {r['scene']} | {r['plant']} | {r['gamma']:g} | "
                + (r["behavior"] if r["behavior"] == r["expected"] else f"**{r['behavior']}**")
                + f" ({r['expected']}) | {r['outcome']} | {r['contacts']} | {r['clearance']:.3f} | {r['infeasible']} |"
                for r in gammas]
    if gap_md:
        out += ["", "## 6. Plant gap: model mismatch against closed-loop divergence", ""] + gap_md
    return "\n".join(out) + "\n"


def probe_summary() -> list[str]:
    from c3bf_mj.probes import CBF_NAMES
    from c3bf_mj.table import FILTERS, PAPER_TABLE_I, ROBOTS, SLIP_HOCBFS, all_probes, cell_verdicts

    v = cell_verdicts(all_probes())
    lines = ["Decided exactly over the input box and without bounds (`c3bf_mj/probes.py`; every probe is listed in "
             "`results/table1.md`, section \"Probe states\").", "",
             "| CBF | robot | paper: static | probes: static | paper: moving | probes: moving |", "|---|---|---|---|---|---|"]
    for rb in ROBOTS:
        for fl in FILTERS + tuple(c for c in SLIP_HOCBFS if (rb, c, "static") in v):  # probed: a slip-angle input
            row = PAPER_TABLE_I.get((fl, rb))
            paper = ("-", "-") if row is None else (row.static.text, row.moving.text)
            lines.append(f"| {CBF_NAMES[fl]} | {rb} | {paper[0]} | {v[(rb, fl, 'static')]} | {paper[1]} "
                         f"| {v[(rb, fl, 'moving')]} |")
    return lines


def write_fidelity_md(out: Path) -> Path:
    """Run items 1-2, read item 3's sweep results from ``out``, probe item 4; write ``out/fidelity.md``."""
    from c3bf_mj.result_folder import writable_folder

    out = Path(out)
    writable_folder(out)
    t0 = time.perf_counter()
    hw, beh, gammas = hardware_rows(), behaviour_rows(), gamma_rows()
    figure = gamma_figure(gammas, out / "fidelity_gamma.png")
    md = markdown(hw, beh, sweep_rows(out), probe_summary(), time.perf_counter() - t0, gammas,
                  None if figure is None else figure.name, plant_gap_md(out / "plant_gap.json"))
    path = out / "fidelity.md"
    path.write_text(md)
    return path
