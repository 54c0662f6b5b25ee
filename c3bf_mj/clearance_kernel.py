"""The plants' clearances compiled with Numba: the kinematic plant's closed forms of ``geometry`` (the
same floats), and the MuJoCo plant's bounds that decide which geom pairs it measures.

``box_clearances`` gives, for a box or disc footprint, the signed distance to each obstacle the
closed forms decide: a circle from a box footprint (``box_point_distance``), an ellipse's polygon
from either (``gjk_box_ellipse``); NaN where ``ObstacleField.clearances`` decides in Python (a
circle from a disc footprint, which needs CPython's ``math.hypot``) or the polygon distance of
``geometry`` must (an overlap). The functions compiled are ``geometry``'s own, so interpreted and
compiled runs give the same numbers.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from c3bf_mj import geometry
from c3bf_mj.kernel_cache import compiled_with, drop_stale_cache

drop_stale_cache("clearance_kernel", (geometry, sys.modules[__name__]))
_box_point_distance = njit(cache=True)(geometry.box_point_distance)
_box_support = njit(cache=True)(geometry.box_support)
_gjk = compiled_with(geometry.gjk_box_ellipse, box_support=_box_support,
                     ellipse_polygon_support=njit(cache=True)(geometry.ellipse_polygon_support),
                     _segment_closest=njit(cache=True)(geometry._segment_closest),
                     _contains_origin=njit(cache=True)(geometry._contains_origin))


@njit(cache=True)
def box_clearances(out, box, fr, centres, yaws, circle, radius, c1, c2, vertices, counts):
    """How many of the clearances ``out`` (k,) m (written) are NaN, for the footprint ``box`` = (lo0, lo1, hi0, hi1, x, y, yaw)
    grown by fr (m) against obstacles at ``centres`` (k, 2) with ``yaws`` (k,): circles (``circle``
    (k,) bool) of ``radius`` (k,), ellipses of semi-axes c1, c2 (k,) whose polygons are
    ``vertices[i, :counts[i]]`` (k, P, 2). NaN for an overlap and for a circle from a disc footprint
    (lo = hi: ``ObstacleField.clearances`` takes those with CPython's ``math.hypot``). Only a scalar
    is returned: boxing an array calls back into Python, where a signal's handler could raise inside
    the compiled code."""
    lo0, lo1, hi0, hi1, x, y, yaw = box
    posed = (lo0, lo1, hi0, hi1, x, y, math.cos(yaw), math.sin(yaw))
    disc = lo0 == hi0 and lo1 == hi1
    missing = 0
    for i in range(centres.shape[0]):
        out[i] = np.nan
        cx, cy = centres[i, 0], centres[i, 1]
        if circle[i]:
            if not disc:
                out[i] = _box_point_distance(posed, cx, cy) - radius[i] - fr
        else:
            gap = _gjk(posed, vertices[i, :counts[i]], c1[i], c2[i], cx, cy, math.cos(yaws[i]), math.sin(yaws[i]))
            if gap > 1e-9:  # (NaN: overlap)
                out[i] = gap - fr
        missing += int(out[i] != out[i])
    return missing


@njit(cache=True)
def pair_bounds(xpos, pairs, reach, starts, low, order):
    """Lower bounds ``low`` (P,) m (written) on the distance of each robot-obstacle geom pair: ``pairs``
    (P, 2) geom ids at positions ``xpos`` (ngeom, 3) m, ``reach`` (P, 2) m their bounding spheres' summed
    radii and the robot geom's radius plus the obstacle geom's horizontal reach about its upright axis
    (NaN: none), the larger of the two bounds. ``order`` (P,) (written): within each obstacle's pairs
    ``starts[j]:starts[j + 1]``, the pairs by increasing bound (ties in pair order). Returns 0 (only a
    scalar: see ``box_clearances``)."""
    for p in range(pairs.shape[0]):
        r, o = pairs[p, 0], pairs[p, 1]
        dx, dy, dz = xpos[r, 0] - xpos[o, 0], xpos[r, 1] - xpos[o, 1], xpos[r, 2] - xpos[o, 2]
        bound = math.sqrt(dx * dx + dy * dy + dz * dz) - reach[p, 0]
        if reach[p, 1] == reach[p, 1]:
            bound = max(bound, math.sqrt(dx * dx + dy * dy) - reach[p, 1])
        low[p] = bound
    for j in range(starts.size - 1):
        for i in range(starts[j], starts[j + 1]):  # insertion sort: a few pairs per obstacle
            order[i] = i
            k = i
            while k > starts[j] and low[order[k]] < low[order[k - 1]]:
                order[k], order[k - 1] = order[k - 1], order[k]
                k -= 1
    return 0


def warm() -> None:
    """Compile (or load from the cache) the kernels: ``box_clearances`` for read-only states, as
    ``ObstacleField.states`` gives them, and ``pair_bounds``."""
    c, yaw = np.zeros((1, 2)), np.zeros(1)
    for a in (c, yaw):
        a.setflags(write=False)
    box_clearances(np.empty(1), (0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0), 0.0, c, yaw, np.ones(1, dtype=bool), np.ones(1),
                   np.zeros(1), np.zeros(1), np.zeros((1, 1, 2)), np.ones(1, dtype=np.int64))
    pair_bounds(np.zeros((2, 3)), np.array([[0, 1]], dtype=np.int64), np.ones((1, 2)), np.array([0, 1], dtype=np.int64),
                np.empty(1), np.empty(1, dtype=np.int64))
