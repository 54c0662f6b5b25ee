"""The polish of an interior-point answer: the exact optimum on the active set it reports.

For ``min |u - r|^2`` s.t. ``a_j u + b_j >= 0`` (barrier rows and box bounds), an active set
{j} gives ``u = r + A^T mu`` with ``(A A^T) mu = -(A r + b)``; with m independent constraints
that is the vertex ``A u = -b``. It is the optimum when ``mu >= 0`` and every constraint holds
(the KKT conditions). PIQP's candidates (positive duals and tight constraints, 1e-7) can be a
superset of the active set: nearly tight inactive constraints carry small duals, and a
degenerate vertex has more than m tight ones. So PIQP's own set is tried first, then every
subset of at most m candidates; the KKT point is unique, so the first that passes is it.
"""

from __future__ import annotations

import itertools

import numpy as np

#: a constraint whose dual or residual is within this of 0 is a candidate for the active set
CANDIDATE_TOL = 1e-7
#: at most this many candidates are enumerated (else PIQP's answer is kept)
MAX_CANDIDATES = 8


def polish(u_ref, x, cons, duals, lo, hi) -> np.ndarray:
    """The KKT point of ``min |u - u_ref|^2`` s.t. ``cons`` found on the candidates of an
    approximate solution x, clipped to [lo, hi]; x (clipped) when none passes.

    u_ref, x, lo, hi: (m,) sequences of floats; cons: (a, b) pairs, a an m-tuple and b a float
    (``a u + b >= 0``), box bounds included; duals: one float per constraint. Two inputs in
    plain floats (Cramer's rule for a vertex), more through numpy.
    """
    m = len(u_ref)
    r = [float(v) for v in u_ref]
    lo, hi = [float(v) for v in lo], [float(v) for v in hi]
    xc = [min(max(float(v), a), b) for v, a, b in zip(x, lo, hi)]
    cand = [j for j, ((a, b), z) in enumerate(zip(cons, duals))
            if z > CANDIDATE_TOL or abs(_dot(a, xc) + b) < CANDIDATE_TOL]
    if not cand or len(cand) > MAX_CANDIDATES:
        return np.array(xc)
    floor = -1e-9 * (1.0 + max(abs(b) for _, b in cons))
    subsets = [tuple(cand)] if len(cand) <= m else []
    subsets += [act for size in range(1, min(m, len(cand)) + 1) for act in itertools.combinations(cand, size)]
    for act in subsets:
        u = _kkt_point(r, [cons[j] for j in act], m)
        if u is not None and all(_dot(a, u) + b >= floor for a, b in cons):
            return np.array([min(max(v, a), b) for v, a, b in zip(u, lo, hi)])
    return np.array(xc)


def _dot(a, u) -> float:
    if len(a) == 2:
        return a[0] * u[0] + a[1] * u[1]
    return sum(p * q for p, q in zip(a, u))


def _kkt_point(r: list, act: list, m: int) -> list | None:
    """u with every constraint of ``act`` tight and multipliers >= -1e-9, or None (singular)."""
    if len(act) == 1:
        (a, b), = act
        aa = _dot(a, a)
        if aa < 1e-24:
            return None
        mu = -(_dot(a, r) + b) / aa
        if mu < -1e-9:
            return None
        return [ri + mu * ai for ri, ai in zip(r, a)]
    if m == 2 and len(act) == 2:
        ((a, c), b), ((d, e), f) = act
        det = a * e - c * d
        if abs(det) < 1e-12 * (1.0 + max(abs(a), abs(c), abs(d), abs(e))) ** 2:
            return None
        u0, u1 = (-b * e + f * c) / det, (-f * a + b * d) / det  # both rows tight
        g0, g1 = u0 - r[0], u1 - r[1]  # = A^T mu
        if (g0 * e - g1 * d) / det < -1e-9 or (a * g1 - c * g0) / det < -1e-9:
            return None
        return [u0, u1]
    A = np.array([a for a, _ in act], dtype=float)
    ba = np.array([b for _, b in act], dtype=float)
    M = A @ A.T
    if abs(np.linalg.det(M)) < 1e-12 * (1.0 + np.abs(M).max()) ** len(act):
        return None
    mu = np.linalg.solve(M, -(A @ np.asarray(r) + ba))
    if mu.min() < -1e-9:
        return None
    return (np.asarray(r) + A.T @ mu).tolist()
