"""Exact solvers of the filter's QPs for two inputs, in plain floats (``filter.solver: exact2``).

A constraint is a float triple ``(a, c, b)`` meaning ``a u0 + c u1 + b >= 0``.

- :func:`hard_optimum`: ``min |u - r|^2`` over rows and the box (the CBF-QP), by a dual active-set
  method; it returns the optimum, :data:`INFEASIBLE` when a Farkas certificate shows that no u
  meets the rows, or None when it cannot decide (degenerate beyond tolerance).
- :func:`soft_optimum`: the slack stage ``min |u - r|^2 + w |s|^2`` s.t. ``a_i u + b_i + s_i >= 0``
  (soft rows), hard rows and the box. Eliminating ``s_i = max(0, -(a_i u + b_i))`` leaves a
  strictly convex piecewise quadratic F(u) over the hard set. Newton's method on its pieces:
  with V the soft rows violated at u, the quadratic of that piece
  ``q_V(v) = |v - r|^2 / 2 + w/2 sum_V (a_i v + b_i)^2`` is minimised over the hard set exactly
  (a Cholesky change of variables ``y = L^T v``, ``L L^T = I + w sum_V a_i a_i^T``, turns it into
  the projection that :func:`hard_optimum`'s method solves), then the full step to that
  minimiser if it lowers F, else an exact line search on F towards it. It stops when the minimiser violates exactly the rows V it was
  built with: then F = q_V to first order there, so the KKT conditions of F hold (the optimum);
  or when the step is rounding (1e-13), a soft row through the minimiser.
  F decreases on every step and the pieces are finitely many (the finite Newton method).
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from c3bf_mj.sums import dot

#: returned by :func:`hard_optimum` when the rows cannot all be met
INFEASIBLE = "infeasible"


def box_constraints(box) -> list[tuple[float, float, float]]:
    """The box ((lo0, hi0), (lo1, hi1)) as four constraints (lower bounds, then upper)."""
    (lo0, hi0), (lo1, hi1) = box
    return [(1.0, 0.0, -lo0), (0.0, 1.0, -lo1), (-1.0, 0.0, hi0), (0.0, -1.0, hi1)]


def hard_optimum(r0: float, r1: float, lg, b, box):
    """The optimum ``(u0, u1)`` of ``min |u - r|^2, a u + b >= 0 (rows lg (k, 2), b (k,)), box``,
    :data:`INFEASIBLE`, or None (undecided: PIQP decides then).

    A dual active-set method: from u = r, add the most violated constraint to the (at most two)
    active ones, move to the optimum of the QP with only those constraints (enumerating their
    subsets of at most two, with the expressions of :func:`c3bf_mj.qp_polish.polish`, so both give
    the same numbers), and repeat until every constraint holds to 1e-9 (1 + max |b|) (the polish's
    tolerance); ties for the most violated go to the first, the box after the rows. Each restricted
    QP relaxes the full one, so a point optimal for it and feasible for all is the optimum, and a
    restricted QP with no feasible point proves the full one has none. The loop is compiled
    (``qp2_kernel.active_set``).
    """
    (lo0, hi0), (lo1, hi1) = box
    L = np.ascontiguousarray(lg, dtype=float).reshape(-1, 2)
    B = np.ascontiguousarray(b, dtype=float).reshape(-1)
    floor = -1e-9 * (1.0 + max(float(np.abs(B).max(initial=0.0)), abs(lo0), abs(lo1), abs(hi0), abs(hi1)))
    out = _dual_active_set(r0, r1, L, B, _box_rows(lo0, hi0, lo1, hi1), floor)
    if out is None or out is INFEASIBLE:
        return out
    return min(max(out[0], lo0), hi0), min(max(out[1], lo1), hi1)


@functools.lru_cache(maxsize=64)
def _box_rows(lo0: float, hi0: float, lo1: float, hi1: float) -> np.ndarray:
    """:func:`box_constraints` as a (4, 3) array, made once per box (a filter's box is fixed; the
    kernel only reads it, and a read-only array would be a second compiled signature)."""
    return np.array(box_constraints(((lo0, hi0), (lo1, hi1))), dtype=float)


def _dual_active_set(r0: float, r1: float, L: np.ndarray, B: np.ndarray, E: np.ndarray, floor: float):
    """(u0, u1) of ``min |u - r|^2`` over the rows ``L u + B >= 0`` (L (k, 2), B (k,)) and then the
    few constraints E (e, 3) (the box), by the compiled loop of :func:`hard_optimum`; INFEASIBLE when
    a restricted QP has no feasible point and :func:`infeasible` proves it, None when undecided."""
    from c3bf_mj.qp2_kernel import active_set  # Numba loads with the first active tick

    status, u0, u1, n, *S = active_set(float(r0), float(r1), L, B, E, float(floor))
    if status == 0:
        return u0, u1
    if status == 1:
        k = B.size
        cons = [(float(L[j, 0]), float(L[j, 1]), float(B[j])) if j < k else tuple(E[j - k].tolist()) for j in S[:n]]
        return INFEASIBLE if infeasible(cons, floor) else None
    return None


def infeasible(cons: list, floor: float) -> bool:
    """Whether a Farkas certificate shows that the (at most three) ``cons`` have no common point:
    ``lambda >= 0`` with ``sum lambda_i a_i = 0`` and ``sum lambda_i b_i < 0`` by more than
    the tolerance (two opposite parallel rows, or three whose normals surround the origin)."""
    for sub in itertools.combinations(cons, 2):
        (a, c, b), (d, e, f) = sub
        na, nd = math.hypot(a, c), math.hypot(d, e)
        if na == 0.0 or nd == 0.0:
            if (na == 0.0 and b < floor) or (nd == 0.0 and f < floor):
                return True
            continue
        if abs(a * e - c * d) <= 1e-12 * na * nd and a * d + c * e < 0.0:  # opposite normals
            if b / na + f / nd < 4.0 * floor:
                return True
    if len(cons) == 3:
        (a1, c1, b1), (a2, c2, b2), (a3, c3, b3) = cons
        lam = (a2 * c3 - c2 * a3, a3 * c1 - c3 * a1, a1 * c2 - c1 * a2)  # sum lam_i a_i = 0
        if min(lam) < 0.0:
            lam = tuple(-v for v in lam)
        if min(lam) > 0.0:
            scale = max(lam[0] * math.hypot(a1, c1), lam[1] * math.hypot(a2, c2), lam[2] * math.hypot(a3, c3))
            return lam[0] * b1 + lam[1] * b2 + lam[2] * b3 < 4.0 * floor * scale
    return False


def soft_optimum(r0: float, r1: float, soft, hard, w: float, start, floor: float):
    """(u0, u1) minimising ``|u - r|^2 + w sum_soft max(0, -(a u + b))^2`` over the ``hard``
    constraints and the box, from ``start`` (a point that meets them); None when it does not settle
    (PIQP decides then). ``soft``: (a (k,), c (k,), b (k,)) arrays; ``hard``: (a, c, b, box), box
    ((lo0, hi0), (lo1, hi1)). The slacks
    are ``max(0, -(a u + b))`` of the soft rows."""
    S0, S1, SB = soft
    u0, u1 = start
    V = S0 * u0 + S1 * u1 + SB < 0.0
    for _ in range(3 * SB.size + 20):
        v = _piece_minimum(r0, r1, S0[V], S1[V], SB[V], hard, w, floor)
        if v is None:
            return None
        v0, v1 = v
        V_v = S0 * v0 + S1 * v1 + SB < 0.0
        if np.array_equal(V_v, V) or abs(v0 - u0) + abs(v1 - u1) <= 1e-13 * (1.0 + abs(u0) + abs(u1)):
            return v0, v1  # optimal; or no step left but rounding (a soft row through a vertex)
        if _value(r0, r1, S0, S1, SB, w, v0, v1) < _value(r0, r1, S0, S1, SB, w, u0, u1):
            u0, u1, V = v0, v1, V_v  # the full step decreases F (the iterates stay the finitely many v)
            continue
        t = _line_search(r0, r1, soft, w, u0, u1, v0 - u0, v1 - u1)
        u0, u1 = u0 + t * (v0 - u0), u1 + t * (v1 - u1)
        V = S0 * u0 + S1 * u1 + SB < 0.0
    return None


def _value(r0, r1, S0, S1, SB, w, u0, u1) -> float:
    """F(u) = |u - r|^2 / 2 + w/2 sum min(0, a u + b)^2."""
    res = np.minimum(S0 * u0 + S1 * u1 + SB, 0.0)
    return 0.5 * ((u0 - r0) ** 2 + (u1 - r1) ** 2) + 0.5 * w * dot(res, res)


def _piece_minimum(r0, r1, a, c, b, hard, w, floor):
    """The minimiser of ``|v - r|^2 / 2 + w/2 sum (a v + b)^2`` (rows a, c, b (j,)) over ``hard``, or None."""
    q00 = 1.0 + w * dot(a, a)
    q01 = w * dot(a, c)
    q11 = 1.0 + w * dot(c, c)
    p0 = r0 - w * dot(b, a)
    p1 = r1 - w * dot(b, c)
    # Q = L L^T with L = [[l00, 0], [l10, l11]]; y = L^T v, the unconstrained minimiser y* = L^{-1} p
    l00 = math.sqrt(q00)
    l10 = q01 / l00
    l11 = math.sqrt(q11 - l10 * l10)
    y0 = p0 / l00
    y1 = (p1 - l10 * y0) / l11
    # a v = a L^{-T} y = (L^{-1} a) y, scaled to a unit normal (the residual a distance in y:
    # L^{-1} shrinks, so the tolerance is at least as tight as in v for |a| <= 1)
    H0, H1, HB, box = hard
    extra = []
    for a, c, b in box_constraints(box):  # the box transformed in floats, as the rows below
        e0 = a / l00
        e1 = (c - l10 * e0) / l11
        n = math.hypot(e0, e1)
        extra.append((e0 / n, e1 / n, b / n))
    t0 = H0 / l00
    t1 = (H1 - l10 * t0) / l11
    n = np.hypot(t0, t1)
    zero = n == 0.0
    if zero.any():
        if (HB[zero] < floor).any():
            return None
        t0, t1, HB, n = t0[~zero], t1[~zero], HB[~zero], n[~zero]
    y = _dual_active_set(y0, y1, np.column_stack((t0 / n, t1 / n)), HB / n, np.array(extra), floor)
    if y is None or y is INFEASIBLE:
        return None
    v1 = y[1] / l11
    return (y[0] - l10 * v1) / l00, v1


def _line_search(r0, r1, soft, w, u0, u1, d0, d1) -> float:
    """The t in [0, 1] minimising F(u + t d) exactly: F' is piecewise linear in t, with a kink
    where a soft row's residual ``rho + t sigma`` changes sign."""
    S0, S1, SB = soft
    rho = S0 * u0 + S1 * u1 + SB
    sigma = S0 * d0 + S1 * d1
    on = (rho < 0.0) | ((rho == 0.0) & (sigma < 0.0))  # violated just after t = 0
    # F'(t) = alpha + beta t on a piece
    alpha = (u0 - r0) * d0 + (u1 - r1) * d1 + w * dot(rho[on], sigma[on])
    beta = d0 * d0 + d1 * d1 + w * dot(sigma[on], sigma[on])
    leave = on & (sigma > 0.0)
    enter = ~on & (sigma < 0.0)
    kink = leave | enter
    tk = -rho[kink] / sigma[kink]
    inside = tk < 1.0
    tk = tk[inside]
    sign = np.where(leave[kink], -1.0, 1.0)[inside]
    order = np.argsort(tk, kind="stable")
    tk, sign = tk[order], sign[order]
    rs = (rho[kink] * sigma[kink])[inside][order] * sign * w
    ss = (sigma[kink] ** 2)[inside][order] * sign * w
    # alpha, beta before kink j: alpha + sum of rs[:j]
    al = alpha + np.concatenate([[0.0], np.cumsum(rs)])
    be = beta + np.concatenate([[0.0], np.cumsum(ss)])
    lo = np.concatenate([[0.0], tk])
    hi = np.concatenate([tk, [1.0]])
    reach = al + be * hi >= 0.0  # F' reaches 0 on this piece
    if not reach.any():
        return 1.0
    j = int(reach.argmax())
    return float(min(max(lo[j], -al[j] / be[j]), hi[j])) if be[j] > 0.0 else float(lo[j])
