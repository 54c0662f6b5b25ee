"""The exact 2-input slack stage (``qp2.soft_optimum``) and the one polish (``qp_polish.polish``).

The slack QP ``min |u - r|^2 / 2 + w/2 |s|^2, a_i u + b_i + s_i >= 0 (soft), hard rows, box`` is
checked against a brute-force KKT enumeration (every set of violated soft rows and of at most two
tight hard constraints) to 1e-9, and against PIQP: never a worse objective, the same u to 1e-9
where PIQP itself is accurate, and through the whole filter the same status on infeasible
problems (one or several relaxation levels, degenerate rows).
"""

from __future__ import annotations

import itertools

import numpy as np
import piqp
import pytest

from c3bf_mj.barriers import Rows
from c3bf_mj.qp2 import INFEASIBLE, box_constraints, hard_optimum, soft_optimum
from c3bf_mj.qp_polish import MAX_CANDIDATES, polish
from c3bf_mj.safety_filter import SafetyFilter
from c3bf_mj.status import Status

W = 1e6


def _instance(rng):
    """(lo, hi, r, soft (lg, b), hard (lg, b)): hard rows that hold at a point of the box, soft
    rows that mostly conflict with each other and the box, some duplicated or tight."""
    lo = rng.uniform(-3.0, 1.0, 2)
    hi = lo + rng.uniform(0.2, 4.0, 2)
    u_feas = rng.uniform(lo, hi)
    kh = int(rng.integers(0, 4))
    H = rng.normal(size=(kh, 2))
    hb = -H @ u_feas + rng.exponential(0.3, kh) * (rng.random(kh) < 0.7)  # some tight at u_feas
    ks = int(rng.integers(1, 6))
    S = rng.normal(size=(ks, 2)) * 10.0 ** rng.uniform(-1.0, 1.0, (ks, 1))
    sb = -S @ rng.uniform(lo - 2.0, hi + 2.0) - rng.exponential(0.5, ks)
    if rng.random() < 0.3:  # a duplicated soft row and one through a corner of the box
        S, sb = np.vstack([S, S[:1], [[1.0, 1.0]]]), np.concatenate([sb, sb[:1], [-(hi[0] + hi[1])]])
    return lo, hi, rng.uniform(lo - 3.0, hi + 3.0), (S, sb), (H, hb)


def _objective(u, r, S, sb):
    return 0.5 * np.sum((u - r) ** 2) + 0.5 * W * np.sum(np.minimum(S @ u + sb, 0.0) ** 2)


def _brute_force(lo, hi, r, S, sb, H, hb):
    """The optimum by enumerating (violated soft rows V, tight hard constraints T, |T| <= 2)."""
    A = np.vstack([H, np.eye(2), -np.eye(2)])
    c = np.concatenate([hb, -lo, hi])
    best, best_f = None, np.inf
    for nv in range(S.shape[0] + 1):
        for V in itertools.combinations(range(S.shape[0]), nv):
            Q = np.eye(2) + W * S[list(V)].T @ S[list(V)]
            p = r - W * S[list(V)].T @ sb[list(V)]
            for nt in range(3):
                for T in itertools.combinations(range(A.shape[0]), nt):
                    At = A[list(T)]
                    if nt == 2:  # a vertex; Q u - p = At^T mu
                        if abs(np.linalg.det(At)) < 1e-9 * np.prod(np.linalg.norm(At, axis=1)):
                            continue
                        u = np.linalg.solve(At, -c[list(T)])
                    elif nt == 1:  # on the line a u + c = 0: u = u0 + s d, s minimising the quadratic
                        a = At[0]
                        u0, d = -c[T[0]] * a / (a @ a), np.array([-a[1], a[0]])
                        u = u0 + d * (d @ (p - Q @ u0)) / (d @ Q @ d)
                    else:
                        u = np.linalg.solve(Q, p)
                    if (A @ u + c).min() < -1e-9:
                        continue
                    if nt == 2:
                        mu = np.linalg.solve(At.T, Q @ u - p)
                    else:  # Q u - p = a mu along the line's normal (nothing at the unconstrained minimum)
                        mu = np.array([At[0] @ (Q @ u - p) / (At[0] @ At[0])]) if nt else np.zeros(0)
                    if mu.size and mu.min() < -1e-9 * (1.0 + np.abs(mu).max()):
                        continue
                    f = _objective(u, r, S, sb)
                    if f < best_f:
                        best, best_f = u, f
    return best


def _solve(lo, hi, r, S, sb, H, hb):
    box = list(zip(lo.tolist(), hi.tolist()))
    hard = (H[:, 0], H[:, 1], hb, box)
    start = hard_optimum(float(r[0]), float(r[1]), H.tolist(), hb.tolist(), box)
    assert start is not None and start is not INFEASIBLE
    floor = -1e-9 * (1.0 + max(np.abs(hb).max(initial=0.0), np.abs(lo).max(), np.abs(hi).max()))
    u = soft_optimum(float(r[0]), float(r[1]), (S[:, 0], S[:, 1], sb), hard, W, start, floor)
    assert u is not None
    return np.array(u)


def _piqp(lo, hi, r, S, sb, H, hb):
    ks, kh = S.shape[0], H.shape[0]
    P = np.eye(2 + ks)
    P[2:, 2:] *= W
    G = np.block([[S, np.eye(ks)], [H, np.zeros((kh, ks))]])
    solver = piqp.DenseSolver()
    solver.settings.verbose = False
    solver.setup(P=P, c=np.concatenate([-r, np.zeros(ks)]), G=G, h_l=-np.concatenate([sb, hb]),
                 h_u=np.full(ks + kh, np.inf), x_l=np.concatenate([lo, np.zeros(ks)]),
                 x_u=np.concatenate([hi, np.full(ks, np.inf)]))
    if solver.solve() != piqp.PIQP_SOLVED:  # its iteration cap: the exact stage has no such failure
        return None
    return np.clip(solver.result.x[:2], lo, hi)


def test_soft_optimum_equals_the_brute_force_kkt_point():
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(150):
        lo, hi, r, (S, sb), (H, hb) = _instance(rng)
        ref = _brute_force(lo, hi, r, S, sb, H, hb)
        got = _solve(lo, hi, r, S, sb, H, hb)
        err = float(np.max(np.abs(got - ref)))
        worst = max(worst, err)
        assert err <= 1e-9 * (1.0 + np.abs(ref).max()), (got, ref, lo, hi, r, S, sb, H, hb)
    print(f"\n[soft stage] worst |u - brute force| {worst:.1e}")


def test_soft_optimum_against_piqp():
    """The same u as PIQP to 1e-9 on most instances, and within PIQP's own error (its slack
    stage is not polished; 1e-4 here, at w = 1e6) on every one, with an objective no worse than
    PIQP's beyond what PIQP's 1e-9 cut into a hard row buys it."""
    rng = np.random.default_rng(12)
    same, n = 0, 600
    for _ in range(600):
        lo, hi, r, (S, sb), (H, hb) = _instance(rng)
        got = _solve(lo, hi, r, S, sb, H, hb)
        ref = _piqp(lo, hi, r, S, sb, H, hb)
        if ref is None:
            n -= 1
            continue
        err = float(np.max(np.abs(got - ref)))
        assert err <= 1e-4, (got, ref)
        f_got, f_ref = _objective(got, r, S, sb), _objective(ref, r, S, sb)
        assert f_got <= f_ref + 1e-8 * (1.0 + f_ref), (f_got, f_ref)
        same += err <= 1e-9
    assert n >= 550 and same >= 0.85 * n, (n, same)


@pytest.mark.parametrize("levels", [1, 3])
def test_exact2_slack_stages_give_the_status_and_u_of_piqp(levels):
    """Whole filter, infeasible-without-slack instances included, past 16 rows (where exact2's
    slack stages are on): the same status as PIQP wherever PIQP does not fail, u to 1e-9 on most, and where they
    differ PIQP's relaxed rows are the less exact ones (u within PIQP's 1e-4)."""
    rng = np.random.default_rng(13 + levels)
    statuses, same, n = set(), 0, 500
    for _ in range(500):
        lo = rng.uniform(-3.0, 1.0, 2)
        hi = lo + rng.uniform(0.2, 4.0, 2)
        k = int(rng.integers(2, 14))
        lg = rng.normal(size=(k, 2)) * 10.0 ** rng.uniform(-1.0, 1.0, (k, 1))
        b = -lg @ rng.uniform(lo - 1.0, hi + 1.0) + rng.normal(0.0, 0.5, k)
        if rng.random() < 0.2:  # duplicated and parallel rows
            lg, b = np.vstack([lg, lg[:1], 2.0 * lg[:1]]), np.concatenate([b, b[:1], 2.0 * b[:1]])
        level = rng.integers(0, levels, b.size).astype(np.int8)
        rows = Rows(np.zeros(b.size), b, lg, np.zeros(b.size), np.zeros(b.size, dtype=bool), level)
        u_ref = rng.uniform(lo - 3.0, hi + 3.0)
        ref = SafetyFilter(lo, hi, 40, solver="piqp").solve(u_ref, rows)
        got = SafetyFilter(lo, hi, 40, solver="exact2").solve(u_ref, rows)
        statuses.add(ref.status)
        if ref.status == Status.FAILED:  # PIQP's slack stage at its iteration cap; the exact one settles
            assert got.status in (Status.FAILED, Status.SLACK)
            n -= 1
            continue
        assert got.status == ref.status
        err = float(np.max(np.abs(got.u - ref.u)))
        assert err <= 1e-4 * (1.0 + np.abs(ref.u).max()), (err, got, ref)
        same += err <= 1e-9
    assert Status.SLACK in statuses and Status.SOLVED in statuses
    assert same >= 0.75 * n, same  # 83 % (one level), most instances relaxed: PIQP's 1e-9..1e-5 on the rest


def test_every_filter_size_takes_the_exact_slack_stages():
    """exact2 relaxes conflicting rows with its own slack stages whatever max_rows is (PIQP only
    where they do not settle): a 16-row filter gives the 17-row one's floats, PIQP's to its tolerance."""
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    rows = Rows(np.zeros(2), np.array([-2.0, -2.0]), np.array([[1.0, 0.0], [0.0, 1.0]]), np.zeros(2),
                np.zeros(2, dtype=bool))
    small = SafetyFilter(lo, hi, 16, solver="exact2").solve(np.zeros(2), rows)
    big = SafetyFilter(lo, hi, 17, solver="exact2").solve(np.zeros(2), rows)
    piqp_ref = SafetyFilter(lo, hi, 16, solver="piqp").solve(np.zeros(2), rows)
    assert small.status == big.status == piqp_ref.status == Status.SLACK
    assert np.array_equal(small.u, big.u) and small.slack == big.slack  # PIQP's stage gives another slack
    assert np.max(np.abs(small.u - 1.0)) <= 1e-9
    assert np.max(np.abs(small.u - piqp_ref.u)) <= 1e-6


def test_infeasible_is_certified_only_when_the_rows_conflict():
    box = [(-1.0, 1.0), (-1.0, 1.0)]
    assert hard_optimum(0.0, 0.0, [(1.0, 0.0)], [-2.0], box) is INFEASIBLE  # u0 >= 2 beyond the box
    assert hard_optimum(0.0, 0.0, [(1.0, 0.0), (-1.0, 0.0)], [-0.5, 0.4], box) is INFEASIBLE  # 0.5 <= u0 <= 0.4
    assert hard_optimum(0.0, 0.0, [(1.0, 0.0), (-1.0, 0.0)], [-0.5, 0.5], box) == (0.5, 0.0)  # u0 = 0.5 exactly
    tri = [(1.0, 1.0), (-1.0, 0.0), (0.0, -1.0)]  # u0 + u1 >= 1.5, u0 <= 0.5, u1 <= 0.5
    assert hard_optimum(0.0, 0.0, tri, [-1.5, 0.5, 0.5], box) is INFEASIBLE
    assert hard_optimum(0.0, 0.0, tri, [-1.0, 0.5, 0.5], box) == pytest.approx((0.5, 0.5), abs=1e-12)
    assert box_constraints(box)[0] == (1.0, 0.0, 1.0)


# -- the polish -------------------------------------------------------------------------
@pytest.mark.parametrize("m", [2, 3])
def test_polish_recovers_the_exact_optimum_from_a_perturbed_answer(m):
    """An optimum v built from its KKT conditions (rows through v or 1e-6 off it, u_ref = v -
    A_act^T mu with mu > 0 on at most m of the rows through v: a degenerate vertex when more pass
    through it); from an answer 1e-8 off with spurious duals on the nearly tight constraints the
    polish returns v; more than MAX_CANDIDATES candidates keep x."""
    rng = np.random.default_rng(20 + m)
    for _ in range(200):
        lo, hi = -rng.uniform(0.5, 2.0, m), rng.uniform(0.5, 2.0, m)
        v = rng.uniform(lo / 2, hi / 2)
        k = int(rng.integers(1, 5))
        lg = rng.normal(size=(k, m))
        tight = rng.random(k) < 0.6
        tight[0] = True  # at least one active row (an inactive QP is not polished)
        b = -lg @ v + np.where(tight, 0.0, 1e-6)
        act = np.flatnonzero(tight)[:m]
        r = v - lg[act].T @ rng.uniform(0.1, 1.0, act.size)
        A = np.vstack([lg, np.eye(m), -np.eye(m)])
        c = np.concatenate([b, -lo, hi])
        x = v + rng.normal(0.0, 1e-8, m)
        duals = np.where(np.abs(A @ x + c) < 1e-6, rng.uniform(1e-9, 1.0, c.size), 0.0)
        cons = [(tuple(a), float(bb)) for a, bb in zip(A.tolist(), c)]
        got = polish(r, x, cons, duals.tolist(), lo, hi)
        assert np.max(np.abs(got - v)) <= 1e-12 * (1.0 + np.abs(v).max()), (got, v)
    cons = [((1.0,) + (0.0,) * (m - 1), 0.0)] * (MAX_CANDIDATES + 1)
    x = np.full(m, 0.3)
    assert np.array_equal(polish(np.zeros(m), x, cons, [1.0] * len(cons), -np.ones(m), np.ones(m)), x)


def _active_set_instances(seed: int, count: int) -> list[tuple]:
    """(r0, r1, L, off, E, floor) for ``qp2_kernel.active_set``: random rows and a box, with
    duplicated, opposite, zero, axis-aligned and rounded (tied) rows among them."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        k = int(rng.integers(0, 30))
        A, B = rng.normal(size=(k, 2)), rng.normal(size=k) * rng.choice([0.1, 1.0, 3.0])
        if i % 2:
            B = np.abs(B)  # u = 0 meets the rows: many optima, not only conflicts
        if i % 5 == 1 and k >= 3:
            A[1], A[2] = A[0], -A[0]
        if i % 5 == 2 and k >= 2:
            A[0], A[1] = 0.0, (1.0, 0.0)
        if i % 5 == 3:
            A, B = np.round(A, 1), np.round(B, 1)
        lo, hi = -rng.uniform(0.1, 3.0, 2), rng.uniform(0.1, 3.0, 2)
        E = np.array(box_constraints(((lo[0], hi[0]), (lo[1], hi[1]))))
        floor = -1e-9 * (1.0 + max(float(np.abs(B).max(initial=0.0)), float(np.abs(E[:, 2]).max())))
        out.append((*map(float, rng.normal(size=2) * 2.0), np.ascontiguousarray(A), B, E, floor))
    return out


def _interpreted(script: str) -> list[str]:
    """The lines ``script`` prints, run with the kernels interpreted (NUMBA_DISABLE_JIT, another process,
    tests/ on its path)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    return subprocess.run([sys.executable, "-c", "import sys; sys.path.insert(0, 'tests')\n" + script],
                          env={**os.environ, "NUMBA_DISABLE_JIT": "1"}, cwd=Path(__file__).resolve().parent.parent,
                          capture_output=True, text=True, check=True).stdout.splitlines()


def _hex(result) -> str:
    """An ``active_set`` result with every number written exactly."""
    return " ".join(float(v).hex() for v in result)


def test_the_compiled_active_set_gives_the_floats_of_its_python_source():
    """``qp2_kernel.active_set`` compiled and interpreted (NUMBA_DISABLE_JIT, another process): the
    same status, the same active constraints and u bit for bit, on 3000 QPs of which many are
    degenerate; and the filter's list and array paths (few and many rows) share one compilation."""
    from c3bf_mj import qp2_kernel

    python = _interpreted("from test_qp2 import _active_set_instances, _hex; from c3bf_mj.qp2_kernel import active_set\n"
                          "for args in _active_set_instances(7, 3000): print(_hex(active_set(*args)))")
    compiled = [qp2_kernel.active_set(*args) for args in _active_set_instances(7, 3000)]
    assert {0, 1} <= {int(c[0]) for c in compiled}  # optima and conflicts both occur
    assert [_hex(c) for c in compiled] == python
    box = ((-1.0, 1.0), (-1.0, 1.0))
    hard_optimum(2.0, 0.5, [(1.0, 0.0)], [-0.5], box)
    many = Rows(np.zeros(20), np.full(20, 0.5), np.tile([-1.0, 0.0], (20, 1)), np.zeros(20), np.zeros(20, dtype=bool))
    res = SafetyFilter(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), 40, solver="exact2").solve(np.array([2.0, 0.5]), many)
    assert res.status == Status.SOLVED and res.u.tolist() == [0.5, 0.5]  # u0 <= 0.5, through the array path
    assert len(qp2_kernel.active_set.signatures) == 1



def test_the_compiled_hypot_is_cpythons_math_hypot():
    """``qp2_kernel.hypot`` gives ``math.hypot``'s bits (CPython's own algorithm, not the C library's
    ``hypot`` that Numba and numpy call) across magnitudes, subnormals, zeros, infinities and NaN."""
    import math

    from c3bf_mj.qp2_kernel import hypot

    rng = np.random.default_rng(21)
    a = rng.normal(size=60000) * 10.0 ** rng.uniform(-320, 300, 60000)
    b = np.where(rng.random(60000) < 0.5, rng.normal(size=60000), rng.normal(size=60000) * 10.0 ** rng.uniform(-320, 300, 60000))
    special = [0.0, -0.0, 5e-324, 1e-310, 1.0, 3.0, 1e308, math.inf, -math.inf, math.nan]
    c, d = rng.normal(size=(2, 60000))  # magnitudes alike, where the two algorithms differ most often
    pairs = list(zip(a.tolist(), b.tolist())) + list(zip(c.tolist(), d.tolist())) + [(x, y) for x in special for y in special]
    libm = sum(float(np.hypot(x, y)) != math.hypot(x, y) for x, y in pairs)
    assert libm > 0  # the C library's hypot does differ: the check can fail
    for x, y in pairs:
        want, got = math.hypot(x, y), hypot(x, y)
        assert got.hex() == want.hex() or (math.isnan(got) and math.isnan(want)), (x, y, got, want)


def _relaxed_instances(seed: int, count: int) -> list[tuple]:
    """Arguments of ``qp2_kernel.relaxed``: rows on one to three levels that mostly conflict with
    the box and each other (so the slack stages run), some duplicated, parallel or zero, a bound at 0."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        lo = rng.uniform(-3.0, 1.0, 2)
        hi = lo + rng.uniform(0.2, 4.0, 2)
        if i % 5 == 0:
            lo[0] = min(0.0, hi[0] - 0.1)
        k = int(rng.integers(1, 30))
        lg = rng.normal(size=(k, 2)) * 10.0 ** rng.uniform(-1.0, 1.0, (k, 1))
        lf = -lg @ rng.uniform(lo - 1.0, hi + 1.0) + rng.normal(0.0, 0.5, k)
        if i % 4 == 1:
            lg, lf = np.vstack([lg, lg[:1], 2.0 * lg[:1]]), np.concatenate([lf, lf[:1], 2.0 * lf[:1]])
        if i % 7 == 2:
            lg[0] = 0.0
        n = lf.size
        h, gamma = rng.normal(size=n), rng.uniform(0.0, 3.0, n)
        level = rng.integers(0, 1 + i % 3, n).astype(np.int8)
        level.setflags(write=False)  # as SafetyFilter passes the levels
        E = np.array(box_constraints(((lo[0], hi[0]), (lo[1], hi[1]))))
        r = rng.uniform(lo - 3.0, hi + 3.0)
        out.append((float(r[0]), float(r[1]), np.ascontiguousarray(lg), lf, gamma, h, lf + gamma * h, level, E, W, 2.0))
    return out


def test_the_compiled_slack_path_gives_the_floats_of_its_python_source():
    """``qp2_kernel.relaxed`` (the hard QP, the slack stages level by level, ``soft_optimum`` with
    its line search) compiled and interpreted (NUMBA_DISABLE_JIT, another process): the same
    outcome, u and slack bit for bit on 600 instances, most of them relaxed. A power written
    ``math.pow(x, 2.0)`` (which LLVM turns into x * x, not CPython's pow) fails it."""
    from c3bf_mj import qp2_kernel

    python = _interpreted("from test_qp2 import _relaxed_instances, _values, _hex; from c3bf_mj.qp2_kernel import relaxed\n"
                          "for args in _relaxed_instances(8, 600): print(_hex(relaxed(*args)))\n"
                          "print(_hex(_values()))")
    compiled = [qp2_kernel.relaxed(*args) for args in _relaxed_instances(8, 600)]
    codes = [int(c[0]) for c in compiled]
    assert codes.count(qp2_kernel.SLACK) > 300 and qp2_kernel.SOLVED in codes
    assert [_hex(c) for c in compiled] + [_hex(_values())] == python


def _values() -> list[float]:
    """``qp2_kernel._value`` (F, whose squares are CPython's ``pow``) at 20000 random points."""
    from c3bf_mj.qp2_kernel import _value

    rng = np.random.default_rng(10)
    S = rng.normal(size=(3, 4))
    return [_value(*map(float, rng.normal(size=2) * 10.0 ** rng.uniform(-3, 3)), S[0], S[1], S[2], W,
                   *map(float, rng.normal(size=2) * 10.0 ** rng.uniform(-3, 3)), 2.0) for _ in range(20000)]


def test_exact2s_compiled_active_tick_equals_its_python_steps(monkeypatch):
    """The filter with exact2 gives the same status, u and slack, bit for bit, through the compiled
    ``qp2_kernel.relaxed`` as through ``SafetyFilter``'s Python steps (``_solve_hard``, ``_relax``,
    ``_soft_stage``), on 1500 instances, for policy slack; brake keeps the Python steps."""
    import c3bf_mj.safety_filter as sf

    from c3bf_mj import qp2_kernel

    seen = set()
    for i, args in enumerate(_relaxed_instances(9, 1500)):
        r0, r1, lg, lf, gamma, h, _, level, E, _, _ = args
        level = level if i % 2 else level.copy()  # read-only, as the row kernel's rows have them, or not
        lo, hi = np.array([-E[0, 2], -E[1, 2]]), np.array([E[2, 2], E[3, 2]])
        rows = Rows(h, lf, lg, gamma, np.zeros(h.size, dtype=bool), level)
        got = []
        for compiled in (True, False):
            monkeypatch.setattr(sf, "COMPILED", compiled)
            got.append(SafetyFilter(lo, hi, 64, solver="exact2").solve(np.array([r0, r1]), rows))
        a, b = got
        seen.add(b.status)
        assert (a.status, a.active, a.slack) == (b.status, b.active, b.slack) and a.u.tobytes() == b.u.tobytes(), (a, b)
    assert {Status.SLACK, Status.SOLVED, Status.INACTIVE} <= seen
    assert len(qp2_kernel.relaxed.signatures) == 1  # the levels go in read-only whatever the rows had
