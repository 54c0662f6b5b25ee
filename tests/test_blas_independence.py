"""A run gives the same numbers whatever BLAS kernel numpy picks for the CPU.

numpy's ``@`` goes through OpenBLAS, which picks its kernels by CPU (``OPENBLAS_CORETYPE``
overrides the pick): different kernels round differently, and a closed loop grows the last
bit into a different run (before ``c3bf_mj/sums.py``, ``bicycle_multi_car`` on MuJoCo ended
at another ``final_state`` with the Prescott kernels). The loop's products are explicit sums
now; these runs must be bit for bit the same with the kernels of an old CPU.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from conftest import ROOT

#: scenes whose runs went through BLAS: the car among cars (MuJoCo) and the Kalman tracker
SCENES = (("bicycle_multi_car", "mujoco"), ("unicycle_crossing_tracked", "kinematic"))

_CODE = """
import hashlib, json, sys
from dataclasses import fields
import numpy as np
from c3bf_mj.runner import TIMING_FIELDS, run
from c3bf_mj.scenario import load_scenario
rng = np.random.default_rng(0)
A, B = rng.normal(size=(7, 5)), rng.normal(size=(5, 3))
out = {"probe": hashlib.sha256((A @ B).tobytes() + (A @ B[:, 0]).tobytes()).hexdigest()}
for stem, plant in json.loads(sys.argv[1]):
    r = run(load_scenario(f"scenarios/{stem}.yaml").with_overrides(plant=plant))
    s = {k: v for k, v in r.summary.items() if k not in TIMING_FIELDS + ("versions",)}
    h = hashlib.sha256()
    for f in fields(r.trace):
        if f.name != "filter_us":
            h.update(f.name.encode() + np.ascontiguousarray(getattr(r.trace, f.name)).tobytes())
    out[f"{stem}.{plant}"] = {"summary": json.dumps(s, sort_keys=True, default=str), "trace": h.hexdigest()}
print(json.dumps(out))
"""


def _runs(coretype: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
    env.update(MUJOCO_GL="disable", PYTHONPATH=str(ROOT))
    if coretype:
        env["OPENBLAS_CORETYPE"] = coretype
    done = subprocess.run([sys.executable, "-c", _CODE, json.dumps(SCENES)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_run_is_the_same_with_the_blas_kernels_of_another_cpu():
    native, old = _runs(None), _runs("Prescott")
    assert native.pop("probe") != old.pop("probe"), "OPENBLAS_CORETYPE changed nothing: the check would be empty"
    for name in native:
        assert native[name]["summary"] == old[name]["summary"], name
        assert native[name]["trace"] == old[name]["trace"], name
