"""The collision cone CBF (`eqn:CC-CBF`) for any model with a reference point.

``h = <p, v> + |v|_eps * sqrt(|p|^2 - r^2)`` with ``p = c - p_ref(x)`` and
``v = c' - v_ref(x)``: the relative velocity must point out of the cone of
half-angle phi, ``cos(phi) = sqrt(|p|^2 - r^2) / |p|``, that the circle of
radius r around the obstacle subtends at the reference point.

Smoothing: ``|v|_eps = sqrt(|v|^2 + eps^2)`` (eps = ``velocity_eps`` m/s), so h is
differentiable at v = 0. Inside the circle (``|p|^2 - r^2 < inside_eps^2``) the
square root is held at ``inside_eps`` (its gradient term is dropped): h stays
finite and the row is flagged ``inside``.

Inside the circle every direction of v is in the cone, and the held root
leaves ``h ~ <p, v>``, whose row only asks the closing speed to decay at rate
gamma: the robot coasts about v/gamma further. With ``inside="brake"`` (the
braking backup's companion) such a row is replaced by the closing-speed barrier

    h_in = <p, v> / |p|          (m/s; minus the closing speed, >= 0 when not closing)

with the gain ``inside_gamma`` (default 50/s, i.e. "now" at the control rate):
``dh_in/dt >= -inside_gamma h_in`` asks more deceleration of the closing speed
than the bounds give whenever the robot closes faster than a few cm/s, so the
QP's slack stage relaxes it by the least amount, i.e. it removes the closing
velocity as fast as the bounds allow (braking, or steering or reversing away),
and once ``h_in >= 0`` it keeps the robot from closing again: tangential
motion out of the circle stays free. ``inside="hold"`` is the paper's pure C3BF.
"""

from __future__ import annotations

import math
from operator import mul

import numpy as np

from c3bf_mj.barriers.barrier import Barrier, ObstacleStates
from c3bf_mj.sums import matmul


INSIDE_MODES = ("hold", "brake")
CONE_RADII = ("covering", "paper")


def robot_cone_radius(spec, mode: str = "covering") -> float:
    """What the cone's radius adds (m) to an obstacle's bounding radius for robot ``spec``.

    ``covering``: the radius about the reference point (the apex) that covers the whole
    footprint (never optimistic); ``paper``: w/2 with w the footprint's largest dimension,
    the paper's ``r = max(c1, c2) + w/2`` (`Fig:Construction of Collision Cone`), which
    leaves corners outside the circle when the apex is off the footprint's centre.
    """
    if mode == "covering":
        return spec.robot_radius
    if mode == "paper":
        v = spec.footprint.vertices
        return float(np.max(v.max(axis=0) - v.min(axis=0)) / 2.0 + spec.footprint.radius)
    raise ValueError(f"cone radius must be one of {CONE_RADII}, got {mode!r}")


class CollisionCone(Barrier):
    """C3BF rows, one per obstacle.

    ``robot_radius`` (m) covers the robot's footprint about its reference point;
    ``margin`` (m) is added to every obstacle's bounding radius.
    """

    def __init__(
        self,
        robot_radius: float,
        margin: float,
        gamma: float,
        velocity_eps: float = 1e-3,
        inside_eps: float = 1e-3,
        inside: str = "hold",
        inside_gamma: float = 50.0,
    ):
        if inside not in INSIDE_MODES:
            raise ValueError(f"inside must be one of {INSIDE_MODES}, got {inside!r}")
        self.inside, self.inside_gamma = inside, float(inside_gamma)
        self.robot_radius = float(robot_radius)
        self.margin = float(margin)
        self.gamma = float(gamma)
        if not (velocity_eps >= 0 and inside_eps > 0):  # eps = 0 is the unsmoothed norm (tests only)
            raise ValueError(f"need velocity_eps >= 0 and inside_eps > 0, got {velocity_eps}, {inside_eps}")
        self.velocity_eps = float(velocity_eps)
        self.inside_eps = float(inside_eps)

    def radius(self, obstacles: ObstacleStates) -> np.ndarray:
        """Cone radius r (k,) m: obstacle bounding circle + robot radius + margin."""
        return self.radius_of(obstacles.radius)

    def cone_radius(self, obstacles: ObstacleStates) -> np.ndarray:
        return self.radius(obstacles)

    def radius_of(self, bounding_radius):
        """Cone radius (m) for an obstacle of this bounding radius (m)."""
        return bounding_radius + self.robot_radius + self.margin

    def value_and_gradient(self, model, x, t, obstacles):
        p_ref, Jp = model.reference_point(x)
        v_ref, Jv = model.reference_velocity(x)
        p = obstacles.c - p_ref  # (k, 2)
        v = obstacles.cd - v_ref
        r = self.radius(obstacles)
        s2 = np.einsum("ij,ij->i", p, p) - r * r
        inside = s2 < self.inside_eps**2
        root = np.sqrt(np.where(inside, self.inside_eps**2, s2))
        nv = np.sqrt(np.einsum("ij,ij->i", v, v) + self.velocity_eps**2)
        h = np.einsum("ij,ij->i", p, v) + nv * root
        # dh/dp and dh/dv of the relative quantities, (k, 2)
        d_root = np.where(inside, 0.0, nv / root)[:, None] * p
        dh_dp = v + d_root
        dh_dv = p + (root / nv)[:, None] * v
        dh_dx = -matmul(dh_dp, Jp) - matmul(dh_dv, Jv)
        dh_dt = np.einsum("ij,ij->i", dh_dp, obstacles.cd) + np.einsum("ij,ij->i", dh_dv, obstacles.cdd)
        return h, dh_dx, dh_dt, inside

    def rows_from(self, model, x, obstacles, h, dh_dx, dh_dt, inside):
        rows = super().rows_from(model, x, obstacles, h, dh_dx, dh_dt, inside)
        if self.inside == "hold" or not rows.inside.any():
            return rows
        h, dh_dx, dh_dt = self.closing_speed(model, x, obstacles)
        inner = self.rows_from_gradient(model, x, h, dh_dx, dh_dt, self.inside_gamma, rows.inside)
        keep = ~rows.inside[:, None]
        return type(rows)(
            np.where(rows.inside, inner.h, rows.h),
            np.where(rows.inside, inner.lf, rows.lf),
            np.where(keep, rows.lg, inner.lg),
            np.where(rows.inside, inner.gamma, rows.gamma),
            rows.inside,
            rows.level,
        )

    def scalar_terms(self, model, kin, obstacles, index=None):
        """``value_and_gradient`` + ``rows_from_gradient`` in floats: (h, lf, lg, inside) per obstacle
        (to rounding: the runner decides with these whether the QP may bind, and sends those ticks
        through the arrays)."""
        (px, py), (Jp0, Jp1), (vx, vy), (Jv0, Jv1), f, g = kin.p, kin.Jp, kin.v, kin.Jv, kin.f, kin.g
        ie2, ve2, rr, mg = self.inside_eps**2, self.velocity_eps**2, self.robot_radius, self.margin
        C, CD, CDD, RAD = obstacles.scalar
        # dh/dx = -(dh/dp Jp) - (dh/dv Jv), so lf and lg need only Jp, Jv projected on f and g
        # (once per tick; the rounding differs from the arrays' by ~1e-16, see scalar_terms)
        P = [(sum(map(mul, Jp0, col)), sum(map(mul, Jp1, col)), sum(map(mul, Jv0, col)), sum(map(mul, Jv1, col)))
             for col in (f, *g)]
        (pf0, pf1, vf0, vf1), G = P[0], P[1:]
        count = obstacles.count if index is None else len(index)
        if count > self.MANY:
            return self._scalar_terms_arrays(kin, obstacles, index, (pf0, pf1, vf0, vf1), G)
        out = []
        for i in range(len(C)) if index is None else index:
            (cx, cy), (dx, dy), (ax, ay) = C[i], CD[i], CDD[i]
            h, lf, dp0, dp1, dv0, dv1, inside = cone_terms(px, py, vx, vy, pf0, pf1, vf0, vf1, cx, cy, dx, dy, ax, ay,
                                                           RAD[i] + rr + mg, ie2, ve2)
            out.append((h, lf, tuple(cone_lg(dp0, dp1, dv0, dv1, *col) for col in G), inside))
        return out

    #: past this many obstacles ``scalar_terms`` runs on arrays (the same operations in the same
    #: order, elementwise: the same floats)
    MANY = 16

    def _scalar_terms_arrays(self, kin, obstacles, index, pf, G):
        """``scalar_terms``' loop over obstacles as numpy elementwise operations."""
        (px, py), (vx, vy) = kin.p, kin.v
        pf0, pf1, vf0, vf1 = pf
        ie2, ve2 = self.inside_eps**2, self.velocity_eps**2
        pick = slice(None) if index is None else np.asarray(index, dtype=int)
        c, cd, cdd, rad = obstacles.c[pick], obstacles.cd[pick], obstacles.cdd[pick], obstacles.radius[pick]
        cx, cy, dx, dy, ax, ay = c[:, 0], c[:, 1], cd[:, 0], cd[:, 1], cdd[:, 0], cdd[:, 1]
        p0, p1, v0, v1 = cx - px, cy - py, dx - vx, dy - vy
        r = rad + self.robot_radius + self.margin
        s2 = p0 * p0 + p1 * p1 - r * r
        inside = s2 < ie2
        root = np.sqrt(np.where(inside, ie2, s2))
        nv = np.sqrt(v0 * v0 + v1 * v1 + ve2)
        h = p0 * v0 + p1 * v1 + nv * root
        k = np.where(inside, 0.0, nv / root)
        q = root / nv
        dp0, dp1, dv0, dv1 = v0 + k * p0, v1 + k * p1, p0 + q * v0, p1 + q * v1
        lf = -(dp0 * pf0 + dp1 * pf1) - (dv0 * vf0 + dv1 * vf1) + (dp0 * dx + dp1 * dy + (dv0 * ax + dv1 * ay))
        lg = [(-(dp0 * a + dp1 * b) - (dv0 * cc + dv1 * d)).tolist() for a, b, cc, d in G]
        return list(zip(h.tolist(), lf.tolist(), zip(*lg), inside.tolist()))

    def scalar_rows(self, model, kin, obstacles, terms, index):
        rows = super().scalar_rows(model, kin, obstacles, terms, index)
        if self.inside == "hold":
            return rows
        for j, i in enumerate(index):
            if terms[j][3]:  # the closing-speed row replaces the held cone row
                h, lf, lg = self._closing_speed_scalar(kin, obstacles, i)
                rows[j] = (h, lf, lg, self.inside_gamma, True, self.level)
        return rows

    @staticmethod
    def _closing_speed_scalar(kin, obstacles, i):
        """``closing_speed`` of obstacle i in floats: (h_in, lf, lg)."""
        C, CD, CDD, _ = obstacles.scalar
        (cx, cy), (dx, dy), (ax, ay) = C[i], CD[i], CDD[i]
        (px, py), (Jp0, Jp1), (vx, vy), (Jv0, Jv1) = kin.p, kin.Jp, kin.v, kin.Jv
        h, dp0, dp1, dv0, dv1 = closing_speed_terms(px, py, vx, vy, cx, cy, dx, dy)
        dh = [-(dp0 * a + dp1 * b) - (dv0 * c + dv1 * d) for a, b, c, d in zip(Jp0, Jp1, Jv0, Jv1)]
        lf = sum(map(mul, dh, kin.f)) + (dp0 * dx + dp1 * dy + (dv0 * ax + dv1 * ay))
        return h, lf, tuple(sum(map(mul, dh, col)) for col in kin.g)

    @staticmethod
    def closing_speed(model, x, obstacles):
        """h_in = <p, v>/|p| (k,) m/s, dh_in/dx (k, n), dh_in/dt (k,)."""
        p_ref, Jp = model.reference_point(x)
        v_ref, Jv = model.reference_velocity(x)
        p = obstacles.c - p_ref
        v = obstacles.cd - v_ref
        norm = np.maximum(np.sqrt(np.einsum("ij,ij->i", p, p)), 1e-9)
        pv = np.einsum("ij,ij->i", p, v)
        h = pv / norm
        dh_dp = v / norm[:, None] - (pv / norm**3)[:, None] * p
        dh_dv = p / norm[:, None]
        dh_dx = -matmul(dh_dp, Jp) - matmul(dh_dv, Jv)
        dh_dt = np.einsum("ij,ij->i", dh_dp, obstacles.cd) + np.einsum("ij,ij->i", dh_dv, obstacles.cdd)
        return h, dh_dx, dh_dt


# -- one obstacle's terms in plain floats (only ``math``): the scalar path above and ``row_kernel``
# (compiled) run these same functions, so both give the same numbers
def cone_terms(px, py, vx, vy, pf0, pf1, vf0, vf1, cx, cy, dx, dy, ax, ay, r, ie2, ve2):
    """The cone of one obstacle (centre c, velocity d, acceleration a; cone radius r m) seen from
    the reference point p with velocity v: (h, lf, dh/dp (2), dh/dv (2), inside), where
    (pf0, pf1, vf0, vf1) are dp/dx f and dv/dx f; ``cone_lg`` gives each input column's Lg h."""
    p0, p1, v0, v1 = cx - px, cy - py, dx - vx, dy - vy
    s2 = p0 * p0 + p1 * p1 - r * r
    inside = s2 < ie2
    root = math.sqrt(ie2 if inside else s2)
    nv = math.sqrt(v0 * v0 + v1 * v1 + ve2)
    h = p0 * v0 + p1 * v1 + nv * root
    k = 0.0 if inside else nv / root
    q = root / nv
    dp0, dp1, dv0, dv1 = v0 + k * p0, v1 + k * p1, p0 + q * v0, p1 + q * v1
    lf = -(dp0 * pf0 + dp1 * pf1) - (dv0 * vf0 + dv1 * vf1) + (dp0 * dx + dp1 * dy + (dv0 * ax + dv1 * ay))
    return h, lf, dp0, dp1, dv0, dv1, inside


def cone_lg(dp0, dp1, dv0, dv1, a, b, c, d):
    """Lg h of one input column from ``cone_terms``' dh/dp, dh/dv and the column's projections
    (a, b, c, d) = (dp/dx g, dv/dx g) (a column of dh/dx = -(dh/dp Jp) - (dh/dv Jv))."""
    return -(dp0 * a + dp1 * b) - (dv0 * c + dv1 * d)


def closing_speed_terms(px, py, vx, vy, cx, cy, dx, dy):
    """``CollisionCone.closing_speed`` of one obstacle: (h_in, dh/dp (2), dh/dv (2))."""
    p0, p1, v0, v1 = cx - px, cy - py, dx - vx, dy - vy
    norm = math.sqrt(p0 * p0 + p1 * p1)
    norm = 1e-9 if 1e-9 > norm else norm  # max(norm, 1e-9) as Python's
    pv = p0 * v0 + p1 * v1
    k = pv / math.pow(norm, 3.0)  # = norm**3 in Python; compiled, ** 3 would be two products
    return pv / norm, v0 / norm - k * p0, v1 / norm - k * p1, p0 / norm, p1 / norm
