"""Whole runs with a compiled kernel (Numba) on against the same runs with it off (Python).

    python benchmarks/kernels.py [--repeat N]

Two kernels have a switch: the guard's manoeuvre rollouts (``manoeuvres.COMPILED``), timed where
the guard works hardest (the car in the 8-obstacle traffic draw of the safety family on MuJoCo,
and two shipped scenes with moving obstacles), and the safety layer's float path
(``safety_layer.COMPILED``, ``row_kernel``), timed on two shipped scenes on both plants. Each run
is timed whole (``run()``), alternately with the switch on and off, the least of ``repeat``; the
two summaries must be equal but for timing fields (each kernel gives the same floats).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")

import c3bf_mj.manoeuvres as manoeuvres  # noqa: E402
import c3bf_mj.safety_layer as safety_layer  # noqa: E402
from c3bf_mj.families import all_scenes  # noqa: E402
from c3bf_mj.runner import TIMING_FIELDS, run  # noqa: E402
from c3bf_mj.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
#: kernel name -> the module whose COMPILED switch turns it on
SWITCHES = {"guard rollouts": manoeuvres, "float path": safety_layer}


def scenes() -> list:
    """(kernel, label, scenario) of the measured runs."""
    traffic = next(fs for fs in all_scenes("ackermann_1_10", "mujoco", "braking", ("traffic",))
                   if fs.label.endswith("draw1"))
    def shipped(name, plant):
        return load_scenario(ROOT / "scenarios" / f"{name}.yaml").with_overrides(plant=plant)

    out = [("guard rollouts", "car in traffic (8 obstacles, MuJoCo)", traffic.scenario)]
    out += [("guard rollouts", f"{name} (MuJoCo)", shipped(name, "mujoco"))
            for name in ("bicycle_multi_car", "unicycle_overtaking")]
    out += [("float path", f"{name} ({plant})", shipped(name, plant))
            for name in ("unicycle_multi_static", "unicycle_overtaking") for plant in ("mujoco", "kinematic")]
    return out


def measure(scn, repeat: int, kernel: str = "guard rollouts") -> tuple[float, float]:
    """(compiled s, Python s): the least of ``repeat`` whole runs each; raises if the summaries differ."""
    switch = SWITCHES[kernel]
    times, summaries = {True: [], False: []}, {}
    try:
        for compiled in (True, False):  # warm-up: kernel load, model cache
            switch.COMPILED = compiled
            run(scn)
        for _ in range(repeat):
            for compiled in (True, False):
                switch.COMPILED = compiled
                t0 = time.perf_counter()
                res = run(scn)
                times[compiled].append(time.perf_counter() - t0)
                summaries[compiled] = {k: v for k, v in res.summary.items() if k not in TIMING_FIELDS}
    finally:
        switch.COMPILED = True
    if summaries[True] != summaries[False]:
        raise AssertionError(f"{scn.name}: the compiled {kernel} changed the summary")
    return min(times[True]), min(times[False])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for kernel, label, scn in scenes():
        fast, slow = measure(scn, args.repeat, kernel)
        print(f"{kernel:15s} {label:40s} compiled {fast:6.2f} s  Python {slow:6.2f} s  speed-up {slow / fast:5.2f}x")


if __name__ == "__main__":
    main()
