"""Every benchmark in one command: a table of ratios, each measured in one run.

    python benchmarks/run_all.py [--quick]

Writes ``results/benchmarks.md``. Figures (goals from the project's issues):
- the CBF-QP on the active ticks of real runs (``filter_qp.py``) against the same QP solved
  with CVXOPT, the paper's solver: >= 20x; median <= 22 µs, p99 <= 60 µs, 30 obstacles <= 40 µs,
  an inactive tick <= 5 µs (the default solver, exact2; PIQP beside it);
- one filter tick (rows + QP) with 100 moving obstacles (``density_tick.py``): p99 <= 200 µs,
  exact2 against PIQP on the same ticks;
- one MuJoCo run against physics alone (mj_step of the same model, the same substeps and the
  controls and obstacle poses that run produced, replayed in the same benchmark run): >= 0.55;
- run with recording against without: <= 1.15;
- sweep on 2 workers against 1: >= 1.8x, and >= 0.9 of the machine's own two-process ceiling
  (the same work in one process alone against two at once, measured in the same run);
- kinematic plant: >= 200 simulated s per wall s;
- whole runs with the guard's rollouts and with the safety layer's float path compiled against
  Python (``kernels.py``; no goal set: the speed-up each brings, the summaries equal).
The table ends with the commit measured, the wall-clock span and the host's CPU steal over the run
(``/proc/stat``), which moves these figures by tens of percent between hours.
Needs the ``bench`` extra (cvxopt) for the first figure.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "disable")
HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import density_tick  # noqa: E402
import filter_qp  # noqa: E402
import kernels  # noqa: E402
import mujoco_loop  # noqa: E402
import recording_overhead  # noqa: E402

from c3bf_mj.runner import run  # noqa: E402
from c3bf_mj.scenario import FilterSpec, load_scenario  # noqa: E402


def _warm_up() -> None:
    scn = load_scenario(ROOT / "scenarios" / "unicycle_overtaking.yaml")
    run(scn.model_copy(update={"duration": 0.1}))


def sweep_speedup(runs: int):
    """Wall time of the same sweep on 1 worker (in-process), on 2 with the embedded cluster's
    start-up included, and on an already running 2-worker cluster (steady-state throughput)."""
    import logging

    from distributed import Client, LocalCluster

    from c3bf_mj.sweep import execute, load_sweep

    sw = load_sweep(ROOT / "scenarios" / "sweeps" / "unicycle_overtaking_mc.yaml")
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, kw in (("one", dict(workers=1)), ("two", dict(workers=2))):
            t0 = time.perf_counter()
            execute(sw, Path(tmp) / label, runs=runs, progress=False, **kw)
            times[label] = time.perf_counter() - t0
        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            client.run(_warm_up)  # imports and first model compilation before the clock starts
            t0 = time.perf_counter()
            execute(sw, Path(tmp) / "warm", runs=runs, scheduler=cluster.scheduler_address, progress=False)
            times["warm"] = time.perf_counter() - t0
    return times


def _half_sweep(runs: int, barrier, results) -> None:
    """One process of the ceiling: imports and a warm-up, then (after ``barrier``) the sweep's first
    ``runs`` runs in-process; puts its wall time (s) on ``results``."""
    from c3bf_mj.sweep import execute, load_sweep

    _warm_up()
    sw = load_sweep(ROOT / "scenarios" / "sweeps" / "unicycle_overtaking_mc.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        if barrier is not None:
            barrier.wait()
        t0 = time.perf_counter()
        execute(sw, Path(tmp), runs=runs, progress=False)
        results.put(time.perf_counter() - t0)


def two_process_ceiling(runs: int) -> tuple[float, float, float]:
    """The machine's own two-process ceiling for the sweep's work: the same ``runs`` runs in one
    process alone (t1), then in each of two processes at once (t2, the slower); the ceiling on a
    2-worker speed-up is 2 t1 / t2 (2.0 on two free, equal cores). Returns (ceiling, t1, t2)."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    one = ctx.Process(target=_half_sweep, args=(runs, None, out))
    one.start()
    t1 = out.get()
    one.join()
    barrier = ctx.Barrier(2)
    procs = [ctx.Process(target=_half_sweep, args=(runs, barrier, out)) for _ in range(2)]
    for p in procs:
        p.start()
    t2 = max(out.get() for _ in procs)
    for p in procs:
        p.join()
    return 2.0 * t1 / t2, t1, t2


def kinematic_rate(repeat: int) -> float:
    """Simulated s per wall s of unicycle_overtaking on the kinematic plant (median of ``repeat``)."""
    scn = load_scenario(ROOT / "scenarios" / "unicycle_overtaking.yaml").with_overrides(plant="kinematic")
    run(scn)
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run(scn)
        walls.append(time.perf_counter() - t0)
    return scn.duration / float(np.median(walls))


def _cpu_times() -> list[int] | None:
    """The machine's CPU times (jiffies) from the first line of /proc/stat, None where there is none."""
    try:
        return [int(v) for v in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    except (OSError, ValueError, IndexError):
        return None


def _provenance(start: time.struct_time, cpu0: list[int] | None) -> str:
    """Where and when the figures were measured: commit, UTC span, the host's steal over the run."""
    import subprocess

    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                                ":!results/benchmarks.md"],  # its own output, rewritten by every run
                               cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
        commit += " with uncommitted changes" if dirty else ""
    except (OSError, subprocess.CalledProcessError):
        commit = "an unknown commit (no git)"
    span = f"{time.strftime('%Y-%m-%d %H:%M', start)}-{time.strftime('%H:%M', time.gmtime())} UTC"
    cpu1, steal = _cpu_times(), "not known (no /proc/stat)"
    if cpu0 and cpu1 and len(cpu0) > 7 and sum(cpu1[:8]) > sum(cpu0[:8]):  # (guest time is in user time already)
        steal = f"{100.0 * (cpu1[7] - cpu0[7]) / (sum(cpu1[:8]) - sum(cpu0[:8])):.0f} %"
    return (f"Measured on commit {commit}, {span}; the host took {steal} of the CPU time over the run "
            f"(steal, /proc/stat). The machine's speed moves between hours: read each figure as this run's ratio.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and sweep runs")
    args = ap.parse_args()
    reps, sweep_runs = (1, 8) if args.quick else (3, 24)
    rows, start, cpu0 = [], time.gmtime(), _cpu_times()

    q = filter_qp.measure(reps)
    cvx, best = q["cvxopt_us"], getattr(FilterSpec(), "solver", "piqp")
    how = (f"{q['solved_ticks']} active ticks solved without slack, from 3 kinematic scenes; "
           f"CVXOPT {cvx:.0f} µs; max \\|u_exact2 - u_piqp\\| = {q.get('max_exact2_vs_piqp', float('nan')):.1e}, "
           f"max \\|u_piqp - u_cvxopt\\| = {q['max_piqp_vs_cvxopt']:.1e}")
    for name in reversed(filter_qp.SOLVERS):
        label = f"filter tick: CVXOPT / filter ({name}{', the default' if name == best else ''})"
        rows.append((label, f"{cvx / q[name + '_median_us']:.1f}x", ">= 20x" if name == best else "-",
                     f"median {q[name + '_median_us']:.1f} µs; " + (how if name == best else "same ticks")))
    rows.append((f"active tick, median / p99 ({best})", f"{q[best + '_median_us']:.1f} / {q[best + '_p99_us']:.1f} µs",
                 "<= 22 / <= 60 µs", f"piqp {q['piqp_median_us']:.1f} / {q['piqp_p99_us']:.1f} µs; with the slack "
                 f"ticks ({q['active_ticks']} in all) p99 {q[best + '_all_p99_us']:.1f} µs ({best})"
                 + (f", {q['piqp_all_p99_us']:.1f} µs (piqp)" if best != "piqp" else "")))
    rows.append((f"30 obstacles, active tick ({best})", f"{q['many_' + best + '_median_us']:.1f} µs", "<= 40 µs",
                 f"{q['many_rows']} rows (cone + braking + speed), median of 300 active ticks; piqp "
                 f"{q['many_piqp_median_us']:.1f} µs"))
    rows.append(("inactive tick", f"{q['inactive_median_us']:.1f} µs", "<= 5 µs",
                 f"`SafetyFilter.solve` when clip(u_ref) satisfies every row, {q['inactive_ticks']} ticks of the same runs "
                 "(the compiled float path decides these ticks without it)"))
    rows.append(density_tick.benchmark_row(500 if args.quick else 1000))
    for name in ("unicycle_multi_static", "unicycle_overtaking"):
        lp, ph, res, steps = mujoco_loop.measure(str(ROOT / "scenarios" / f"{name}.yaml"), reps)
        rows.append((f"MuJoCo run / physics alone: {name}", f"{lp / ph:.3f}", ">= 0.55",
                     f"{len(res.scenario.obstacles)} obstacles, whole run() {lp:.1f} vs mj_step alone {ph:.1f} "
                     f"simulated s per wall s (medians of {reps})"))
    scn = load_scenario(ROOT / "scenarios" / "unicycle_overtaking.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        plain, recorded, _ = recording_overhead.measure(scn, reps, Path(tmp))
    rows.append(("run with recording / without", f"{np.median(recorded) / np.median(plain):.3f}", "<= 1.15",
                 f"unicycle_overtaking on MuJoCo, {np.median(plain):.2f} s vs {np.median(recorded):.2f} s"))
    t = sweep_speedup(sweep_runs)
    speedup = t["one"] / t["warm"]
    rows.append(("sweep 2 workers / 1 worker (speed-up)", f"{speedup:.2f}x", ">= 1.8x",
                 f"unicycle_overtaking_mc on MuJoCo, {sweep_runs} runs x 2 filters: 1 worker {t['one']:.1f} s, "
                 f"2 workers of a running cluster {t['warm']:.1f} s; {t['one'] / t['two']:.2f}x "
                 f"({t['two']:.1f} s) with `--workers 2` starting its cluster"))
    ceiling, t1, t2 = two_process_ceiling(sweep_runs // 2)
    rows.append(("sweep speed-up / the machine's two-process ceiling", f"{speedup / ceiling:.2f}", ">= 0.9",
                 f"ceiling {ceiling:.2f}x: the sweep's first {sweep_runs // 2} runs x 2 filters in one process alone "
                 f"{t1:.1f} s, in each of two processes at once {t2:.1f} s (the slower); speed-up {speedup:.2f}x as above"))
    rate = kinematic_rate(reps)
    rows.append(("kinematic plant", f"{rate:.1f}", ">= 200", f"unicycle_overtaking: simulated s per wall s (median of {reps})"))
    for kernel, label, scn in kernels.scenes():
        fast, slow = kernels.measure(scn, reps, kernel)
        rows.append((f"run with compiled / Python {kernel}: {label}", f"{slow / fast:.2f}x", "-",
                     f"whole run() {fast:.2f} s vs {slow:.2f} s (the least of {reps}), summaries equal"))

    head = "| figure | measured | goal | how |\n|---|---|---|---|"
    body = "\n".join(f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows)
    text = (f"# Benchmarks\n\n`python benchmarks/run_all.py{' --quick' if args.quick else ''}` on "
            f"{os.cpu_count()} cores; each figure is a ratio measured within this one run.\n\n{head}\n{body}\n\n"
            f"{_provenance(start, cpu0)}\n")
    print(text)
    out = ROOT / "results" / "benchmarks.md"
    out.parent.mkdir(exist_ok=True)
    out.write_text(text)


if __name__ == "__main__":
    main()
