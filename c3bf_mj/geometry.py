"""Signed distance between rounded convex polygons in the plane.

A shape is a convex polygon (P, 2) in counter-clockwise order, or a single
point (1, 2), grown by a radius: a rectangle is 4 vertices and radius 0, a
disc is 1 vertex and its radius. Ellipses are represented by the polygon
circumscribing them (``ellipse_polygon``), so distances to them are slightly
conservative (by at most ``c * (1/cos(pi/N) - 1)``).
"""

from __future__ import annotations

import math

import numpy as np

from c3bf_mj.sums import matmul, norm


def rectangle(x_min: float, x_max: float, y_min: float, y_max: float) -> np.ndarray:
    """Corners (4, 2), counter-clockwise."""
    return np.array([[x_min, y_min], [x_max, y_min], [x_max, y_max], [x_min, y_max]], dtype=float)


def circle_polygon(radius: float, n: int = 48) -> np.ndarray:
    """n-gon (n, 2) inscribed in the circle of ``radius`` about the origin, from angle 0."""
    a = np.arange(n) * 2.0 * np.pi / n
    return radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def ellipse_polygon(c1: float, c2: float, n: int = 64) -> np.ndarray:
    """N-gon (n, 2) circumscribing the ellipse of semi-axes c1 (along x), c2."""
    phi = (np.arange(n) + 0.5) * 2.0 * np.pi / n
    grow = 1.0 / np.cos(np.pi / n)
    return np.stack([c1 * grow * np.cos(phi), c2 * grow * np.sin(phi)], axis=1)


def transform(points: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    """Points (P, 2) from a body frame posed at (x, y, yaw) into the world."""
    c, s = np.cos(yaw), np.sin(yaw)
    return matmul(points, np.array([[c, s], [-s, c]])) + np.array([x, y])


def _edges(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return poly, np.roll(poly, -1, axis=0)


def _normals(poly: np.ndarray) -> np.ndarray:
    if len(poly) < 3:
        return np.zeros((0, 2))
    a, b = _edges(poly)
    d = b - a
    n = np.stack([d[:, 1], -d[:, 0]], axis=1)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (P, S) from points p (P, 2) to segments a-b (S, 2)."""
    ab = b - a
    ap = p[:, None, :] - a[None, :, :]
    t = np.clip(np.einsum("psk,sk->ps", ap, ab) / np.maximum(np.einsum("sk,sk->s", ab, ab), 1e-300), 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None, :] - closest, axis=2)


def polygon_distance(A: np.ndarray, B: np.ndarray) -> float:
    """Signed distance (m) between convex polygons or points A and B: positive
    gap when apart, minus the penetration depth when they overlap."""
    axes = np.vstack([_normals(A), _normals(B)])
    if len(axes):
        pa, pb = matmul(A, axes.T), matmul(B, axes.T)
        overlap = np.minimum(pa.max(0) - pb.min(0), pb.max(0) - pa.min(0))
        if np.all(overlap >= 0.0):
            return -float(overlap.min())
    elif np.allclose(A, B):
        return 0.0
    best = np.inf
    if len(B) >= 2:
        best = min(best, float(_point_segment_distance(A, *_edges(B)).min()))
    if len(A) >= 2:
        best = min(best, float(_point_segment_distance(B, *_edges(A)).min()))
    if not np.isfinite(best):
        best = norm(A[0] - B[0])
    return best


def signed_distance(A: np.ndarray, ra: float, B: np.ndarray, rb: float) -> float:
    """Signed distance (m) between rounded shapes (A, ra) and (B, rb)."""
    return polygon_distance(A, B) - ra - rb


def point_distances(A: np.ndarray, ra: float, points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """``signed_distance(A, ra, point_k, radii_k)`` (K,) m for K discs (centres (K, 2), radii (K,)) at once,
    by the same arithmetic as ``polygon_distance`` (a disc is a polygon of one point)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.empty(points.shape[0])
    if len(A) >= 3:
        axes = _normals(A)
        pa, pb = matmul(A, axes.T), matmul(points, axes.T)  # (P, S), (K, S)
        overlap = np.minimum(pa.max(0) - pb, pb - pa.min(0))
        inside = np.all(overlap >= 0.0, axis=1)
        out[inside] = -overlap[inside].min(axis=1)
        if (~inside).any():
            out[~inside] = _point_segment_distance(points[~inside], *_edges(A)).min(axis=1)
    elif len(A) == 2:
        out[:] = _point_segment_distance(points, *_edges(A)).min(axis=1)
    else:
        gap = np.linalg.norm(points - A[0], axis=1)
        out[:] = np.where(np.all(np.isclose(points, A[0]), axis=1), 0.0, gap)
    return out - ra - radii


# -- closed forms in plain floats (the kinematic plant's clearance every tick): only ``math`` and
# indexing, no closures, so ``clearance_kernel`` compiles these same functions. A posed box is
# (lo0, lo1, hi0, hi1, x, y, cos yaw, sin yaw) in its body frame; min and max are spelt out as
# Python's (the first of equals), so compiled and interpreted give the same floats.
def box_point_distance(box, cx, cy):
    """Signed distance (m) from the posed ``box`` to the point (cx, cy): its distance outside,
    minus the depth to the nearest face inside."""
    lo0, lo1, hi0, hi1, x, y, cs, sn = box
    r0, r1 = cx - x, cy - y
    b0, b1 = r0 * cs + r1 * sn, -r0 * sn + r1 * cs
    q0 = lo0 if lo0 > b0 else b0
    q1 = lo1 if lo1 > b1 else b1
    e0, e1 = b0 - (hi0 if hi0 < q0 else q0), b1 - (hi1 if hi1 < q1 else q1)
    if e0 != 0.0 or e1 != 0.0:
        return math.sqrt(e0 * e0 + e1 * e1)
    depth = b0 - lo0
    for d in (hi0 - b0, b1 - lo1, hi1 - b1):
        depth = d if d < depth else depth
    return -depth


def box_support(box, dx, dy):
    """The posed ``box``'s farthest point (world) in the world direction (dx, dy)."""
    lo0, lo1, hi0, hi1, x, y, cs, sn = box
    px = hi0 if dx * cs + dy * sn > 0.0 else lo0
    py = hi1 if -dx * sn + dy * cs > 0.0 else lo1
    return px * cs - py * sn + x, px * sn + py * cs + y


def ellipse_polygon_support(vertices, c1, c2, X, Y, cs, sn, dx, dy):
    """The farthest point in direction (dx, dy) of the polygon ``vertices`` (n, 2) =
    ``ellipse_polygon(c1, c2, n)`` posed at (X, Y) with (cos, sin) of its yaw = (cs, sn), in O(1):
    vertex j is (A cos phi_j, B sin phi_j), phi_j = (j + 1/2) 2 pi / n, so the farthest one is the
    phi_j nearest atan2(B d_y', A d_x') (d' = d in the shape frame); its neighbours are checked too."""
    n = len(vertices)
    ex, ey = dx * cs + dy * sn, -dx * sn + dy * cs
    j0 = int(round(math.atan2(c2 * ey, c1 * ex) * (n / (2.0 * math.pi)) - 0.5))
    best, bx, by = -math.inf, 0.0, 0.0
    for j in (j0 - 1, j0, j0 + 1):
        vx, vy = vertices[j % n][0], vertices[j % n][1]
        val = vx * ex + vy * ey
        if val > best:
            best, bx, by = val, vx, vy
    return bx * cs - by * sn + X, bx * sn + by * cs + Y


def gjk_box_ellipse(box, vertices, c1, c2, X, Y, cs, sn, tol=1e-13):
    """Distance (m) between the posed ``box`` and the ellipse's polygon (``ellipse_polygon_support``'s
    arguments), by GJK on their Minkowski difference; NaN when they overlap (or touch). Converged
    when no support point gets closer than |v|^2 (1 - tol): the distance is exact to about tol |v|."""
    ax, ay = box_support(box, 1.0, 0.0)
    vx, vy = ax - X, ay - Y  # a point of A - B: the box's support point minus the ellipse's centre
    n, s0x, s0y, s1x, s1y = 1, vx, vy, 0.0, 0.0  # the simplex: its first n points s0, s1
    for _ in range(100):
        vv = vx * vx + vy * vy
        if vv <= 1e-24:
            return math.nan
        sa = box_support(box, -vx, -vy)
        sb = ellipse_polygon_support(vertices, c1, c2, X, Y, cs, sn, vx, vy)
        wx, wy = sa[0] - sb[0], sa[1] - sb[1]
        if vv - (vx * wx + vy * wy) <= tol * vv:
            return math.sqrt(vv)
        if n == 2:  # the triangle (s0, s1, w): keep its edge nearest the origin (w-s0, then w-s1), or overlap
            if _contains_origin(s0x, s0y, s1x, s1y, wx, wy):
                return math.nan
            d, vx, vy, code = _segment_closest(wx, wy, s0x, s0y)
            d_b, vbx, vby, code_b = _segment_closest(wx, wy, s1x, s1y)
            qx, qy = s0x, s0y
            if d_b < d:
                vx, vy, code, qx, qy = vbx, vby, code_b, s1x, s1y
            px, py = wx, wy
        else:
            px, py, qx, qy = s0x, s0y, wx, wy
            d, vx, vy, code = _segment_closest(px, py, qx, qy)
        # the simplex v depends on: [p], [q] or [p, q]
        n, s0x, s0y, s1x, s1y = (1, px, py, 0.0, 0.0) if code == 0 else (1, qx, qy, 0.0, 0.0) if code == 1 else (
            2, px, py, qx, qy)
    return math.sqrt(vx * vx + vy * vy)


def _segment_closest(px, py, qx, qy):
    """(|v|^2, v (2), code): v the point of [p, q] nearest 0, code which vertices it depends on:
    0 p, 1 q, 2 both."""
    dx, dy = qx - px, qy - py
    dd = dx * dx + dy * dy
    t = 0.0
    if not dd <= 0.0:
        t = -(px * dx + py * dy) / dd
        t = 0.0 if 0.0 > t else t
        t = 1.0 if 1.0 < t else t
    if t <= 0.0:
        return px * px + py * py, px, py, 0
    if t >= 1.0:
        return qx * qx + qy * qy, qx, qy, 1
    vx, vy = px + t * dx, py + t * dy
    return vx * vx + vy * vy, vx, vy, 2


def _contains_origin(ax, ay, bx, by, cx, cy) -> bool:
    d1 = (bx - ax) * (-ay) - (by - ay) * (-ax)
    d2 = (cx - bx) * (-by) - (cy - by) * (-bx)
    d3 = (ax - cx) * (-cy) - (ay - cy) * (-cx)
    return (d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0)
