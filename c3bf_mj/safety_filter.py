"""The CBF-QP safety filter (`eqn: CBF QP`), solved exactly for two inputs or with PIQP.

``u* = argmin |u - u_ref|^2  s.t.  lg @ u + b >= 0 (every row),  u_min <= u <= u_max``.

- When every row holds at ``clip(u_ref)`` that point is the optimum and is
  returned as it is, without solving (the paper's psi >= 0 case).
- ``solver="piqp"``: PIQP's dense solver (one object per padded size, rows padded
  with ``0 u >= -1``); the solution is polished on the active set PIQP reports
  (:func:`~c3bf_mj.qp_polish.polish`), exact to ~1e-12 instead of PIQP's ~1e-6.
- ``solver="exact2"`` (two inputs only): :func:`~c3bf_mj.qp2.hard_optimum`, a dual
  active-set method in floats, with a Farkas certificate when the rows conflict; the
  slack stages, and the hard QPs around them, are exact as well
  (:func:`~c3bf_mj.qp2.soft_optimum`), and with policy ``slack`` an active tick runs compiled
  whole (``qp2_kernel.relaxed``). Wherever the exact method does not settle, PIQP decides as above.
- When the rows and bounds conflict the policy ``slack`` solves
  ``min |u - u_ref|^2 + w |s|^2, lg u + b + s >= 0, s >= 0`` level by level and
  reports max(s); ``brake`` returns the caller's braking input instead.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
import piqp

from c3bf_mj.barriers import Rows
from c3bf_mj.errors import StateError
from c3bf_mj.qp2 import INFEASIBLE, box_constraints, box_rows, hard_optimum, soft_optimum
from c3bf_mj.qp_polish import polish
from c3bf_mj.status import Status

INFEASIBLE_POLICIES = ("slack", "brake")
#: exact2's active ticks through the compiled ``qp2_kernel.relaxed`` (False: the Python steps; tests)
COMPILED = True
SOLVERS = ("piqp", "exact2")


class FilterResult(NamedTuple):
    """u (m,) the safe input; active: the QP had to change clip(u_ref);
    status: a :class:`~c3bf_mj.status.Status`;
    slack: largest row relaxation (0 unless infeasible); solve_us: wall time (µs).
    A NamedTuple: made on every tick, it costs half a frozen dataclass."""

    u: np.ndarray
    active: bool
    status: Status
    slack: float
    solve_us: float

    @property
    def infeasible(self) -> bool:
        return self.status.infeasible


#: status name -> code (the trace's ints), kept for older callers; ``Status`` is the one list
STATUS_CODES = {s.label: int(s) for s in Status}


class SafetyFilter:
    """Minimal change of u_ref that satisfies every barrier row within box bounds.

    ``max_rows`` is the most rows one tick can bring; ``slack_weight`` the
    penalty w on the squared slack (policy ``slack``); ``solver`` ``piqp`` or
    ``exact2`` (two inputs: the exact QP and the exact slack stages; PIQP where they do
    not settle).
    """

    def __init__(
        self,
        u_min: np.ndarray,
        u_max: np.ndarray,
        max_rows: int,
        infeasible: str = "slack",
        slack_weight: float = 1e6,
        solver: str = "piqp",
    ):
        if infeasible not in INFEASIBLE_POLICIES:
            raise ValueError(f"infeasible policy must be one of {INFEASIBLE_POLICIES}, got {infeasible!r}")
        if solver not in SOLVERS:
            raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
        self.u_min = np.asarray(u_min, dtype=float)
        self.u_max = np.asarray(u_max, dtype=float)
        self.m = self.u_min.size
        self.max_rows = max(int(max_rows), 1)
        self.infeasible = infeasible
        self.slack_weight = float(slack_weight)
        if solver == "exact2" and self.m != 2:
            raise ValueError(f"solver 'exact2' needs 2 inputs, the model has {self.m}")
        self.solver = solver
        self._box = [(float(a), float(b)) for a, b in zip(self.u_min, self.u_max)]
        eye = np.eye(self.m)  # the box as constraints a u + b >= 0: lower bounds, then upper
        self._box_cons = list(zip(map(tuple, np.vstack([eye, -eye]).tolist()), (-self.u_min).tolist() + self.u_max.tolist()))
        self._box_triples = box_constraints(self._box) if self.m == 2 else []
        if self.m == 2:  # the same floats as qp2 (+0.0 where -eye has -0.0)
            self._box_cons = [((a, c), b) for a, c, b in self._box_triples]
        self.exact = solver == "exact2"
        self._box_rows = box_rows(*self._box[0], *self._box[1]) if self.m == 2 else None  # qp2_kernel's box
        self._solvers: dict[tuple[bool, int], piqp.DenseSolver] = {}
        self._slack = infeasible == "slack"
        self._solver(False, self.padded_size(1))  # set up now (the soft one on first use)

    #: up to this many rows the QP is always padded to max_rows (every shipped scene: results unchanged)
    SMALL = 16

    def padded_size(self, k: int) -> int:
        """Rows the QP of a tick with k rows is padded to: max_rows when that is small, else the next
        power of two >= k (at least SMALL): many obstacles of which few are sensed give a small QP."""
        if self.max_rows <= self.SMALL:
            return self.max_rows
        return min(self.max_rows, max(self.SMALL, 1 << max(k - 1, 0).bit_length()))

    def _solver(self, slack: bool, size: int) -> piqp.DenseSolver:
        key = (slack, size)
        if key not in self._solvers:
            self._solvers[key] = self._setup(slack, size)
        return self._solvers[key]

    # -- PIQP set-up -----------------------------------------------------------
    def _setup(self, slack: bool, size: int) -> piqp.DenseSolver:
        m, K = self.m, size
        nz = m + K if slack else m
        P = np.eye(nz)
        if slack:
            P[m:, m:] *= self.slack_weight
        G = np.zeros((K, nz))
        if slack:
            G[:, m:] = np.eye(K)
        x_l = np.concatenate([self.u_min, np.zeros(K)]) if slack else self.u_min.copy()
        x_u = np.concatenate([self.u_max, np.full(K, np.inf)]) if slack else self.u_max.copy()
        solver = piqp.DenseSolver()
        solver.settings.verbose = False
        solver.setup(
            P=np.asfortranarray(P),
            c=np.zeros(nz),
            G=np.asfortranarray(G),
            h_l=np.full(K, -1.0),
            h_u=np.full(K, np.inf),
            x_l=x_l,
            x_u=x_u,
        )
        return solver

    def _padded(self, rows: Rows, size: int, slack: bool) -> tuple[np.ndarray, np.ndarray]:
        k = rows.count
        G = np.zeros((size, self.m + size if slack else self.m))
        G[:k, : self.m] = rows.lg
        if slack:
            G[:, self.m :] = np.eye(size)
        h_l = np.full(size, -1.0)
        h_l[:k] = -rows.offset
        return np.asfortranarray(G), h_l

    # -- the filter ----------------------------------------------------------
    def solve(self, u_ref: np.ndarray, rows: Rows, u_brake=None) -> FilterResult:
        """Filter u_ref (m,) through rows; u_brake (m,), or a function of no argument that
        returns it, is used by policy ``brake`` (and when nothing else is found)."""
        t0 = time.perf_counter()
        k = rows.count
        if self.m == 2 and k <= self.max_rows:  # inactive in floats: most ticks end here
            r0, r1 = u_ref.tolist() if type(u_ref) is np.ndarray else u_ref
            r0, r1 = float(r0), float(r1)
            (lo0, hi0), (lo1, hi1) = self._box
            u0 = lo0 if r0 < lo0 else (hi0 if r0 > hi0 else r0)  # = min(max(r, lo), hi), NaN kept
            u1 = lo1 if r1 < lo1 else (hi1 if r1 > hi1 else r1)
            big = k > self.SMALL  # many rows: the residuals in numpy (the same floats)
            if big:
                A0, A1, B = rows.lg[:, 0], rows.lg[:, 1], rows.offset
                res = A0 * u0 + A1 * u1 + B
                total, worst = float(res.sum()), float(res.min())
            else:
                lg, b = rows.scalar
                res = [a * u0 + c * u1 + bb for (a, c), bb in zip(lg, b)]
                total, worst = sum(res), min(res, default=1.0)
            if math.isfinite(r0 + r1 + total) and not -1e-9 <= worst <= 1e-9:
                if worst > 0.0:
                    return FilterResult(np.array((u0, u1)), False, Status.INACTIVE, 0.0, _us(t0))
            else:  # a row tight at clip(u_ref), or a non-finite input: decide with arrays
                return self._solve(t0, u_ref, rows, u_brake)
            known = False
            if self.exact and not (self._slack and COMPILED):  # (compiled: the hard QP is relaxed's first step)
                u = hard_optimum(r0, r1, rows.lg, rows.offset, self._box)
                if u is INFEASIBLE:
                    known = self.exact
                elif u is not None:
                    return FilterResult(np.array(u), True, Status.SOLVED, 0.0, _us(t0))
            return self._solve_active(t0, np.array((r0, r1)), rows, u_brake, np.array((u0, u1)), known)
        return self._solve(t0, u_ref, rows, u_brake)

    def holds_at_clip(self, u_ref, lg, b) -> bool | None:
        """Whether every row ``a u + b >= 0`` (lg: k (a0, a1) float pairs, b: k floats) holds at
        clip(u_ref), two inputs: True or False when every residual is clear of 0 by more than
        1e-9 (rounding cannot change the answer), None when one is within it or an input is not
        finite (then ``Rows.slack_at`` decides)."""
        r0, r1 = float(u_ref[0]), float(u_ref[1])
        (lo0, hi0), (lo1, hi1) = self._box
        u0 = lo0 if r0 < lo0 else (hi0 if r0 > hi0 else r0)
        u1 = lo1 if r1 < lo1 else (hi1 if r1 > hi1 else r1)
        res = [a * u0 + c * u1 + bb for (a, c), bb in zip(lg, b)]
        worst = min(res, default=1.0)
        if not math.isfinite(r0 + r1 + sum(res)) or -1e-9 <= worst <= 1e-9:
            return None
        return worst > 0.0

    def clip(self, u_ref) -> np.ndarray:
        """clip(u_ref) to the box, (m,)."""
        if self.m != 2:
            return np.clip(np.asarray(u_ref, dtype=float), self.u_min, self.u_max)
        (lo0, hi0), (lo1, hi1) = self._box
        return np.array([min(max(float(u_ref[0]), lo0), hi0), min(max(float(u_ref[1]), lo1), hi1)])

    def _solve(self, t0: float, u_ref, rows: Rows, u_brake, active_at: np.ndarray | None = None) -> FilterResult:
        """``solve`` past the scalar checks; ``active_at`` is clip(u_ref) when they found a row violated there."""
        u_ref = np.asarray(u_ref, dtype=float)
        if active_at is not None:
            return self._solve_active(t0, u_ref, rows, u_brake, active_at)
        if not (np.all(np.isfinite(u_ref)) and np.all(np.isfinite(rows.lg)) and np.all(np.isfinite(rows.offset))):
            raise StateError(f"non-finite filter input: u_ref={u_ref}, rows h={rows.h}")
        if rows.count > self.max_rows:  # checked up front: the error must not depend on whether the rows hold
            raise ValueError(f"{rows.count} rows exceed the filter's max_rows={self.max_rows}")
        u0 = np.clip(u_ref, self.u_min, self.u_max)
        if rows.count == 0 or np.all(rows.slack_at(u0) >= 0.0):
            return FilterResult(u0, False, Status.INACTIVE, 0.0, _us(t0))
        return self._solve_active(t0, u_ref, rows, u_brake, u0)

    def _solve_active(self, t0: float, u_ref: np.ndarray, rows: Rows, u_brake, u0: np.ndarray,
                      infeasible: bool = False) -> FilterResult:
        """The QP when clip(u_ref) = u0 violates a row; ``infeasible``: the rows are known to conflict.
        exact2 with the slack policy: compiled whole (``qp2_kernel.relaxed``, the same floats as the
        steps below, its own hard QP first); the steps below decide only where the kernel leaves the
        answer to PIQP."""
        if self.exact and self._slack and COMPILED:
            from c3bf_mj import qp2_kernel  # Numba loads with the first active tick

            code, v0, v1, slack = qp2_kernel.relaxed(
                float(u_ref[0]), float(u_ref[1]), _floats(rows.lg), _floats(rows.lf), _floats(rows.gamma),
                _floats(rows.h), _floats(rows.offset), _levels(rows.level), self._box_rows, self.slack_weight, 2.0)
            if code == qp2_kernel.SOLVED:
                return FilterResult(np.array((v0, v1)), True, Status.SOLVED, 0.0, _us(t0))
            if code == qp2_kernel.SLACK:
                return FilterResult(np.array((v0, v1)), True, Status.SLACK, slack, _us(t0))
        u = None if infeasible else self._solve_hard(u_ref, rows)
        if u is not None:
            return FilterResult(u, True, Status.SOLVED, 0.0, _us(t0))

        if self._slack:
            relaxed = self._relax(u_ref, rows)
            if relaxed is not None:
                # the exact filter on the minimally relaxed rows (keeps symmetry and precision)
                u = self._solve_hard(u_ref, relaxed)
                if u is None:
                    u = self._soft_u
                slack = float(max(0.0, -np.min(rows.slack_at(u))))
                return FilterResult(u, True, Status.SLACK, slack, _us(t0))
        if callable(u_brake):
            u_brake = u_brake()
        if u_brake is not None:
            u = np.clip(u_brake, self.u_min, self.u_max)
            slack = float(max(0.0, -np.min(rows.slack_at(u))))
            return FilterResult(u, True, Status.BRAKE if self.infeasible == "brake" else Status.FAILED, slack, _us(t0))
        slack = float(max(0.0, -np.min(rows.slack_at(u0))))
        return FilterResult(u0, True, Status.FAILED, slack, _us(t0))

    def _relax(self, u_ref: np.ndarray, rows: Rows) -> Rows | None:
        """The rows relaxed by the least squared slack, level by level from the highest.

        Level L's rows are relaxed with every higher level's (already relaxed)
        rows held hard and the lower levels left out, so a cone row (level 0) is
        given up before a braking-backup row (level 1) is. None if PIQP fails.
        """
        shift = np.zeros(rows.count)
        held = np.zeros(rows.count, dtype=bool)
        levels = sorted(set(rows.level.tolist()), reverse=True)
        point = self.clip(u_ref)  # meets the held rows (none yet) and the box
        for level in levels:
            cur = rows.level == level
            part = rows.select(held | cur)
            soft = cur[held | cur]
            shifted = Rows(part.h, part.lf + shift[held | cur], part.lg, part.gamma, part.inside, part.level)
            if level != levels[-1]:
                u = self._solve_hard(u_ref, shifted)
                if u is not None:
                    held |= cur  # these rows hold together with the levels above: no relaxation
                    point = u
                    continue
            stage = self._soft_stage(u_ref, shifted, soft, point)
            if stage is None:
                return None
            point, s = stage
            if level != levels[-1]:  # held hard in the next stage: leave room for PIQP's tolerance
                s[soft & (s > 0.0)] += 1e-7
            shift[held | cur] += s
            held |= cur
        self._soft_u = np.clip(point, self.u_min, self.u_max)
        return Rows(rows.h, rows.lf + shift + 1e-9, rows.lg, rows.gamma, rows.inside, rows.level)

    def _soft_stage(self, u_ref: np.ndarray, rows: Rows, soft: np.ndarray, point: np.ndarray):
        """One slack stage: (u (m,), s (k,)) of ``min |u - u_ref|^2 + w |s|^2`` with the ``soft``
        rows (k,) bool relaxed by s >= 0 and the others held, or None if PIQP fails. ``exact2``:
        :func:`~c3bf_mj.qp2.soft_optimum` from ``point`` (which meets the held rows), PIQP when it
        does not settle."""
        if self.exact:
            A0, A1, B = rows.lg[:, 0], rows.lg[:, 1], rows.offset
            (lo0, hi0), (lo1, hi1) = self._box
            held = ~soft
            hard = (A0[held], A1[held], B[held], self._box)
            floor = -1e-9 * (1.0 + max(float(np.abs(hard[2]).max(initial=0.0)), abs(lo0), abs(lo1), abs(hi0), abs(hi1)))
            u = soft_optimum(float(u_ref[0]), float(u_ref[1]), (A0[soft], A1[soft], B[soft]), hard,
                             self.slack_weight, (float(point[0]), float(point[1])), floor)
            if u is not None:
                s = np.zeros(rows.count)
                s[soft] = np.maximum(0.0, -(A0[soft] * u[0] + A1[soft] * u[1] + B[soft]))
                return np.array(u), s
        size = self.padded_size(rows.count)
        soft_qp = self._solver(True, size)
        G, h_l = self._padded(rows, size, slack=True)
        G[np.flatnonzero(~soft), self.m + np.flatnonzero(~soft)] = 0.0  # held rows get no slack
        soft_qp.update(c=np.concatenate([-u_ref, np.zeros(size)]), G=G, h_l=h_l)
        if soft_qp.solve() != piqp.PIQP_SOLVED:
            return None
        z = soft_qp.result.x
        s = np.zeros(rows.count)
        s[soft] = np.maximum(z[self.m : self.m + rows.count][soft], 0.0)
        return z[: self.m], s

    def _solve_hard(self, u_ref: np.ndarray, rows: Rows) -> np.ndarray | None:
        """The optimum of the hard QP, or None when there is none: ``exact2`` by
        :func:`~c3bf_mj.qp2.hard_optimum`, else (or when that cannot decide) PIQP, polished."""
        if self.exact:
            u = hard_optimum(float(u_ref[0]), float(u_ref[1]), rows.lg, rows.offset, self._box)
            if u is INFEASIBLE:
                return None
            if u is not None:
                return np.array(u)
        size = self.padded_size(rows.count)
        hard = self._solver(False, size)
        G, h_l = self._padded(rows, size, slack=False)
        hard.update(c=-u_ref, G=G, h_l=h_l)
        if hard.solve() != piqp.PIQP_SOLVED:
            return None
        return self._polish(u_ref, rows, hard.result)

    def _polish(self, u_ref: np.ndarray, rows: Rows, result) -> np.ndarray:
        """PIQP's answer made exact on the active set it reports (:func:`~c3bf_mj.qp_polish.polish`)."""
        k = rows.count
        cons = [(tuple(a), b) for a, b in zip(rows.lg.tolist(), rows.offset.tolist())] + self._box_cons
        duals = result.z_l[:k].tolist() + result.z_bl[: self.m].tolist() + result.z_bu[: self.m].tolist()
        return polish(u_ref, result.x[: self.m], cons, duals, self.u_min, self.u_max)


def _floats(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def _levels(a: np.ndarray) -> np.ndarray:
    """The rows' levels as a read-only int8 view, whichever the rows had: one compiled signature."""
    out = np.ascontiguousarray(a, dtype=np.int8).view()
    out.setflags(write=False)
    return out


def _us(t0: float) -> float:
    return (time.perf_counter() - t0) * 1e6
