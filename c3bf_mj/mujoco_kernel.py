"""The MuJoCo plant's clearance and quiet physics steps compiled with Numba, calling MuJoCo's C
library directly.

``clearances`` is ``MujocoPlant._clearance``'s loop in one call: the pair bounds of
``clearance_kernel.pair_bounds``, then ``mj_geomDistance`` on each obstacle's pairs in order of their
bound until the bound exceeds the best distance by the slack. It calls the same C function the
Python bindings wrap (found in the package's ``libmujoco``, its address given to LLVM by name, so
the compiled code can be cached), on the same model and data, so it gives the same floats.
``steps`` runs the physics steps of a control period after its first (the obstacles at constant
velocity posed before each, as ``MujocoPlant._pose_obstacles``) where the contact monitor rests, and
``measure`` poses them, runs ``mj_step1`` and the clearance;
``AVAILABLE`` is False where the library is not found, and the plant then keeps its Python loop.
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys

import numpy as np
import mujoco
from numba import njit, types

from c3bf_mj import clearance_kernel
from c3bf_mj.kernel_cache import drop_stale_cache


def _library() -> ctypes.CDLL | None:
    """MuJoCo's C library as the bindings load it (the copy inside the ``mujoco`` package)."""
    here = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        for path in sorted(glob.glob(os.path.join(here, pattern))):
            try:
                return ctypes.CDLL(path)
            except OSError:
                continue
    return None


_lib, _version = _library(), mujoco.__version__
_FUNCTIONS = ("mj_geomDistance", "mj_step", "mj_step1")
AVAILABLE = _lib is not None and all(hasattr(_lib, name) for name in _FUNCTIONS)
if AVAILABLE:
    import llvmlite.binding as llvm

    for _name in _FUNCTIONS:
        llvm.add_symbol(_name, ctypes.cast(getattr(_lib, _name), ctypes.c_void_p).value)

drop_stale_cache("mujoco_kernel", (clearance_kernel, sys.modules[__name__]), also=_version)  # a new libmujoco: recompile
# mjtNum mj_geomDistance(const mjModel*, const mjData*, int geom1, int geom2, mjtNum distmax, mjtNum fromto[6]);
# the pointers as machine integers (the same registers on every 64-bit ABI Numba targets)
_geom_distance = types.ExternalFunction(
    "mj_geomDistance", types.float64(types.intp, types.intp, types.int32, types.int32, types.float64, types.intp))
_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))  # void mj_step(const mjModel*, mjData*)
_step1 = types.ExternalFunction("mj_step1", types.void(types.intp, types.intp))
_pair_bounds = clearance_kernel.pair_bounds


@njit(cache=True)
def clearances(model, data, xpos, pairs, reach, starts, low, order, fromto, dist_max, slack, out):
    """Each obstacle's clearance ``out`` (k,) m (written): the least ``mj_geomDistance`` (capped at
    ``dist_max``) over its robot-obstacle geom pairs ``starts[j]:starts[j + 1]`` of ``pairs`` (P, 2),
    skipping pairs whose lower bound (``clearance_kernel.pair_bounds`` with ``reach``, into ``low`` and
    ``order``) exceeds the best so far by ``slack`` m. ``model``, ``data``: the addresses of the
    mjModel and mjData (``_address``), ``xpos`` the data's geom_xpos (ngeom, 3), ``fromto`` (6,)
    scratch. Returns 0 (only a scalar: see ``clearance_kernel.box_clearances``)."""
    _pair_bounds(xpos, pairs, reach, starts, low, order)
    buf = fromto.ctypes.data
    for j in range(starts.size - 1):
        best = dist_max
        for i in range(starts[j], starts[j + 1]):
            p = order[i]
            if low[p] > best + slack:
                break
            d = _geom_distance(model, data, np.int32(pairs[p, 0]), np.int32(pairs[p, 1]), dist_max, buf)
            if d < best:  # = min(best, d)
                best = d
        out[j] = best
    return 0


@njit(cache=True)
def _pose(mocap_pos, linear, t):
    """The obstacles ``linear`` (L, 5) rows (mocap id, x0, y0, vx, vy) to c0 + v t in ``mocap_pos`` (nmocap, 3)."""
    for row in range(linear.shape[0]):
        mid = int(linear[row, 0])
        mocap_pos[mid, 0] = linear[row, 1] + linear[row, 3] * t
        mocap_pos[mid, 1] = linear[row, 2] + linear[row, 4] * t


@njit(cache=True)
def steps(model, data, mocap_pos, linear, t, h, substeps):
    """Physics steps 1 .. substeps - 1 of the control period from t (s), h (s) each: before step j the
    obstacles ``linear`` are posed at t + j h (``_pose``), then ``mj_step``. Returns 0."""
    for j in range(1, substeps):
        _pose(mocap_pos, linear, t + j * h)
        _step(model, data)
    return 0


@njit(cache=True)
def measure(model, data, mocap_pos, linear, t, xpos, pairs, reach, starts, low, order, fromto, dist_max, slack, out):
    """``MujocoPlant.measure``'s physics: the obstacles ``linear`` posed at t (``_pose``), ``mj_step1``,
    then ``clearances`` into ``out``. Returns 0."""
    _pose(mocap_pos, linear, t)
    _step1(model, data)
    return clearances(model, data, xpos, pairs, reach, starts, low, order, fromto, dist_max, slack, out)


def warm() -> None:
    """Compile (or load from the cache) the kernels, on a model of two spheres."""
    m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size="0.1"/><body mocap="true" pos="1 0 0">'
                                       '<geom size="0.1"/></body></worldbody></mujoco>')
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    out = np.empty(1)
    clearances(m._address, d._address, d.geom_xpos, np.array([[0, 1]], dtype=np.int64), np.full((1, 2), 0.2),
               np.array([0, 1], dtype=np.int64), np.empty(1), np.empty(1, dtype=np.int64), np.zeros(6), 20.0, 1e-3, out)
    linear = np.array([[0.0, 1.0, 0.0, 0.1, 0.0]])
    steps(m._address, d._address, d.mocap_pos, linear, 0.0, m.opt.timestep, 2)
    measure(m._address, d._address, d.mocap_pos, linear, 0.0, d.geom_xpos, np.array([[0, 1]], dtype=np.int64),
            np.full((1, 2), 0.2), np.array([0, 1], dtype=np.int64), np.empty(1), np.empty(1, dtype=np.int64),
            np.zeros(6), 20.0, 1e-3, out)
