"""The CBF-QP safety filter against an exact active-set enumeration.

min |u - u_ref|^2  s.t.  lg @ u + b >= 0 (rows),  u_min <= u <= u_max, 2 inputs.
The exact optimum is found here by enumerating every set of 0, 1 or 2 active
constraints (rows and the 4 bounds), projecting u_ref onto it and keeping the
cheapest feasible candidate: in 2-D the optimum always lies on such a face.
"""

from __future__ import annotations

import itertools

import time

import numpy as np
import pytest

from c3bf_mj.barriers import Rows
from c3bf_mj.errors import StateError
from c3bf_mj.status import Status
from c3bf_mj.safety_filter import FilterResult, SafetyFilter
from c3bf_mj.sums import matvec

QP_TOL = 1e-6


def make_rows(lg, b, h=None) -> Rows:
    """Rows with gamma = 0, so offset == lf == b."""
    lg = np.atleast_2d(np.asarray(lg, float)).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1)
    k = b.size
    h = np.zeros(k) if h is None else np.asarray(h, float)
    return Rows(h, b.copy(), lg.copy(), np.zeros(k), np.zeros(k, dtype=bool))


def exact_qp(u_ref, lg, b, lo, hi):
    """Exact argmin |u - u_ref|^2 over {lg u + b >= 0, lo <= u <= hi} by enumeration."""
    eye = np.eye(2)
    A = np.vstack([lg, eye, -eye])
    c = np.concatenate([b, -lo, hi])
    cands = [u_ref]
    norms = np.linalg.norm(A, axis=1)
    for i in range(A.shape[0]):
        if norms[i] > 1e-14:
            cands.append(u_ref - (A[i] @ u_ref + c[i]) / norms[i] ** 2 * A[i])
    for i, j in itertools.combinations(range(A.shape[0]), 2):
        M = A[[i, j]]
        if abs(np.linalg.det(M)) > 1e-12 * norms[i] * norms[j]:
            cands.append(np.linalg.solve(M, -c[[i, j]]))
    U = np.array(cands)
    resid = U @ A.T + c  # (candidates, constraints)
    scale = 1.0 + np.abs(U) @ np.abs(A).T + np.abs(c)
    feasible = np.all(resid >= -1e-10 * scale, axis=1)
    assert feasible.any(), "instance was meant to be feasible"
    cost = np.sum((U[feasible] - u_ref) ** 2, axis=1)
    return U[feasible][np.argmin(cost)]


def random_instance(rng, lo=None, hi=None, k=None):
    """A feasible instance: rows hold at a known u_feas in the box, some exactly (tight)."""
    if lo is None:
        lo = rng.uniform(-3.0, 1.0, 2)
        hi = lo + rng.uniform(0.2, 4.0, 2)
    u_feas = rng.uniform(lo, hi)
    if rng.random() < 0.2:  # the feasible point on a bound or a corner
        j = rng.integers(0, 2)
        u_feas[j] = (lo, hi)[rng.integers(0, 2)][j]
        if rng.random() < 0.3:
            u_feas[1 - j] = (lo, hi)[rng.integers(0, 2)][1 - j]
    k = int(rng.integers(1, 11)) if k is None else k
    lg = rng.normal(size=(k, 2)) * 10.0 ** rng.uniform(-1.0, 1.0, (k, 1))
    margin = rng.exponential(0.5, k) * np.linalg.norm(lg, axis=1)
    margin[rng.random(k) < 0.3] = 0.0  # tight rows pass through u_feas
    b = -lg @ u_feas + margin
    u_ref = rng.uniform(lo - 3.0, hi + 3.0)
    return u_ref, lg, b, lo, hi


def check_result(res: FilterResult, u_ref, lg, b, lo, hi):
    assert isinstance(res, FilterResult)
    u_star = exact_qp(u_ref, lg, b, lo, hi)
    u0 = np.clip(u_ref, lo, hi)
    if np.all(matvec(lg, u0) + b >= 0.0):  # the filter's own residuals (BLAS rounds a tight row either way)
        assert res.status == Status.INACTIVE and not res.active
        np.testing.assert_array_equal(res.u, u0)
    else:
        assert res.status == Status.SOLVED and res.active, res
    assert res.slack == 0.0 and not res.infeasible
    assert np.all(res.u >= lo) and np.all(res.u <= hi)
    err = float(np.max(np.abs(res.u - u_star)))
    assert err <= QP_TOL, f"u={res.u} exact={u_star} err={err:.2e} u_ref={u_ref} lg={lg} b={b} box={lo},{hi}"
    return err


def test_filter_matches_exact_optimum_on_random_feasible_instances():
    rng = np.random.default_rng(2024)
    worst, n_active, reported, wall = 0.0, 0, 0.0, 0.0
    for _ in range(1200):
        u_ref, lg, b, lo, hi = random_instance(rng)
        filt = SafetyFilter(lo, hi, max_rows=10)
        rows = make_rows(lg, b)
        t0 = time.perf_counter()
        res = filt.solve(u_ref, rows)
        wall += (time.perf_counter() - t0) * 1e6
        reported += res.solve_us
        worst = max(worst, check_result(res, u_ref, lg, b, lo, hi))
        n_active += res.active
        assert res.solve_us > 0.0
    assert n_active >= 600, n_active  # the test exercises the QP, not just the shortcut
    # solve_us is the call's own wall time in microseconds: within the time measured around the calls
    assert 0.5 * wall <= reported <= wall, (reported, wall)
    print(f"\n[qp] worst max-abs error vs exact {worst:.2e} over 1200 instances ({n_active} active)")


def test_inactive_returns_clipped_reference_exactly():
    rng = np.random.default_rng(7)
    lo, hi = np.array([-1.0, -2.0]), np.array([1.5, 0.5])
    filt = SafetyFilter(lo, hi, max_rows=5)
    for _ in range(200):
        u_ref = rng.uniform(-4.0, 4.0, 2)
        u0 = np.clip(u_ref, lo, hi)
        k = int(rng.integers(1, 6))
        lg = rng.normal(size=(k, 2))
        b = -lg @ u0 + rng.uniform(0.0, 2.0, k)
        lg[0], b[0] = (1.0, 0.0), -u0[0]  # one row exactly tight (residual == 0.0) still holds
        res = filt.solve(u_ref, make_rows(lg, b))
        assert res.status == Status.INACTIVE and res.active is False and res.slack == 0.0
        assert np.array_equal(res.u, u0), (res.u, u0)
    res = filt.solve(np.array([3.0, -3.0]), Rows.empty(2))
    assert res.status == Status.INACTIVE and not res.active
    assert np.array_equal(res.u, np.array([1.5, -2.0]))


def test_single_active_row_is_a_projection():
    filt = SafetyFilter([-5.0, -5.0], [5.0, 5.0], max_rows=3)
    # u0 + u1 >= 1 from u_ref = 0: the projection (0.5, 0.5)
    res = filt.solve(np.zeros(2), make_rows([[1.0, 1.0]], [-1.0]))
    assert res.status == Status.SOLVED and res.active
    np.testing.assert_allclose(res.u, [0.5, 0.5], atol=1e-9)
    # the same row with a bound cutting it: u1 <= 0.2 -> (0.8, 0.2)
    filt = SafetyFilter([-5.0, -5.0], [5.0, 0.2], max_rows=3)
    res = filt.solve(np.zeros(2), make_rows([[1.0, 1.0]], [-1.0]))
    np.testing.assert_allclose(res.u, [0.8, 0.2], atol=1e-9)


def test_infeasible_slack_policy():
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    filt = SafetyFilter(lo, hi, max_rows=4, infeasible="slack")
    # u0 >= 2 contradicts the box u0 <= 1
    rows = make_rows([[1.0, 0.0]], [-2.0])
    res = filt.solve(np.array([0.0, 0.3]), rows)
    assert res.status == Status.SLACK and res.active and res.infeasible
    assert np.all(res.u >= lo) and np.all(res.u <= hi)
    assert res.slack > 0.0
    np.testing.assert_allclose(res.slack, max(0.0, -np.min(rows.slack_at(res.u))), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(res.u, [1.0, 0.3], atol=1e-5)
    np.testing.assert_allclose(res.slack, 1.0, atol=1e-5)
    # two rows contradicting each other inside the box: u0 >= 0.5 and u0 <= -0.5
    rows = make_rows([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]], [-0.5, -0.5, 10.0])
    res = filt.solve(np.array([0.9, -0.2]), rows)
    assert res.status == Status.SLACK and np.all(res.u >= lo) and np.all(res.u <= hi)
    np.testing.assert_allclose(res.slack, max(0.0, -np.min(rows.slack_at(res.u))), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(res.slack, 0.5, atol=1e-4)
    np.testing.assert_allclose(res.u, [0.0, -0.2], atol=1e-4)
    # after an infeasible tick the filter still solves a feasible one exactly
    res = filt.solve(np.zeros(2), make_rows([[1.0, 1.0]], [-1.0]))
    assert res.status == Status.SOLVED and res.slack == 0.0
    np.testing.assert_allclose(res.u, [0.5, 0.5], atol=1e-9)


def test_infeasible_brake_policy():
    lo, hi = np.array([-1.0, -0.5]), np.array([1.0, 0.5])
    filt = SafetyFilter(lo, hi, max_rows=2, infeasible="brake")
    rows = make_rows([[1.0, 0.0]], [-2.0])
    u_brake = np.array([-3.0, 0.2])
    res = filt.solve(np.array([0.5, 0.1]), rows, u_brake)
    assert res.status == Status.BRAKE and res.active and res.infeasible
    assert np.array_equal(res.u, np.array([-1.0, 0.2]))
    np.testing.assert_allclose(res.slack, max(0.0, -np.min(rows.slack_at(res.u))), atol=1e-12)
    # a feasible instance after it is still solved
    res = filt.solve(np.zeros(2), make_rows([[1.0, 0.0]], [-0.5]), u_brake)
    assert res.status == Status.SOLVED
    np.testing.assert_allclose(res.u, [0.5, 0.0], atol=1e-9)


def test_unknown_policy_is_rejected():
    with pytest.raises(ValueError, match="slack"):
        SafetyFilter([-1.0, -1.0], [1.0, 1.0], max_rows=2, infeasible="ignore")


def test_solver_reuse_across_row_counts():
    """One solver object, instances of 1..10 rows in random order: no state leaks between solves."""
    rng = np.random.default_rng(99)
    lo, hi = np.array([-2.0, -1.0]), np.array([1.5, 2.5])
    filt = SafetyFilter(lo, hi, max_rows=10)
    worst = 0.0
    counts = np.concatenate([np.arange(10, 0, -1), rng.integers(1, 11, 300)])
    for k in counts:
        u_ref, lg, b, _, _ = random_instance(rng, lo, hi, k=int(k))
        worst = max(worst, check_result(filt.solve(u_ref, make_rows(lg, b)), u_ref, lg, b, lo, hi))
        if rng.random() < 0.1:  # an infeasible tick in between
            res = filt.solve(np.zeros(2), make_rows([[1.0, 0.0]], [-5.0]))
            assert res.status == Status.SLACK
    print(f"\n[qp reuse] worst max-abs error vs exact {worst:.2e}")


def test_stale_rows_do_not_survive_a_smaller_instance():
    lo, hi = np.array([-2.0, -2.0]), np.array([2.0, 2.0])
    filt = SafetyFilter(lo, hi, max_rows=4)
    # four rows that push u to (1, 1), then one row that only wants u0 >= -1
    big = make_rows([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [0.0, 1.0]], [-1.0, -1.0, -0.5, -0.5])
    np.testing.assert_allclose(filt.solve(np.zeros(2), big).u, [1.0, 1.0], atol=1e-9)
    small = make_rows([[1.0, 0.0]], [1.0])
    res = filt.solve(np.array([-1.5, -1.5]), small)
    np.testing.assert_allclose(res.u, [-1.0, -1.5], atol=1e-9)


def test_more_rows_than_max_rows_is_an_error():
    filt = SafetyFilter([-1.0, -1.0], [1.0, 1.0], max_rows=3)
    violated = make_rows(np.tile([1.0, 0.0], (4, 1)), np.full(4, -0.5))
    with pytest.raises(ValueError, match="max_rows"):
        filt.solve(np.zeros(2), violated)
    # also when the rows happen to hold at clip(u_ref): the error must not depend on the data
    holding = make_rows(np.tile([1.0, 0.0], (4, 1)), np.full(4, 5.0))
    with pytest.raises(ValueError, match="max_rows"):
        filt.solve(np.zeros(2), holding)
    # exactly max_rows is fine
    res = filt.solve(np.zeros(2), make_rows(np.tile([1.0, 0.0], (3, 1)), np.full(3, -0.5)))
    np.testing.assert_allclose(res.u, [0.5, 0.0], atol=1e-9)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs_raise_state_error(bad):
    filt = SafetyFilter([-1.0, -1.0], [1.0, 1.0], max_rows=3)
    good = make_rows([[1.0, 0.0], [0.0, 1.0]], [0.1, 0.2])
    with pytest.raises(StateError):
        filt.solve(np.array([bad, 0.0]), good)
    lg = np.array([[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(StateError):
        filt.solve(np.zeros(2), make_rows(np.where([[False, False], [True, False]], bad, lg), [0.1, 0.2]))
    with pytest.raises(StateError):
        filt.solve(np.zeros(2), make_rows(lg, [0.1, bad]))
    with pytest.raises(StateError):  # h enters through gamma * h
        filt.solve(np.zeros(2), Rows(np.array([bad, 0.0]), np.array([0.1, 0.2]), lg, np.ones(2), np.zeros(2, bool)))


def test_polish_is_exact_on_degenerate_and_nearly_tight_instances():
    """The polish makes the optimum exact (module docstring: ~1e-12, PIQP alone ~1e-6), also
    at a vertex with more tight rows than inputs and with nearly tight inactive rows, where
    PIQP's candidate active set is a superset of the true one."""
    rng = np.random.default_rng(4242)
    worst = 0.0
    for _ in range(400):
        lo = rng.uniform(-3.0, 0.0, 2)
        hi = lo + rng.uniform(1.0, 4.0, 2)
        vertex = rng.uniform(lo, hi)
        k = int(rng.integers(3, 9))
        lg = rng.normal(size=(k, 2)) * 10.0 ** rng.uniform(-1.0, 1.0, (k, 1))
        margin = np.zeros(k)  # all through the vertex ...
        near = rng.random(k) < 0.4
        margin[near] = 10.0 ** rng.uniform(-6.0, -3.0, near.sum()) * np.linalg.norm(lg[near], axis=1)  # ... or just off it
        b = -lg @ vertex + margin
        u_ref = rng.uniform(lo - 3.0, hi + 3.0)
        res = SafetyFilter(lo, hi, max_rows=8).solve(u_ref, make_rows(lg, b))
        u_star = exact_qp(u_ref, lg, b, lo, hi)
        err = float(np.max(np.abs(res.u - u_star)))
        worst = max(worst, err)
        assert err <= 1e-9, f"u={res.u} exact={u_star} err={err:.2e} status={res.status}"
    print(f"\n[qp degenerate] worst max-abs error vs exact {worst:.2e}")
