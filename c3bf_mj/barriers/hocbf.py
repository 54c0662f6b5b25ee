"""The higher-order CBF (`eq:hocbf`) on the ellipse CBF, the second Table I baseline.

``h2 = h1' + kappa h1`` with h1 the ellipse CBF of :mod:`ellipse` (same point,
same inflated semi-axes) and a linear class-K function of gain kappa (1/s,
``filter.hocbf_kappa``). The QP row is then ``h2' + gamma h2 >= 0``
(``filter.gamma``).

What h1' is. With ``d = c - p(x)``, ``q = dp/dx f(x)`` the point's drift
velocity and ``w = c' - q``:

``h1'_drift = dh1/dx f + dh1/dt = 2 (M d) . w``

- acceleration-controlled unicycle (axle point): h1 has relative degree 2
  (``dh1/dx g = 0``), so this *is* h1'. It contains v but not omega, so
  ``Lg h2`` has a zero alpha column: the HOCBF can only brake or accelerate
  ("Valid CBF, No steering").
- bicycle: ``h1' = h1'_drift + (dh1/dx g) u`` depends on the input beta through
  the slip term ``v (-sin theta, cos theta) beta``. A barrier must be a function
  of the state, so h2 uses the drift part only (``L_f h1 + dh1/dt``), i.e. the
  robot's velocity along its body axis; the beta term of h1' is dropped. Then
  ``Lg h2`` has both columns (v enters w; theta, x, y are driven by beta).

Gradients (analytic, composed from the point's Jacobians Jp = dp/dx and
Jq = dq/dx; M is constant in x and, as in :mod:`ellipse`, in t):

``dh2/dx = -2 [(M w)^T Jp + (M d)^T Jq] - 2 kappa (M d)^T Jp``
``dh2/dt =  2 [(M w) . c' + (M d) . c''] + 2 kappa (M d) . c'``

``inside`` flags ``h1 < 0`` (the point inside the inflated ellipse), not h2 < 0.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.barriers.barrier import Barrier
from c3bf_mj.barriers.ellipse import EllipseCBF
from c3bf_mj.sums import matmul


class HOCBF(Barrier):
    """HOCBF rows ``h2' + gamma h2 >= 0``, one per obstacle.

    ``robot_radius``, ``margin`` (m) and ``point`` define h1 as in
    :class:`EllipseCBF`; ``kappa`` (1/s) is the gain inside h2; ``gamma`` (1/s)
    the gain of the row.
    """

    def __init__(self, robot_radius: float, margin: float, gamma: float, kappa: float, point: str = "axle"):
        if not kappa > 0.0:
            raise ValueError(f"hocbf_kappa must be > 0 1/s, got {kappa}")
        self.h1 = EllipseCBF(robot_radius, margin, gamma=kappa, point=point)
        self.gamma = float(gamma)
        self.kappa = float(kappa)

    @property
    def robot_radius(self) -> float:
        return self.h1.robot_radius

    @property
    def margin(self) -> float:
        return self.h1.margin

    @property
    def point(self) -> str:
        return self.h1.point

    def value_and_gradient(self, model, x, t, obstacles):
        _, M, Md, h1, (_, Jp, q, Jq) = self.h1.terms(model, x, obstacles)
        return _second_order(M, Md, h1, Jp, q, Jq, obstacles, self.kappa)


class SlipHOCBF(HOCBF):
    """The paper's HOCBF for the bicycle: ``h2 = h1' + kappa h1`` with h1' along the model *including*
    the slip, ``h1' = 2 (M d) . (c' - v (cos th, sin th) - v beta (-sin th, cos th))``
    (`eq:hocbf` on the bicycle; the paper defines h2 this way and omits the proof of Table I's verdict).

    beta is an input, so this h2 is a function of the state *and* of the slip applied; here beta is
    the slip currently held (rad, ``beta``: the last applied input, a zero-order hold), a parameter of
    the barrier, and the row ``h2' + gamma h2 >= 0`` is taken with beta held (beta' = 0). With
    ``beta = 0`` it equals :class:`HOCBF` (the drift-only form this harness runs). Bicycle only.
    """

    def __init__(self, robot_radius: float, margin: float, gamma: float, kappa: float, beta: float = 0.0):
        super().__init__(robot_radius, margin, gamma, kappa, point="axle")
        self.beta = float(beta)

    def value_and_gradient(self, model, x, t, obstacles):
        if not model.slip_input:
            raise TypeError("SlipHOCBF is the bicycle's HOCBF")
        _, M, Md, h1, (_, Jp, q, Jq) = self.h1.terms(model, x, obstacles)
        th, v, b = x[2], x[3], self.beta
        n = np.array([-np.sin(th), np.cos(th)])
        q = q + v * b * n  # the CoM's velocity with the slip held
        Jq = Jq.copy()
        Jq[:, 2] += v * b * np.array([-np.cos(th), -np.sin(th)])
        Jq[:, 3] += b * n
        return _second_order(M, Md, h1, Jp, q, Jq, obstacles, self.kappa)


def _second_order(M, Md, h1, Jp, q, Jq, obstacles, kappa):
    """(h2, dh2/dx, dh2/dt, h1 < 0) of ``h2 = h1' + kappa h1`` from h1's terms: M (k, 2, 2), Md (k, 2),
    h1 (k,), the point's Jacobian Jp (2, n), its drift velocity q (k, 2) and dq/dx Jq (k, 2, n)."""
    w = obstacles.cd - q  # (k, 2) obstacle velocity relative to the point's drift velocity
    Mw = np.einsum("kij,kj->ki", M, w)
    h2 = 2.0 * np.einsum("ki,ki->k", Md, w) + kappa * h1
    dh_dx = -2.0 * (matmul(Mw, Jp) + matmul(Md, Jq)) - 2.0 * kappa * matmul(Md, Jp)
    dh_dt = 2.0 * (np.einsum("ki,ki->k", Mw, obstacles.cd) + np.einsum("ki,ki->k", Md, obstacles.cdd))
    dh_dt = dh_dt + 2.0 * kappa * np.einsum("ki,ki->k", Md, obstacles.cd)
    return h2, dh_dx, dh_dt, h1 < 0.0
