"""``qp2``'s dual active-set loop compiled with Numba: the same operations in the same order, the
same floats.

With many rows (30 obstacles: 64) the loop's residual passes and the enumeration of the restricted
QPs were most of an active tick, in Python. Here the constraints are the barrier rows (the arrays
the filter has) followed by the box; ties for the most violated go to the first, as ``list.index``
did. The Farkas check that follows a restricted QP without a feasible point stays in Python
(``qp2.infeasible``: it uses ``math.hypot``, whose CPython algorithm Numba does not share).
``tests/test_qp2.py`` checks the compiled loop against this source run uncompiled
(``NUMBA_DISABLE_JIT``), bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_compile = njit(cache=True)


@_compile
def _cons(L, off, E, j):
    """Constraint j as (a, c, b): row j of (L, off), or row j - k of E beyond the k rows."""
    k = off.size
    if j < k:
        return L[j, 0], L[j, 1], off[j]
    return E[j - k, 0], E[j - k, 1], E[j - k, 2]


@_compile
def _all_hold(L, off, E, S, n, u0, u1, floor):
    """Whether each constraint S[:n] holds at u to ``floor``."""
    for t in range(n):
        a, c, b = _cons(L, off, E, S[t])
        if not a * u0 + c * u1 + b >= floor:
            return False
    return True


@_compile
def _restricted(r0, r1, L, off, E, S, n, floor):
    """``min |u - r|^2`` over the constraints S[:n] (n <= 3) by enumerating their subsets of at
    most two, with the expressions of ``qp_polish.polish``: (found, u0, u1, count, p0, p1), p0 and
    p1 the positions in S of the ``count`` active ones."""
    if n == 1:  # the loops below for one constraint, unrolled
        a, c, bb = _cons(L, off, E, S[0])
        v = a * r0 + c * r1 + bb
        if v >= floor:
            return True, r0, r1, 0, -1, -1
        aa = a * a + c * c
        if v >= 0.0 or aa < 1e-24:
            return False, r0, r1, 0, -1, -1
        mu = -(a * r0 + c * r1 + bb) / aa
        u0, u1 = r0 + mu * a, r1 + mu * c
        if a * u0 + c * u1 + bb >= floor:
            return True, u0, u1, 1, 0, -1
        return False, r0, r1, 0, -1, -1
    if _all_hold(L, off, E, S, n, r0, r1, floor):
        return True, r0, r1, 0, -1, -1
    for j in range(n):
        a, c, bb = _cons(L, off, E, S[j])
        if a * r0 + c * r1 + bb >= 0.0:
            continue
        aa = a * a + c * c
        if aa < 1e-24:
            continue
        mu = -(a * r0 + c * r1 + bb) / aa
        u0, u1 = r0 + mu * a, r1 + mu * c
        if _all_hold(L, off, E, S, n, u0, u1, floor):
            return True, u0, u1, 1, j, -1
    for i in range(n):  # the pairs in the order of itertools.combinations
        for j in range(i + 1, n):
            a, c, bb = _cons(L, off, E, S[i])
            d, e, f = _cons(L, off, E, S[j])
            det = a * e - c * d
            if abs(det) < 1e-12 * (1.0 + max(abs(a), abs(c), abs(d), abs(e))) ** 2:
                continue
            u0, u1 = (-bb * e + f * c) / det, (-f * a + bb * d) / det  # both tight
            g0, g1 = u0 - r0, u1 - r1  # = A^T mu
            if (g0 * e - g1 * d) / det < -1e-9 or (a * g1 - c * g0) / det < -1e-9:
                continue
            if _all_hold(L, off, E, S, n, u0, u1, floor):
                return True, u0, u1, 2, i, j
    return False, r0, r1, 0, -1, -1


@_compile
def active_set(r0, r1, L, off, E, floor):
    """``qp2``'s dual active-set method over the rows ``L[j] u + off[j] >= 0`` (L (k, 2), off (k,))
    and then the constraints E (e, 3), ``E[i, :2] u + E[i, 2] >= 0`` (the box): (status, u0, u1, n,
    s0, s1, s2). status 0: u is the optimum; 1: the restricted QP over the constraints s0..s2 (the
    first n, numbered rows first) has no feasible point (the Farkas check decides); 2: undecided."""
    total = off.size + E.shape[0]
    u0, u1 = r0, r1
    S = np.zeros(3, dtype=np.int64)
    act0, act1, nact = -1, -1, 0
    for _ in range(2 * total + 2):
        jw, worst = -1, 0.0
        for j in range(total):
            a, c, bb = _cons(L, off, E, j)
            v = a * u0 + c * u1 + bb
            if jw < 0 or v < worst:
                jw, worst = j, v
        if jw < 0 or worst >= floor:
            return 0, u0, u1, 0, -1, -1, -1
        # S = active + [jw]
        if nact == 0:
            S[0], n = jw, 1
        elif nact == 1:
            S[0], S[1], n = act0, jw, 2
        else:
            S[0], S[1], S[2], n = act0, act1, jw, 3
        found, u0, u1, count, p0, p1 = _restricted(r0, r1, L, off, E, S, n, floor)
        if not found:
            return 1, u0, u1, n, S[0], S[1], S[2]
        act0 = S[p0] if count > 0 else -1
        act1 = S[p1] if count > 1 else -1
        nact = count
    return 2, u0, u1, 0, -1, -1, -1


def warm() -> None:
    """Compile (or load from the cache) the kernel: one solve of a small QP."""
    box = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]])
    active_set(1.0, 1.0, np.array([[-1.0, 0.0]]), np.array([0.5]), box, -1e-9)
