"""One filter tick (barrier rows + CBF-QP) with 100 moving obstacles in the scene, measured in one run.

    python benchmarks/density_tick.py [--ticks N] [--spec scenarios/density/ackermann_1_10_mixed_100.yaml]

The scene is run 0 of a density spec (100 generated obstacles). Each sampled tick
puts the robot at a random point of its nominal route at a random time (obstacle
poses computed before the clock starts), and runs the run's own ``SafetyLayer.tick`` on it
(sensing, then its rows and QP: the compiled float path for the C3BF, the array path for the
DPCBF, and the tick's record), timed as the least of 3 runs: h for every obstacle (the trace's h), the rows of the
sensed ones only (within ``filter.sensing_radius``), the braking backup's rows for the C3BF,
the speed rows, and the QP with the scene's solver (exact2: the exact 2-input QP and slack
stages). The evasion is off (not part of rows + QP). The QP is active on most ticks
(u_ref = full acceleration). Printed per filter: sensed obstacles (median, max),
rows + QP time p50 / p99 (µs), the share of ticks the QP solved, relaxed (slack)
or passed through, and the p99 of the same ticks with PIQP (padded to the next
power of two of the rows present, and padded to every obstacle's rows) as ratios.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from c3bf_mj.robots import load_robot
from c3bf_mj.safety_filter import SafetyFilter
from c3bf_mj.safety_layer import SafetyLayer
from c3bf_mj.sweep import load_sweep

ROOT = Path(__file__).resolve().parent.parent
FILTERS = ("c3bf", "c3bf_pure", "dpcbf")


class PaddedToAll(SafetyFilter):
    """The QP padded to max_rows (every obstacle's rows) on every tick: the cost before."""

    def padded_size(self, k):
        return self.max_rows


def measure(scn, ticks: int, rng, qp_class=SafetyFilter, solver: str | None = None, repeat: int = 3) -> dict:
    """Rows + QP per tick (µs p50, p99; each tick the least of ``repeat`` runs), sensed counts and
    status shares; ``solver`` defaults to the scene's."""
    spec = load_robot(scn.robot)
    model = spec.control_model(heading=scn.initial.theta)
    field = scn.obstacle_field()
    layer = SafetyLayer(scn, spec, model, field)
    layer.evade = None  # rows + QP only
    qp = layer.qp
    layer.qp = qp_class(qp.u_min, qp.u_max, qp.max_rows, scn.filter.infeasible, solver=solver or scn.filter.solver)
    v_des = scn.reference.v_des
    u_ref = np.array([model.u_max[0], 0.0])
    times, sensed_n, status = [], [], []
    for j in range(ticks + 20):
        t = float(rng.uniform(0.0, 14.0))
        x = np.zeros(model.n)
        x[0], x[1] = v_des * t * rng.uniform(0.6, 1.0), rng.uniform(-0.5, 0.5)
        if model.theta_index is not None:
            x[model.theta_index] = rng.uniform(-0.3, 0.3)
            x[3] = rng.uniform(0.3, 1.0)
        else:
            x[2], x[3] = rng.uniform(0.3, 1.0), rng.uniform(-0.2, 0.2)
        field.states(t)  # the obstacle poses, before the clock
        x.setflags(write=False)
        elapsed = np.inf
        for _ in range(repeat):  # the least of `repeat` runs of the same tick: the shared machine's preemptions left out
            t0 = time.perf_counter()
            rec = layer.tick(t, x, x, u_ref)
            elapsed = min(elapsed, (time.perf_counter() - t0) * 1e6)
        if j >= 20:  # warm-up ticks (first solver set-ups) left out
            times.append(elapsed)
            sensed_n.append(int(rec.sensed.sum()))
            status.append(rec.status.label)
    times = np.array(times)
    return {"p50": float(np.percentile(times, 50)), "p99": float(np.percentile(times, 99)),
            "sensed_p50": float(np.median(sensed_n)), "sensed_max": int(max(sensed_n)),
            "solved": status.count("solved") / ticks, "slack": status.count("slack") / ticks,
            "inactive": status.count("inactive") / ticks, "obstacles": len(field)}


def benchmark_row(ticks: int = 500, spec: str | None = None) -> tuple[str, str, str, str]:
    """(figure, measured, goal, how) for results/benchmarks.md: the C3BF tick with the braking
    backup, exact2 (the default) and PIQP on the same ticks."""
    sweep = load_sweep(spec or ROOT / "scenarios" / "density" / "ackermann_1_10_mixed_100.yaml").on_plant("kinematic")
    scn = sweep.scenario(0, "c3bf")
    m = measure(scn, ticks, np.random.default_rng(1), solver="exact2")
    p = measure(scn, max(ticks // 5, 100), np.random.default_rng(1), solver="piqp")
    return ("filter tick, 100 moving obstacles (rows + QP), p99 (exact2)", f"{m['p99']:.0f} µs", "<= 200 µs",
            f"ackermann_1_10_mixed_100 run 0 with the braking backup, {ticks} ticks, {m['sensed_p50']:.0f} sensed "
            f"(p50, max {m['sensed_max']}), slack on {100 * m['slack']:.0f} % of ticks; p50 {m['p50']:.0f} µs; "
            f"piqp on the first {max(ticks // 5, 100)} of them p50 {p['p50']:.0f} / p99 {p['p99']:.0f} µs "
            f"({p['p99'] / m['p99']:.1f}x the p99)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=2000)
    ap.add_argument("--spec", default=str(ROOT / "scenarios" / "density" / "ackermann_1_10_mixed_100.yaml"))
    args = ap.parse_args()
    sweep = load_sweep(args.spec).on_plant("kinematic")
    print(f"{Path(args.spec).name}, run 0: {args.ticks} ticks per filter")
    print(f"{'filter':>10} {'obstacles':>9} {'sensed p50/max':>14} {'tick p50 µs':>11} {'tick p99 µs':>11} "
          f"{'solved':>6} {'slack':>6} {'inactive':>8} {'piqp p99 / p99':>15} {'piqp padded-to-all p99 / p99':>29}")
    for f in FILTERS:
        scn = sweep.scenario(0, f)
        new = measure(scn, args.ticks, np.random.default_rng(1))
        few = max(args.ticks // 10, 50)  # PIQP's ticks cost up to 100x more: fewer of them
        piqp_ = measure(scn, few, np.random.default_rng(1), solver="piqp")
        old = measure(scn, few, np.random.default_rng(1), PaddedToAll, solver="piqp")
        print(f"{f:>10} {new['obstacles']:>9} {new['sensed_p50']:>8.0f} / {new['sensed_max']:<3} {new['p50']:>11.1f} "
              f"{new['p99']:>11.1f} {new['solved']:>6.2f} {new['slack']:>6.2f} {new['inactive']:>8.2f} "
              f"{piqp_['p99'] / new['p99']:>15.1f} {old['p99'] / new['p99']:>29.1f}")


if __name__ == "__main__":
    main()
