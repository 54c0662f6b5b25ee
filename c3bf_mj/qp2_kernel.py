"""``qp2``'s exact solvers compiled with Numba: the same operations in the same order, the same
floats.

- :func:`active_set`: the dual active-set loop of ``qp2.hard_optimum``. With many rows (30
  obstacles: 64) its residual passes and the enumeration of the restricted QPs were most of an
  active tick, in Python. The constraints are the barrier rows (the arrays the filter has) followed
  by the box; ties for the most violated go to the first, as ``list.index`` did.
- :func:`soft_optimum`: ``qp2.soft_optimum``, the exact slack stage (Newton on the pieces of F).
- :func:`hard_optimum`: ``qp2.hard_optimum`` whole, with the Farkas check (:func:`infeasible`).
- :func:`relaxed`: ``SafetyFilter``'s active tick for exact2 and the slack policy: the hard QP,
  the slack stages level by level, the hard QP on the relaxed rows, the largest slack.

CPython's arithmetic where it differs from Numba's: :func:`hypot` is ``math.hypot`` (CPython's own
algorithm, not the C library's ``hypot``, which Numba and numpy call), and ``x ** 2`` on a Python
float is the C library's ``pow(x, 2.0)``, which LLVM would turn into ``x * x`` if it saw the 2.0: the
exponent comes in as an argument (``two``). ``tests/test_qp2.py`` checks the compiled functions
against this source run uncompiled (``NUMBA_DISABLE_JIT``), bit for bit, and :func:`hypot` against
``math.hypot``.
"""

from __future__ import annotations

import math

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


_T27 = 134217729.0  # 2 ** 27 + 1, Veltkamp's splitting constant
_DBL_MIN = 2.2250738585072014e-308


@_compile
def _split_square(csum, x):
    """CPython's ``vector_norm`` step: x = hi + lo (Veltkamp), csum plus hi^2 and 2 hi lo each with
    its rounding error kept: (csum, error of hi^2, error of 2 hi lo, lo^2)."""
    t = x * _T27
    hi = t - (t - x)
    lo = x - hi
    q = hi * hi
    old = csum
    csum += q
    e1 = (old - csum) + q
    q = 2.0 * hi * lo
    old = csum
    csum += q
    e2 = (old - csum) + q
    return csum, e1, e2, lo * lo


@_compile
def hypot(x, y):
    """``math.hypot(x, y)`` as CPython (3.10 to 3.13) computes it: the scaled squares summed with
    their rounding errors, one square root, one differential correction."""
    a, b = abs(x), abs(y)
    if math.isinf(a) or math.isinf(b):
        return math.inf
    if math.isnan(a) or math.isnan(b):
        return math.nan
    big = b if b > a else a
    if big == 0.0:
        return 0.0
    e = math.frexp(big)[1]
    if e < -1023:  # subnormal: ldexp(1.0, -e) would overflow
        return _DBL_MIN * hypot(a / _DBL_MIN, b / _DBL_MIN)
    scale = math.ldexp(1.0, -e)
    csum, f1, f2, f3 = _split_square(1.0, a * scale)
    csum, e1, e2, e3 = _split_square(csum, b * scale)
    f1, f2, f3 = f1 + e1, f2 + e2, f3 + e3
    h = math.sqrt(csum - 1.0 + (f1 + f2 + f3))
    t = h * _T27
    hi = t - (t - h)
    lo = h - hi
    q = -hi * hi
    old = csum
    csum += q
    f1 += (old - csum) + q
    q = -2.0 * hi * lo
    old = csum
    csum += q
    f2 += (old - csum) + q
    q = -lo * lo
    old = csum
    csum += q
    f3 += (old - csum) + q
    q = csum - 1.0 + (f1 + f2 + f3)
    return (h + q / (2.0 * h)) / scale


@_compile
def infeasible(C, n, floor):
    """``qp2.infeasible`` on the constraints C[:n] (n <= 3, rows (a, c, b))."""
    for i in range(n):
        for j in range(i + 1, n):
            a, c, b = C[i, 0], C[i, 1], C[i, 2]
            d, e, f = C[j, 0], C[j, 1], C[j, 2]
            na, nd = hypot(a, c), hypot(d, e)
            if na == 0.0 or nd == 0.0:
                if (na == 0.0 and b < floor) or (nd == 0.0 and f < floor):
                    return True
                continue
            if abs(a * e - c * d) <= 1e-12 * na * nd and a * d + c * e < 0.0:
                if b / na + f / nd < 4.0 * floor:
                    return True
    if n == 3:
        a1, c1, b1 = C[0, 0], C[0, 1], C[0, 2]
        a2, c2, b2 = C[1, 0], C[1, 1], C[1, 2]
        a3, c3, b3 = C[2, 0], C[2, 1], C[2, 2]
        l0, l1, l2 = a2 * c3 - c2 * a3, a3 * c1 - c3 * a1, a1 * c2 - c1 * a2
        if _pymin(_pymin(l0, l1), l2) < 0.0:
            l0, l1, l2 = -l0, -l1, -l2
        if _pymin(_pymin(l0, l1), l2) > 0.0:
            scale = _pymax(_pymax(l0 * hypot(a1, c1), l1 * hypot(a2, c2)), l2 * hypot(a3, c3))
            return l0 * b1 + l1 * b2 + l2 * b3 < 4.0 * floor * scale
    return False


@_compile
def _pymin(a, b):
    """Python's ``min(a, b)``: a unless b < a."""
    return b if b < a else a


@_compile
def _pymax(a, b):
    """Python's ``max(a, b)``: a unless b > a."""
    return b if b > a else a


@_compile
def _bounds(E):
    """(lo0, hi0, lo1, hi1) of the box rows E (4, 3) (``qp2.box_rows``)."""
    return -E[0, 2], E[2, 2], -E[1, 2], E[3, 2]


@_compile
def _floor(B, lo0, hi0, lo1, hi1):
    """The hold tolerance ``-1e-9 (1 + max(|B|, |lo0|, |lo1|, |hi0|, |hi1|))`` (B (k,))."""
    big = 0.0
    for b in B:
        big = _pymax(big, abs(b))
    big = _pymax(_pymax(_pymax(_pymax(big, abs(lo0)), abs(lo1)), abs(hi0)), abs(hi1))
    return -1e-9 * (1.0 + big)


@_compile
def _hard(r0, r1, L, off, E, floor):
    """``qp2._dual_active_set``: (0, u0, u1) the optimum, (1, r0, r1) infeasible (certified),
    (2, r0, r1) undecided."""
    status, u0, u1, n, s0, s1, s2 = active_set(r0, r1, L, off, E, floor)
    if status == 0:
        return 0, u0, u1
    if status == 1:
        C = np.empty((3, 3))
        for t, j in enumerate((s0, s1, s2)):
            if t < n:
                a, c, b = _cons(L, off, E, j)
                C[t, 0], C[t, 1], C[t, 2] = a, c, b
        if infeasible(C, n, floor):
            return 1, r0, r1
    return 2, r0, r1


@_compile
def hard_optimum(r0, r1, L, off, E):
    """``qp2.hard_optimum`` with the box as E (``qp2.box_rows``): (0, u0, u1) the optimum clipped
    to the box, (1, ...) infeasible, (2, ...) undecided."""
    lo0, hi0, lo1, hi1 = _bounds(E)
    status, u0, u1 = _hard(r0, r1, L, off, E, _floor(off, lo0, hi0, lo1, hi1))
    if status == 0:
        return 0, _pymin(_pymax(u0, lo0), hi0), _pymin(_pymax(u1, lo1), hi1)
    return status, u0, u1


@_compile
def _value(r0, r1, S0, S1, SB, w, u0, u1, two):
    """``qp2``'s F(u) = |u - r|^2 / 2 + w/2 sum min(0, a u + b)^2 (``two``: 2.0, see the module)."""
    total = 0.0
    for j in range(SB.size):
        v = S0[j] * u0 + S1[j] * u1 + SB[j]
        v = v if v < 0.0 else 0.0
        total += v * v
    return 0.5 * (math.pow(u0 - r0, two) + math.pow(u1 - r1, two)) + 0.5 * w * total


@_compile
def _piece_minimum(r0, r1, S0, S1, SB, V, H0, H1, HB, E, w, floor):
    """The minimiser of ``|v - r|^2 / 2 + w/2 sum_V (a v + b)^2`` over the hard rows and the box E,
    by the Cholesky change of variables of ``qp2``: (True, v0, v1), or (False, ...) when none."""
    q00 = q01 = q11 = ba = bc = 0.0
    for j in range(SB.size):
        if V[j]:
            q00 += S0[j] * S0[j]
            q01 += S0[j] * S1[j]
            q11 += S1[j] * S1[j]
            ba += SB[j] * S0[j]
            bc += SB[j] * S1[j]
    q00 = 1.0 + w * q00
    q01 = w * q01
    q11 = 1.0 + w * q11
    p0 = r0 - w * ba
    p1 = r1 - w * bc
    l00 = math.sqrt(q00)
    l10 = q01 / l00
    l11 = math.sqrt(q11 - l10 * l10)
    y0 = p0 / l00
    y1 = (p1 - l10 * y0) / l11
    X = np.empty((4, 3))  # the box in y, unit normals
    for i in range(4):
        e0 = E[i, 0] / l00
        e1 = (E[i, 1] - l10 * e0) / l11
        n = hypot(e0, e1)
        X[i, 0], X[i, 1], X[i, 2] = e0 / n, e1 / n, E[i, 2] / n
    L = np.empty((HB.size, 2))
    off = np.empty(HB.size)
    k = 0
    for j in range(HB.size):
        t0 = H0[j] / l00
        t1 = (H1[j] - l10 * t0) / l11
        n = np.hypot(t0, t1)  # the C library's, as numpy's
        if n == 0.0:
            if HB[j] < floor:
                return False, r0, r1
            continue
        L[k, 0], L[k, 1], off[k] = t0 / n, t1 / n, HB[j] / n
        k += 1
    status, z0, z1, _, _, _, _ = active_set(y0, y1, L[:k], off[:k], X, floor)
    if status != 0:
        return False, r0, r1
    v1 = z1 / l11
    return True, (z0 - l10 * v1) / l00, v1


@_compile
def _violated(S0, S1, SB, u0, u1, V):
    """V (k,) bool: the soft rows violated at u."""
    for j in range(SB.size):
        V[j] = S0[j] * u0 + S1[j] * u1 + SB[j] < 0.0


@_compile
def _line_search(r0, r1, S0, S1, SB, w, u0, u1, d0, d1):
    """``qp2._line_search``: the t in [0, 1] minimising F(u + t d) exactly."""
    k = SB.size
    alpha_dot = beta_dot = 0.0
    tk = np.empty(k)
    rs = np.empty(k)
    ss = np.empty(k)
    sign = np.empty(k)
    nk = 0
    for j in range(k):
        rho = S0[j] * u0 + S1[j] * u1 + SB[j]
        sigma = S0[j] * d0 + S1[j] * d1
        on = rho < 0.0 or (rho == 0.0 and sigma < 0.0)
        if on:
            alpha_dot += rho * sigma
            beta_dot += sigma * sigma
        leave = on and sigma > 0.0
        if leave or (not on and sigma < 0.0):
            t = -rho / sigma
            if t < 1.0:
                tk[nk], rs[nk], ss[nk], sign[nk] = t, rho * sigma, sigma * sigma, -1.0 if leave else 1.0
                nk += 1
    alpha = (u0 - r0) * d0 + (u1 - r1) * d1 + w * alpha_dot
    beta = d0 * d0 + d1 * d1 + w * beta_dot
    order = np.arange(nk)  # a stable sort of the kinks by t
    for i in range(1, nk):
        j = i
        while j > 0 and tk[order[j]] < tk[order[j - 1]]:
            order[j], order[j - 1] = order[j - 1], order[j]
            j -= 1
    al, be, lo, cr, cs = alpha + 0.0, beta + 0.0, 0.0, 0.0, 0.0
    for p in range(nk + 1):
        hi = tk[order[p]] if p < nk else 1.0
        if al + be * hi >= 0.0:  # F' reaches 0 on this piece
            return _pymin(_pymax(lo, -al / be), hi) if be > 0.0 else lo
        if p < nk:  # past kink p: alpha and beta plus the running sums (numpy's cumsum)
            q = order[p]
            r, c = rs[q] * sign[q] * w, ss[q] * sign[q] * w
            cr, cs = (r, c) if p == 0 else (cr + r, cs + c)
            al, be, lo = alpha + cr, beta + cs, hi
    return 1.0


@_compile
def soft_optimum(r0, r1, S0, S1, SB, H0, H1, HB, E, w, u0, u1, floor, two):
    """``qp2.soft_optimum`` from the start (u0, u1): (True, v0, v1), or (False, ...) when it does not
    settle. Soft rows S0, S1, SB (k,); hard rows H0, H1, HB (j,); the box E (4, 3)."""
    k = SB.size
    V = np.empty(k, dtype=np.bool_)
    W = np.empty(k, dtype=np.bool_)
    _violated(S0, S1, SB, u0, u1, V)
    for _ in range(3 * k + 20):
        ok, v0, v1 = _piece_minimum(r0, r1, S0, S1, SB, V, H0, H1, HB, E, w, floor)
        if not ok:
            return False, u0, u1
        _violated(S0, S1, SB, v0, v1, W)
        same = True
        for j in range(k):
            same = same and V[j] == W[j]
        if same or abs(v0 - u0) + abs(v1 - u1) <= 1e-13 * (1.0 + abs(u0) + abs(u1)):
            return True, v0, v1
        if _value(r0, r1, S0, S1, SB, w, v0, v1, two) < _value(r0, r1, S0, S1, SB, w, u0, u1, two):
            u0, u1 = v0, v1
            V[:] = W
            continue
        t = _line_search(r0, r1, S0, S1, SB, w, u0, u1, v0 - u0, v1 - u1)
        u0, u1 = u0 + t * (v0 - u0), u1 + t * (v1 - u1)
        _violated(S0, S1, SB, u0, u1, V)
    return False, u0, u1


#: :func:`relaxed`'s outcomes: the hard QP's optimum, the slack stages' answer, or PIQP decides
SOLVED, SLACK, UNDECIDED = 0, 1, 2


@_compile
def _npclip(x, lo, hi):
    """numpy's ``clip(x, lo, hi)`` for a float (the bound where they are equal, as numpy gives it)."""
    x = x if x > lo else lo
    return x if x < hi else hi


@_compile
def relaxed(r0, r1, lg, lf, gamma, h, off, level, E, w, two):
    """``SafetyFilter._solve_active`` for exact2 and the slack policy, rows lg (k, 2), lf, gamma, h,
    off = lf + gamma h (k,), level (k,) int8, the box E (4, 3): (SOLVED, u0, u1, 0.0) the hard QP's
    optimum; (SLACK, u0, u1, slack)
    the hard QP on the rows relaxed level by level from the highest (``SafetyFilter._relax``), or
    the last slack stage's point where that QP has none; UNDECIDED where an exact method does not
    settle (PIQP decides then, in Python)."""
    k = off.size
    lo0, hi0, lo1, hi1 = _bounds(E)
    status, u0, u1 = hard_optimum(r0, r1, lg, off, E)
    if status == 0:
        return SOLVED, u0, u1, 0.0
    if status == 2:
        return UNDECIDED, r0, r1, 0.0
    shift = np.zeros(k)
    held = np.zeros(k, dtype=np.bool_)
    top, bottom = int(level.max()), int(level.min())
    p0, p1 = _pymin(_pymax(r0, lo0), hi0), _pymin(_pymax(r1, lo1), hi1)  # SafetyFilter.clip
    idx = np.empty(k, dtype=np.int64)
    L = np.empty((k, 2))
    B = np.empty(k)
    soft = np.empty(k, dtype=np.bool_)
    for lv in range(top, bottom - 1, -1):
        n = 0
        for j in range(k):
            if level[j] == lv or held[j]:
                idx[n], soft[n] = j, level[j] == lv
                L[n, 0], L[n, 1] = lg[j, 0], lg[j, 1]
                B[n] = (lf[j] + shift[j]) + gamma[j] * h[j]  # Rows.offset of the shifted rows
                n += 1
        if not soft[:n].any():  # no row at this level
            continue
        if lv != bottom:
            status, u0, u1 = hard_optimum(r0, r1, L[:n], B[:n], E)
            if status == 2:
                return UNDECIDED, r0, r1, 0.0
            if status == 0:  # these rows hold together with the levels above: no relaxation
                for t in range(n):
                    held[idx[t]] = True
                p0, p1 = u0, u1
                continue
        ok, p0, p1 = _soft_stage(r0, r1, L[:n], B[:n], soft[:n], E, w, p0, p1, two, shift, idx, lv != bottom)
        if not ok:
            return UNDECIDED, r0, r1, 0.0
        for t in range(n):
            held[idx[t]] = True
    soft_u0, soft_u1 = _npclip(p0, lo0, hi0), _npclip(p1, lo1, hi1)
    for j in range(k):  # the relaxed rows' offsets: Rows(h, lf + shift + 1e-9, ...).offset
        B[j] = ((lf[j] + shift[j]) + 1e-9) + gamma[j] * h[j]
    status, u0, u1 = hard_optimum(r0, r1, lg, B[:k], E)
    if status == 2:
        return UNDECIDED, r0, r1, 0.0
    if status == 1:
        u0, u1 = soft_u0, soft_u1
    worst = math.inf
    for j in range(k):
        worst = min(worst, (lg[j, 0] * u0 + lg[j, 1] * u1) + off[j])
    worst = -worst
    return SLACK, u0, u1, worst if worst > 0.0 else 0.0


@_compile
def _soft_stage(r0, r1, L, B, soft, E, w, p0, p1, two, shift, idx, margin):
    """``SafetyFilter._soft_stage`` on the rows L (n, 2), B (n,) with ``soft`` (n,) relaxed, from
    (p0, p1): adds each soft row's slack (plus 1e-7 where ``margin``: the next stage holds it hard)
    to ``shift`` at ``idx``; (ok, u0, u1)."""
    n = B.size
    ns = int(soft.sum())
    S0, S1, SB = np.empty(ns), np.empty(ns), np.empty(ns)
    H0, H1, HB = np.empty(n - ns), np.empty(n - ns), np.empty(n - ns)
    a = b = 0
    for t in range(n):
        if soft[t]:
            S0[a], S1[a], SB[a] = L[t, 0], L[t, 1], B[t]
            a += 1
        else:
            H0[b], H1[b], HB[b] = L[t, 0], L[t, 1], B[t]
            b += 1
    floor = _floor(HB, *_bounds(E))
    ok, u0, u1 = soft_optimum(r0, r1, S0, S1, SB, H0, H1, HB, E, w, p0, p1, floor, two)
    if not ok:
        return False, p0, p1
    for t in range(n):
        if soft[t]:
            s = -(L[t, 0] * u0 + L[t, 1] * u1 + B[t])
            s = s if s > 0.0 else 0.0  # numpy's maximum(0.0, s) for these values
            if margin and s > 0.0:
                s += 1e-7
            shift[idx[t]] += s
    return True, u0, u1

def warm() -> None:
    """Compile (or load from the cache) the kernels: a small QP through each entry point, as
    ``qp2`` and ``SafetyFilter`` call them."""
    from c3bf_mj import qp2

    box = ((-1.0, 1.0), (-1.0, 1.0))
    E = qp2.box_rows(-1.0, 1.0, -1.0, 1.0)
    active_set(1.0, 1.0, np.array([[-1.0, 0.0]]), np.array([0.5]), E, -1e-9)
    qp2.hard_optimum(1.0, 1.0, [(-1.0, 0.0)], [0.5], box)
    qp2.soft_optimum(1.0, 1.0, (np.array([-1.0]), np.array([0.0]), np.array([-2.0])),
                     (np.zeros(0), np.zeros(0), np.zeros(0), box), 1e6, (0.0, 0.0), -1e-9)
    lg = np.array([[-1.0, 0.0], [1.0, 0.0]])
    lf = np.array([0.5, -2.0])
    level = np.zeros(2, dtype=np.int8)
    level.setflags(write=False)  # as SafetyFilter passes it
    relaxed(1.0, 1.0, lg, lf, np.zeros(2), np.zeros(2), lf.copy(), level, E, 1e6, 2.0)
