"""The braking backup: stopping stays possible before the real footprints touch.

Per obstacle, with the robot's footprint a box ``[lo, hi]`` in its body frame
grown by ``rho_r`` (a disc for the puck: lo = hi) and the obstacle its bounding
circle of radius ``rho_o`` (exact for a circle, conservative for an ellipse):

    d   = |c_b - clip(c_b, lo, hi)| - rho_o - rho_r - margin     (m)
    s   = <n, v_t>                                              (m/s)
    h_b = d - sigma(s) * (|v_t|_eps / (2 a_b) + tau)             (m)

``c_b = R(theta)^T (c - p)`` is the obstacle centre in the body frame, ``n`` the
unit normal from the footprint's closest point towards the obstacle, ``v_t`` the
robot's translational velocity, ``a_b`` the deceleration the input bounds give,
``tau`` one control period (the input is held for a tick) and
``sigma(s) = (s + sqrt(s^2 + eps^2)) / 2`` a smooth ``max(s, 0)``.

Why this distance: a robot braking at ``a_b`` along its velocity travels
``|v|^2 / (2 a_b)``, of which ``s |v| / (2 a_b)`` is along n (s = |v| cos psi).
So ``h_b >= 0`` says "braking now stops before contact", and the row
``dh_b/dx (f + g u) + dh_b/dt + gamma h_b >= 0`` keeps it so: full braking
gives ``dh_b/dt ~ 0`` at ``h_b = 0`` (exactly for a point heading straight at
the obstacle). The obstacle's own velocity enters through ``dh_b/dt``
(``d`` changes as it moves) but not through ``s``: a lead vehicle may stop at
any time, and what the robot can guarantee is its own stop. An obstacle that
drives into a stopped robot is not avoidable by braking (the run's outcome says
``struck``).

Gradients are exact (envelope theorem for ``d``; ``dn`` from the box's clipped
axes), checked against finite differences in the tests. These rows are level 1:
the QP relaxes the cone rows before it relaxes these.
"""

from __future__ import annotations

import math
from operator import mul

import numpy as np

from c3bf_mj.barriers.barrier import Barrier, ObstacleStates
from c3bf_mj.sums import dot, left, matmul, matvec

_J = np.array([[0.0, -1.0], [1.0, 0.0]])  # d/dtheta R(theta) = J R(theta)
_I2 = np.eye(2)[None]  # (1, 2, 2)


class BrakingBackup(Barrier):
    """Braking-distance rows, one per obstacle (level 1).

    ``box`` (lo (2,), hi (2,)) m and ``rho_r`` m: the footprint in the body
    frame; ``decel`` m/s^2: the braking deceleration a_b; ``margin`` m: kept
    between the footprints at rest; ``reaction`` s: tau; ``gamma`` 1/s.
    """

    level = 1

    def __init__(self, box, rho_r: float, decel: float, margin: float, gamma: float, reaction: float,
                 velocity_eps: float = 1e-3):
        lo, hi = (np.asarray(b, dtype=float) for b in box)
        if not (decel > 0 and gamma > 0 and reaction >= 0 and margin >= 0 and np.all(lo <= hi)):
            raise ValueError(f"bad braking backup: box={box}, decel={decel}, gamma={gamma}, reaction={reaction}")
        self.lo, self.hi, self.rho_r = lo, hi, float(rho_r)
        self.decel, self.margin, self.gamma = float(decel), float(margin), float(gamma)
        self.reaction, self.eps = float(reaction), float(velocity_eps)

    def value_and_gradient(self, model, x, t, obstacles: ObstacleStates):
        n_x = model.n
        px, py, th = model.pose(x)
        c_th, s_th = np.cos(th), np.sin(th)
        R = np.array([[c_th, -s_th], [s_th, c_th]])
        ti = model.theta_index
        v_t, Jv = model.translational_velocity(x)  # (2,), (2, n)

        rel = obstacles.c - np.array([px, py])  # (k, 2) world, c - p
        cb = matmul(rel, R)  # (k, 2) body frame: R^T (c - p)
        qb = np.clip(cb, self.lo, self.hi)
        eb = cb - qb
        rho = np.linalg.norm(eb, axis=1)
        inside = rho <= 1e-12
        safe = np.maximum(rho, 1e-300)
        inv_rho, nb, gap = 1.0 / safe, eb / safe[:, None], rho
        if inside.any():  # inside the box (contact already): the nearest face's outward normal and minus its depth
            depth = np.minimum(cb - self.lo, self.hi - cb)  # (k, 2)
            face = np.argmin(depth, axis=1)
            rows = np.arange(cb.shape[0])
            sign = np.where(cb[rows, face] - self.lo[face] < self.hi[face] - cb[rows, face], -1.0, 1.0)
            nb_in = np.zeros_like(cb)
            nb_in[rows, face] = sign
            nb = np.where(inside[:, None], nb_in, nb)
            gap = np.where(inside, -depth.min(axis=1), rho)
            inv_rho = np.where(inside, 0.0, inv_rho)
        d = gap - obstacles.radius - self.rho_r - self.margin

        n = matmul(nb, R.T)  # (k, 2) world
        # dn_b/dc_b = (I - n_b n_b^T) D / rho, D = diag(clipped axes); zero inside the box
        clipped = (np.abs(eb) > 0.0).astype(float)  # (k, 2)
        Nb = (_I2 - nb[:, :, None] * nb[:, None, :]) * clipped[:, None, :] * inv_rho[:, None, None]
        Nw = matmul(left(R, Nb), R.T)  # (k, 2, 2): dn/dc; dn/dp = -Nw
        dcb_dth = matmul(-matmul(rel, _J.T), R)  # (k, 2): -R^T J (c - p)
        Nb_dcb = Nb[:, :, 0] * dcb_dth[:, 0:1] + Nb[:, :, 1] * dcb_dth[:, 1:2]  # (k, 2): Nb dcb/dth
        dn_dth = matmul(n, _J.T) + matmul(Nb_dcb, R.T)  # J n + R Nb dcb/dth

        s = matvec(n, v_t)
        root = np.sqrt(s * s + self.eps**2)
        sig, dsig = 0.5 * (s + root), 0.5 * (1.0 + s / root)
        w = np.sqrt(dot(v_t, v_t) + self.eps**2)
        stop = w / (2.0 * self.decel) + self.reaction
        h = d - sig * stop

        # gradients with respect to c (k, 2), then x (k, n)
        dd_dc = n
        ds_dc = v_t[0] * Nw[:, 0, :] + v_t[1] * Nw[:, 1, :]  # v_t^T dn/dc
        dh_dc = dd_dc - (dsig * stop)[:, None] * ds_dc
        dh_dx = np.zeros((obstacles.count, n_x))
        dh_dx[:, 0:2] = -dh_dc  # d/dp = -d/dc for both d and n
        if ti is not None:
            dd_dth = -(n[:, 1] * rel[:, 0] - n[:, 0] * rel[:, 1])  # -n^T J (c - p)
            ds_dth = matvec(dn_dth, v_t)
            dh_dx[:, ti] += dd_dth - dsig * stop * ds_dth
        ds_dx_v = matmul(n, Jv)  # (k, n): n^T dv_t/dx
        dw_dx = matmul(v_t, Jv) / w  # (n,)
        dh_dx -= (dsig * stop)[:, None] * ds_dx_v + (sig / (2.0 * self.decel))[:, None] * dw_dx[None, :]
        wi = model.yaw_rate_index
        if wi is not None:  # the yaw rate is a state: a turning robot swings its corners on before it stops turning
            om = x[wi]
            Jr = matmul(rel, _J.T)  # (k, 2): J (c - p)
            g_th = -(n[:, 0] * Jr[:, 0] + n[:, 1] * Jr[:, 1])  # dd/dtheta
            dg_dc = -(Nw[:, 0, :] * Jr[:, 0:1] + Nw[:, 1, :] * Jr[:, 1:2]) + matmul(n, _J.T)  # (k, 2)
            dg_dth = -(dn_dth[:, 0] * Jr[:, 0] + dn_dth[:, 1] * Jr[:, 1])
            sr = -g_th * om
            root_r = np.sqrt(sr * sr + self.eps**2)
            sig_r, dsig_r = 0.5 * (sr + root_r), 0.5 * (1.0 + sr / root_r)
            w_om = np.sqrt(om * om + self.eps**2)
            stop_r = w_om / (2.0 * model.yaw_braking) + self.reaction
            h = h - sig_r * stop_r
            dhr_dc = (dsig_r * stop_r * -om)[:, None] * dg_dc
            dh_dc = dh_dc - dhr_dc
            dh_dx[:, 0:2] += dhr_dc
            dh_dx[:, ti] -= dsig_r * stop_r * -om * dg_dth
            dh_dx[:, wi] -= dsig_r * stop_r * -g_th + sig_r * (om / w_om) / (2.0 * model.yaw_braking)
        dh_dt = dh_dc[:, 0] * obstacles.cd[:, 0] + dh_dc[:, 1] * obstacles.cd[:, 1]
        return h, dh_dx, dh_dt, inside

    def scalar_terms(self, model, kin, obstacles, index=None):
        """``value_and_gradient`` + ``rows_from_gradient`` in floats: (h, lf, lg, inside) per obstacle."""
        px, py, th = kin.pose
        c, s = math.cos(th), math.sin(th)
        (vt0, vt1), (Jv0, Jv1), f, g, x = kin.vt, kin.Jvt, kin.f, kin.g, kin.x
        lo0, lo1 = self.lo.tolist()
        hi0, hi1 = self.hi.tolist()
        eps2, decel, tau = self.eps**2, self.decel, self.reaction
        ti, wi = model.theta_index, model.yaw_rate_index
        w = math.sqrt(vt0 * vt0 + vt1 * vt1 + eps2)
        stop = w / (2.0 * decel) + tau
        dw = [(vt0 * a + vt1 * b) / w for a, b in zip(Jv0, Jv1)]  # dw/dx (n,)
        om = w_om = yb = stop_r = 0.0
        if wi is not None:
            om = x[wi]
            w_om = math.sqrt(om * om + eps2)
            yb = model.yaw_braking
            stop_r = w_om / (2.0 * yb) + tau
        # dh/dx is sparse (x, y, theta, omega) plus a multiple of (n Jv) and of dw/dx: lf and lg need
        # only those projected on f and each column of g (once per tick; to rounding, as the cone's)
        cols = (f, *g)
        proj = [(sum(map(mul, Jv0, col)), sum(map(mul, Jv1, col)), sum(map(mul, dw, col)), col[0], col[1],
                 0.0 if ti is None else col[ti], 0.0 if wi is None else col[wi]) for col in cols]
        C, CD, _, RAD = obstacles.scalar
        params = (lo0, lo1, hi0, hi1, self.rho_r, self.margin, vt0, vt1, eps2, stop, decel, ti is not None,
                  wi is not None, om, w_om, yb, stop_r)
        out = []
        for i in range(len(C)) if index is None else index:
            (cx, cy), (dx, dy) = C[i], CD[i]
            h, s0, s1, s_th, s_om, ks, kw, n0, n1, hc0, hc1, inside = braking_terms(c, s, px, py, cx, cy, RAD[i],
                                                                                   *params)
            lfg = [braking_column(s0, s1, s_th, s_om, ks, kw, n0, n1, *col) for col in proj]
            out.append((h, lfg[0] + (hc0 * dx + hc1 * dy), tuple(lfg[1:]), inside))
        return out


# -- one obstacle's terms in plain floats (only ``math``): ``scalar_terms`` above and ``row_kernel``
# (compiled) run this same function, so both give the same numbers
def braking_terms(c, s, px, py, cx, cy, rad, lo0, lo1, hi0, hi1, rho_r, margin, vt0, vt1, eps2, stop, decel, has_th, has_om,
                  om, w_om, yb, stop_r):
    """The backup's terms of one obstacle (centre c, bounding radius rad m) for a robot at (px, py)
    with heading (cos, sin) = (c, s), footprint box [lo, hi] grown by rho_r, kept ``margin`` away (m), and
    translational velocity vt; ``stop`` = |v_t|_eps / (2 a_b) + tau (s); with the yaw rate om a state
    (has_om), w_om = |om|_eps, yb the yaw braking and stop_r its stop (s).

    Returns (h, the sparse part of dh/dx (x, y, theta, omega), ks, kw, n (2), dh/dc (2), inside):
    dh/dx = sparse - ks n^T Jvt - kw dw/dx, which ``braking_column`` projects on f or an input column."""
    r0, r1 = cx - px, cy - py  # rel = c - p
    b0, b1 = r0 * c + r1 * s, -r0 * s + r1 * c  # R^T rel
    # min and max spelt out as Python's (the first of equals: the compiled code keeps signed zeros)
    q0 = lo0 if lo0 > b0 else b0
    q1 = lo1 if lo1 > b1 else b1
    e0, e1 = b0 - (hi0 if hi0 < q0 else q0), b1 - (hi1 if hi1 < q1 else q1)
    rho = math.sqrt(e0 * e0 + e1 * e1)
    inside = rho <= 1e-12
    if inside:
        d0, d1 = b0 - lo0, b1 - lo1
        d0 = hi0 - b0 if hi0 - b0 < d0 else d0
        d1 = hi1 - b1 if hi1 - b1 < d1 else d1
        if d0 <= d1:
            nb0, nb1, gap = (-1.0 if b0 - lo0 < hi0 - b0 else 1.0), 0.0, -d0
        else:
            nb0, nb1, gap = 0.0, (-1.0 if b1 - lo1 < hi1 - b1 else 1.0), -d1
        N00 = N01 = N10 = N11 = 0.0
    else:
        q = 1e-300 if 1e-300 > rho else rho
        nb0, nb1, gap = e0 / q, e1 / q, rho
        k0 = (1.0 if abs(e0) > 0.0 else 0.0) * (1.0 / q)
        k1 = (1.0 if abs(e1) > 0.0 else 0.0) * (1.0 / q)
        # Nb = (I - nb nb^T) diag(clipped) / rho
        N00, N01 = (1.0 - nb0 * nb0) * k0, (0.0 - nb0 * nb1) * k1
        N10, N11 = (0.0 - nb1 * nb0) * k0, (1.0 - nb1 * nb1) * k1
    d = gap - rad - rho_r - margin
    n0, n1 = nb0 * c - nb1 * s, nb0 * s + nb1 * c  # R nb
    # Nw = R Nb R^T
    A00, A01 = c * N00 - s * N10, c * N01 - s * N11
    A10, A11 = s * N00 + c * N10, s * N01 + c * N11
    W00, W01 = A00 * c - A01 * s, A00 * s + A01 * c
    W10, W11 = A10 * c - A11 * s, A10 * s + A11 * c
    j0, j1 = -r1, r0  # J rel
    db0, db1 = -(j0 * c + j1 * s), -(-j0 * s + j1 * c)  # dcb/dth = -R^T J rel
    m0, m1 = N00 * db0 + N01 * db1, N10 * db0 + N11 * db1
    dn0, dn1 = -n1 + (c * m0 - s * m1), n0 + (s * m0 + c * m1)  # J n + R Nb dcb/dth
    sp = n0 * vt0 + n1 * vt1
    root = math.sqrt(sp * sp + eps2)
    sig, dsig = 0.5 * (sp + root), 0.5 * (1.0 + sp / root)
    h = d - sig * stop
    ds0, ds1 = vt0 * W00 + vt1 * W10, vt0 * W01 + vt1 * W11  # v_t^T dn/dc
    ks = dsig * stop
    hc0, hc1 = n0 - ks * ds0, n1 - ks * ds1  # dh/dc
    s0, s1, s_th, s_om = -hc0, -hc1, 0.0, 0.0  # the sparse part of dh/dx
    if has_th:
        dd_dth = -(n0 * j0 + n1 * j1)
        ds_dth = dn0 * vt0 + dn1 * vt1
        s_th = dd_dth - ks * ds_dth
    kw = sig / (2.0 * decel)
    if has_om:
        g_th = -(n0 * j0 + n1 * j1)
        gc0 = -(W00 * j0 + W10 * j1) + -n1
        gc1 = -(W01 * j0 + W11 * j1) + n0
        g_dth = -(dn0 * j0 + dn1 * j1)
        sr = -g_th * om
        root_r = math.sqrt(sr * sr + eps2)
        sig_r, dsig_r = 0.5 * (sr + root_r), 0.5 * (1.0 + sr / root_r)
        h = h - sig_r * stop_r
        kr = dsig_r * stop_r * -om
        hr0, hr1 = kr * gc0, kr * gc1
        hc0, hc1 = hc0 - hr0, hc1 - hr1
        s0, s1 = s0 + hr0, s1 + hr1
        s_th -= kr * g_dth
        s_om -= dsig_r * stop_r * -g_th + sig_r * (om / w_om) / (2.0 * yb)
    return h, s0, s1, s_th, s_om, ks, kw, n0, n1, hc0, hc1, inside


def braking_column(s0, s1, s_th, s_om, ks, kw, n0, n1, a, b, z, c0, c1, c_th, c_om):
    """dh/dx col from ``braking_terms``' parts, for a column (f or one of g) given by its projections
    (a, b, z) = (Jvt0 col, Jvt1 col, dw/dx col) and its entries (c0, c1, c_th, c_om) at x, y, theta,
    omega (0 where the state has none)."""
    return s0 * c0 + s1 * c1 + s_th * c_th + s_om * c_om - (ks * (n0 * a + n1 * b) + kw * z)
