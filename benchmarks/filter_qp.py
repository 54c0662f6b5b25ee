"""The CBF-QP alone: the filter's solve on real ticks, against CVXOPT, measured in one run.

    python benchmarks/filter_qp.py

Ticks come from three kinematic scenes (every call of ``SafetyFilter.solve``,
the rows as the runner built them). Each active tick is solved by the filter
with ``solver="piqp"`` (PIQP + polish) and ``solver="exact2"`` (exact 2-input
enumeration), and by CVXOPT (the paper's solver, no warm start); inactive ticks
(clip(u_ref) satisfies every row) by the filter alone. A scene of 30 obstacles
ahead of the UGV (cone + braking rows, the QP active) gives the many-row case.
Times are of ``solve`` only, the rows given. Needs the ``bench`` extra (cvxopt).
"""

from __future__ import annotations

import inspect
import time
from pathlib import Path

import numpy as np

from c3bf_mj.barriers import BrakingBackup, CollisionCone, ObstacleStates, Rows, SpeedLimits
from c3bf_mj.robots import load_robot
from c3bf_mj.runner import run
from c3bf_mj.safety_filter import SafetyFilter
from c3bf_mj.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
#: the solvers this checkout's SafetyFilter offers (an older one: PIQP only)
SOLVERS = ("piqp", "exact2") if "solver" in inspect.signature(SafetyFilter).parameters else ("piqp",)
SCENES = ("unicycle_multi_static", "bicycle_multi_car", "unicycle_crossing")


def captured_ticks(names=SCENES):
    """(active, inactive): lists of (u_min, u_max, max_rows, infeasible, u_ref, rows, u_brake) of every
    ``SafetyFilter.solve`` call in kinematic runs of the scenes ``names``."""
    active, inactive = [], []
    original = SafetyFilter.solve

    holds = getattr(SafetyFilter, "holds_at_clip", None)

    def spy_holds(self, u_ref, lg, b):
        out = holds(self, u_ref, lg, b)
        if out:  # the runner's inactive ticks: these rows through ``solve`` (offset = lf = b)
            k = len(b)
            rows = Rows(np.zeros(k), np.array(b), np.array(lg).reshape(k, 2), np.zeros(k), np.zeros(k, dtype=bool))
            inactive.append((self.u_min, self.u_max, self.max_rows, self.infeasible, np.array(u_ref), rows, None))
        return out

    def spy(self, u_ref, rows, u_brake=None):
        res = original(self, u_ref, rows, u_brake)
        brake = u_brake() if callable(u_brake) else u_brake
        (active if res.active else inactive).append(
            (self.u_min, self.u_max, self.max_rows, self.infeasible, np.array(u_ref), rows, brake))
        return res

    import c3bf_mj.safety_layer as layer

    compiled = getattr(layer, "COMPILED", None)  # the compiled float path decides inactive ticks itself:
    layer.COMPILED = False  # the Python one (the same ticks, the same floats) asks ``holds_at_clip``
    SafetyFilter.solve = spy
    if holds is not None:
        SafetyFilter.holds_at_clip = spy_holds
    try:
        for n in names:
            run(load_scenario(ROOT / "scenarios" / f"{n}.yaml").with_overrides(plant="kinematic"))
    finally:
        SafetyFilter.solve = original
        if holds is not None:
            SafetyFilter.holds_at_clip = holds
        if compiled is None:
            del layer.COMPILED
        else:
            layer.COMPILED = compiled
    return active, inactive


def many_obstacle_ticks(k: int = 30, ticks: int = 300, seed: int = 0):
    """Active ticks of a UGV with k obstacles ahead (cone + braking rows + speed rows)."""
    rng = np.random.default_rng(seed)
    spec = load_robot("diff_drive_4x4")
    model = spec.control_model()
    cone = CollisionCone(spec.robot_radius, 0.05, 1.0, inside="brake")
    v = spec.footprint.vertices
    backup = BrakingBackup((v.min(axis=0), v.max(axis=0)), spec.footprint.radius, model.braking_deceleration,
                           0.05, 5.0, reaction=0.01)
    speed = SpeedLimits(spec.speed_limits(), 5.0, level=2)
    out, probe = [], SafetyFilter(model.u_min, model.u_max, 2 * k + 4)
    while len(out) < ticks:
        x = np.array([0.0, 0.0, rng.uniform(-0.2, 0.2), rng.uniform(0.5, 1.2), rng.uniform(-0.3, 0.3)])
        c = np.stack([rng.uniform(3.0, 12.0, k), rng.uniform(-4.0, 4.0, k)], axis=1)
        obs = ObstacleStates(c, rng.uniform(-0.3, 0.3, (k, 2)), np.zeros((k, 2)), np.full(k, 0.3))
        rows = Rows.stack([speed.rows(model, x, 0.0), cone.rows(model, x, 0.0, obs), backup.rows(model, x, 0.0, obs)],
                          model.m)
        u_ref = np.array([0.5, 0.0])
        if _label(probe.solve(u_ref, rows).status) == "solved":
            out.append((model.u_min, model.u_max, 2 * k + 4, "slack", u_ref, rows, model.brake_input(x, 0.01)))
    return out


def _label(status) -> str:
    """A tick's status as its name (a Status member, or the string of older checkouts)."""
    return getattr(status, "label", status)


def cvxopt_solve(u_min, u_max, u_ref, rows: Rows):
    """The same QP with cvxopt.solvers.qp, as the paper's code solves it (no warm start)."""
    from cvxopt import matrix, solvers

    solvers.options["show_progress"] = False
    m = u_ref.size
    G = np.vstack([-rows.lg, np.eye(m), -np.eye(m)])
    h = np.concatenate([rows.offset, u_max, -u_min])
    try:
        sol = solvers.qp(matrix(2.0 * np.eye(m)), matrix(-2.0 * u_ref), matrix(G), matrix(h))
    except (ValueError, ArithmeticError):  # cvxopt's "domain error" on hard instances
        return None, "error"
    return np.array(sol["x"]).ravel(), sol["status"]


def time_solves(ticks, solver: str, repeat: int = 3):
    """Per tick: the least of ``repeat`` solve times (s), and the results (of the last)."""
    filters, times, results = {}, [], []
    for u_min, u_max, K, infeasible, u_ref, rows, u_brake in ticks:
        key = (tuple(u_min), tuple(u_max), K, infeasible)
        if key not in filters:
            extra = {"solver": solver} if len(SOLVERS) > 1 else {}
            filters[key] = SafetyFilter(u_min, u_max, K, infeasible, **extra)
        f, best = filters[key], np.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = f.solve(u_ref, rows, u_brake)
            best = min(best, time.perf_counter() - t0)
        times.append(best)
        results.append(res)
    return np.array(times), results


def measure(repeat: int = 3) -> dict:
    """Every figure of the QP alone (µs, ratios, errors) in one dict."""
    active, inactive = captured_ticks()
    out = {"active_ticks": len(active), "inactive_ticks": len(inactive)}
    hard = [t for t in active]
    timed = {name: time_solves(hard, name, repeat) for name in SOLVERS}
    t_piqp, r_piqp = timed["piqp"]
    solved = [i for i, r in enumerate(r_piqp) if _label(r.status) == "solved"]
    t_cvx, diff_cvx = [], []
    for i in solved:
        u_min, u_max, _, _, u_ref, rows, _ = hard[i]
        t0 = time.perf_counter()
        u_c, status = cvxopt_solve(u_min, u_max, u_ref, rows)
        t_cvx.append(time.perf_counter() - t0)
        if status == "optimal":
            diff_cvx.append(float(np.max(np.abs(u_c - r_piqp[i].u))))
    out["solved_ticks"] = len(solved)
    out["cvxopt_us"] = float(np.median(t_cvx)) * 1e6
    for name, (t, r) in timed.items():
        ts = t[solved]
        out[f"{name}_median_us"] = float(np.median(ts)) * 1e6
        out[f"{name}_p99_us"] = float(np.percentile(ts, 99)) * 1e6
        out[f"{name}_all_p99_us"] = float(np.percentile(t, 99)) * 1e6  # slack ticks included
    if "exact2" in timed:
        out["max_exact2_vs_piqp"] = max(float(np.max(np.abs(a.u - b.u))) for a, b in zip(r_piqp, timed["exact2"][1]))
    out["max_piqp_vs_cvxopt"] = max(diff_cvx) if diff_cvx else float("nan")
    t_in, _ = time_solves(inactive[:: max(len(inactive) // 2000, 1)], SOLVERS[-1], repeat)
    out["inactive_median_us"] = float(np.median(t_in)) * 1e6
    many = many_obstacle_ticks()
    for name in SOLVERS:
        t, _ = time_solves(many, name, repeat)
        out[f"many_{name}_median_us"] = float(np.median(t)) * 1e6
    out["many_rows"] = many[0][5].count
    return out


def main() -> None:
    r = measure()
    print(f"{r['active_ticks']} active ticks ({r['solved_ticks']} solved without slack), {r['inactive_ticks']} inactive")
    for name in SOLVERS:
        print(f"{name:7s}: median {r[name + '_median_us']:6.1f} µs, p99 {r[name + '_p99_us']:6.1f} µs "
              f"({r['cvxopt_us'] / r[name + '_median_us']:.1f}x CVXOPT's {r['cvxopt_us']:.0f} µs); "
              f"30 obstacles ({r['many_rows']} rows) {r['many_' + name + '_median_us']:.1f} µs")
    print(f"inactive tick {r['inactive_median_us']:.1f} µs; max |u_exact2 - u_piqp| = "
          f"{r.get('max_exact2_vs_piqp', float('nan')):.1e}, max |u_piqp - u_cvxopt| = {r['max_piqp_vs_cvxopt']:.1e}")


if __name__ == "__main__":
    main()
