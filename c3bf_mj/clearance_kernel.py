"""The kinematic plant's clearance compiled with Numba: the closed forms of ``geometry``, the same floats.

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


def warm() -> None:
    """Compile (or load from the cache) the kernel for read-only states, as ``ObstacleField.states``
    gives them."""
    c, yaw = np.zeros((1, 2)), np.zeros(1)
    for a in (c, yaw):
        a.setflags(write=False)
    box_clearances(np.empty(1), (0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0), 0.0, c, yaw, np.ones(1, dtype=bool), np.ones(1),
                   np.zeros(1), np.zeros(1), np.zeros((1, 1, 2)), np.ones(1, dtype=np.int64))
