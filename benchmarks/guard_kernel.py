"""Whole runs with the guard's manoeuvre rollouts compiled (Numba) against the same runs in Python.

    python benchmarks/guard_kernel.py [--repeat N]

The scenes are where the guard works hardest: the car in the 8-obstacle traffic draw of the
safety family on MuJoCo, and two shipped scenes with moving obstacles. Each run is timed whole
(``run()``), alternately with ``manoeuvres.COMPILED`` on and off, the least of ``repeat``; the
two summaries must be equal but for timing fields (the kernel gives the same floats).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")

import c3bf_mj.manoeuvres as manoeuvres  # noqa: E402
from c3bf_mj.families import all_scenes  # noqa: E402
from c3bf_mj.runner import TIMING_FIELDS, run  # noqa: E402
from c3bf_mj.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def scenes() -> list:
    """(label, scenario) of the measured runs."""
    traffic = next(fs for fs in all_scenes("ackermann_1_10", "mujoco", "braking", ("traffic",))
                   if fs.label.endswith("draw1"))
    out = [("car in traffic (8 obstacles, MuJoCo)", traffic.scenario)]
    for name in ("bicycle_multi_car", "unicycle_overtaking"):
        out.append((f"{name} (MuJoCo)", load_scenario(ROOT / "scenarios" / f"{name}.yaml").with_overrides(plant="mujoco")))
    return out


def measure(scn, repeat: int) -> tuple[float, float]:
    """(compiled s, Python s): the least of ``repeat`` whole runs each; raises if the summaries differ."""
    times, summaries = {True: [], False: []}, {}
    try:
        for compiled in (True, False):  # warm-up: kernel load, model cache
            manoeuvres.COMPILED = compiled
            run(scn)
        for _ in range(repeat):
            for compiled in (True, False):
                manoeuvres.COMPILED = compiled
                t0 = time.perf_counter()
                res = run(scn)
                times[compiled].append(time.perf_counter() - t0)
                summaries[compiled] = {k: v for k, v in res.summary.items() if k not in TIMING_FIELDS}
    finally:
        manoeuvres.COMPILED = True
    if summaries[True] != summaries[False]:
        raise AssertionError(f"{scn.name}: the compiled rollouts changed the summary")
    return min(times[True]), min(times[False])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for label, scn in scenes():
        fast, slow = measure(scn, args.repeat)
        print(f"{label:40s} compiled {fast:6.2f} s  Python {slow:6.2f} s  speed-up {slow / fast:5.2f}x")


if __name__ == "__main__":
    main()
