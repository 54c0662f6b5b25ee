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

import numpy as np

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
    restricted QP with no feasible point proves the full one has none. Compiled, with the Farkas
    check (``qp2_kernel.hard_optimum``).
    """
    from c3bf_mj import qp2_kernel  # Numba loads with the first active tick

    (lo0, hi0), (lo1, hi1) = box
    L = np.ascontiguousarray(lg, dtype=float).reshape(-1, 2)
    B = np.ascontiguousarray(b, dtype=float).reshape(-1)
    status, u0, u1 = qp2_kernel.hard_optimum(float(r0), float(r1), L, B, box_rows(lo0, hi0, lo1, hi1))
    if status == 0:
        return u0, u1
    return INFEASIBLE if status == 1 else None


@functools.lru_cache(maxsize=64)
def box_rows(lo0: float, hi0: float, lo1: float, hi1: float) -> np.ndarray:
    """:func:`box_constraints` as a (4, 3) array, made once per box (a filter's box is fixed; the
    kernel only reads it, and a read-only array would be a second compiled signature)."""
    return np.array(box_constraints(((lo0, hi0), (lo1, hi1))), dtype=float)


def soft_optimum(r0: float, r1: float, soft, hard, w: float, start, floor: float):
    """(u0, u1) minimising ``|u - r|^2 + w sum_soft max(0, -(a u + b))^2`` over the ``hard``
    constraints and the box, from ``start`` (a point that meets them); None when it does not settle
    (PIQP decides then). ``soft``: (a (k,), c (k,), b (k,)) arrays; ``hard``: (a, c, b, box), box
    ((lo0, hi0), (lo1, hi1)). The slacks are ``max(0, -(a u + b))`` of the soft rows. Compiled
    (``qp2_kernel.soft_optimum``)."""
    from c3bf_mj import qp2_kernel

    f = lambda a: np.ascontiguousarray(a, dtype=float).reshape(-1)  # noqa: E731
    (lo0, hi0), (lo1, hi1) = hard[3]
    ok, u0, u1 = qp2_kernel.soft_optimum(float(r0), float(r1), *map(f, soft), *map(f, hard[:3]),
                                         box_rows(lo0, hi0, lo1, hi1), float(w), float(start[0]),
                                         float(start[1]), float(floor), 2.0)
    return (u0, u1) if ok else None
