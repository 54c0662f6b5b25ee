"""Obstacle shapes and motions: each obstacle gives c(t), c'(t), c''(t) and a pose.

Shapes: ``Circle(radius)`` and ``Ellipse(c1, c2)`` (semi-axes, m). Motions:
``Static``, ``ConstantVelocity``, ``Waypoints`` (piecewise linear in time, held at
the ends). An ellipse is oriented along its velocity unless an orientation is
given; a static one without orientation lies along x.
"""

from __future__ import annotations

import bisect
import functools
from abc import ABC, abstractmethod
from dataclasses import dataclass

import math

import numpy as np

from c3bf_mj.barriers import ObstacleStates
from c3bf_mj.geometry import circle_polygon, ellipse_polygon, point_distances, signed_distance, transform

#: sides of the polygon circumscribing an ellipse (the plants' obstacle outline)
POLYGON_SIDES = 64


@dataclass(frozen=True)
class Circle:
    radius: float
    height: float = 1.0

    @property
    def bounding_radius(self) -> float:
        return self.radius


@dataclass(frozen=True)
class Ellipse:
    c1: float
    c2: float
    height: float = 1.0

    @property
    def bounding_radius(self) -> float:
        return max(self.c1, self.c2)


@functools.lru_cache(maxsize=4096)
def outline(shape: Circle | Ellipse) -> tuple[np.ndarray, float]:
    """The rounded polygon the plants collide with, in the shape's frame: a circle is
    its centre (1, 2) and radius, an ellipse its circumscribing 64-gon and radius 0.
    Read-only and made once per shape (the guard builds a field of the sensed obstacles a tick)."""
    poly, r = (np.zeros((1, 2)), shape.radius) if isinstance(shape, Circle) else (
        ellipse_polygon(shape.c1, shape.c2, POLYGON_SIDES), 0.0)
    poly.setflags(write=False)
    return poly, r


def outline_polygon(shape: Circle | Ellipse, circle_n: int = 48) -> np.ndarray:
    """The outline (P, 2) m to draw, in the shape's frame: a circle's inscribed
    ``circle_n``-gon, an ellipse's circumscribing 64-gon (the one the plants collide with)."""
    if isinstance(shape, Circle):
        return circle_polygon(shape.radius, circle_n)
    return outline(shape)[0]


class Motion(ABC):
    @abstractmethod
    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centre (2,) m, velocity (2,) m/s, acceleration (2,) m/s^2 at time t (s)."""

    def centre(self, t: float) -> tuple[float, float]:
        """The centre (m) of ``state(t)`` as floats."""
        x, y = self.state(t)[0].tolist()
        return x, y

    def heading(self, t: float) -> float | None:
        """Direction of travel (rad) at t, or None when the obstacle has never moved."""
        return None

    @property
    def still_after(self) -> float:
        """Time (s) from which the obstacle no longer moves (inf if it never stops)."""
        return 0.0


@dataclass(frozen=True)
class Static(Motion):
    position: tuple[float, float]

    def state(self, t):
        return np.array(self.position, dtype=float), np.zeros(2), np.zeros(2)


@dataclass(frozen=True)
class ConstantVelocity(Motion):
    position: tuple[float, float]
    velocity: tuple[float, float]

    def state(self, t):
        v = np.array(self.velocity, dtype=float)
        return np.array(self.position, dtype=float) + v * t, v, np.zeros(2)

    def heading(self, t):
        vx, vy = self.velocity
        return float(np.arctan2(vy, vx)) if (vx or vy) else None

    @property
    def still_after(self):
        return np.inf if any(self.velocity) else 0.0


@dataclass(frozen=True)
class Waypoints(Motion):
    """points: ((t, x, y), ...) with strictly increasing t; held before the first and after the last."""

    points: tuple[tuple[float, float, float], ...]

    @functools.cached_property
    def _times(self) -> list[float]:
        return [float(p[0]) for p in self.points]

    @functools.cached_property
    def _turns(self) -> tuple[list[float], list[float]]:
        """(start time, heading) of each segment that moves, in time order (made once)."""
        pts = np.asarray(self.points, dtype=float)
        d = np.diff(pts[:, 1:], axis=0)
        moving = np.flatnonzero(np.any(d != 0.0, axis=1))
        return [float(pts[j, 0]) for j in moving], [float(np.arctan2(d[j, 1], d[j, 0])) for j in moving]

    def _segment(self, t: float) -> int | None:
        ts = self._times
        if t < ts[0] or t >= ts[-1]:
            return None
        return bisect.bisect_right(ts, t) - 1

    def state(self, t):
        c, i = np.array(self.centre(t)), self._segment(t)
        if i is None:
            return c, np.zeros(2), np.zeros(2)
        (t0, x0, y0), (t1, x1, y1) = (tuple(map(float, p)) for p in self.points[i:i + 2])
        return c, np.array([x1 - x0, y1 - y0]) / (t1 - t0), np.zeros(2)

    def centre(self, t: float) -> tuple[float, float]:
        """The centre (m) at t: held before the first point and after the last, on the segment
        between (``x0 + (x1 - x0) / (t1 - t0) (t - t0)``) otherwise."""
        i = self._segment(t)
        if i is None:
            end = self.points[0] if t < self._times[0] else self.points[-1]
            return float(end[1]), float(end[2])
        (t0, x0, y0), (t1, x1, y1) = (tuple(map(float, p)) for p in self.points[i:i + 2])
        dt, s = t1 - t0, t - t0
        return x0 + (x1 - x0) / dt * s, y0 + (y1 - y0) / dt * s

    @property
    def still_after(self):
        return float(self.points[-1][0])

    def heading(self, t):
        """The heading (rad) of the last moving segment begun by t, None before the first."""
        starts, headings = self._turns
        j = bisect.bisect_right(starts, t) - 1
        return None if j < 0 else headings[j]


@dataclass(frozen=True)
class Obstacle:
    name: str
    shape: Circle | Ellipse
    motion: Motion
    orientation: float | None = None  # rad; None: along the velocity

    def yaw(self, t: float) -> float:
        """Orientation of the shape's first axis (rad) at t."""
        if self.orientation is not None:
            return self.orientation
        heading = self.motion.heading(t)
        return 0.0 if heading is None else heading

    @property
    def is_static(self) -> bool:
        return isinstance(self.motion, Static)


class ObstacleField:
    """All obstacles of a scene; ``states(t)`` stacks them for the barriers.

    Static and constant-velocity obstacles are evaluated as arrays; the last
    instant asked for is cached, since the loop asks for it several times.
    """

    def __init__(self, obstacles: list[Obstacle]):
        self.obstacles = list(obstacles)
        k = len(self.obstacles)
        self.radius = np.array([o.shape.bounding_radius for o in self.obstacles], dtype=float)
        self.axes = np.array(
            [(o.shape.radius,) * 2 if isinstance(o.shape, Circle) else (o.shape.c1, o.shape.c2) for o in self.obstacles],
            dtype=float,
        ).reshape(-1, 2)
        self._c0, self._v = np.zeros((k, 2)), np.zeros((k, 2))
        self._other = []  # indices evaluated one by one (waypoints)
        for i, o in enumerate(self.obstacles):
            if isinstance(o.motion, Static):
                self._c0[i] = o.motion.position
            elif isinstance(o.motion, ConstantVelocity):
                self._c0[i], self._v[i] = o.motion.position, o.motion.velocity
            else:
                self._other.append(i)
        self._fixed_yaw = not self._other
        for a in (self._c0, self._v):  # read-only from here: ``linear_motion`` hands them out
            a.setflags(write=False)
        #: True when no obstacle's yaw changes with time (no waypoint motions)
        self.fixed_yaw = self._fixed_yaw
        self._yaw0 = np.array([o.yaw(0.0) for o in self.obstacles], dtype=float)
        self.moving = np.array([not o.is_static for o in self.obstacles], dtype=bool)
        self._outlines = [outline(o.shape) for o in self.obstacles]
        self._discs = np.array([isinstance(o.shape, Circle) for o in self.obstacles], dtype=bool)
        self._all_circles = bool(self._discs.all())
        self._cache: tuple[float, ObstacleStates] | None = None
        self._prev: tuple[float, ObstacleStates] | None = None  # the one before (a look-ahead does not evict t)
        # without waypoint motions only the centres change with t: the rest is shared, read-only
        self._zeros, self._yaw_ro = np.zeros((k, 2)), self._yaw0.copy()
        for a in (self._zeros, self._yaw_ro):
            a.setflags(write=False)
        #: every obstacle static: ``states`` is the same at every t (computed once, read-only)
        self._still = not self.moving.any()

    def __len__(self) -> int:
        return len(self.obstacles)

    def linear_motion(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(c0, v) (k, 2): every centre is ``c0 + v t`` (static or constant-velocity obstacles,
        read-only arrays), else None."""
        if self._other:
            return None
        return self._c0, self._v

    def moving_until(self) -> float:
        """Time (s) after which no obstacle moves (inf if one never stops)."""
        return max((o.motion.still_after for o in self.obstacles), default=0.0)

    def states(self, t: float) -> ObstacleStates:
        """The obstacles at t (s); every array read-only (cached, and handed to every caller at t)."""
        for hit in (self._cache, self._prev):
            if hit is not None and (hit[0] == t or self._still):
                return hit[1]
        c = self._v * t
        c += self._c0  # = c0 + v t (one array fewer)
        if self._other:
            cd, cdd = self._v.copy(), np.zeros_like(self._v)
            for i in self._other:
                c[i], cd[i], cdd[i] = self.obstacles[i].motion.state(t)
            out = ObstacleStates(c, cd, cdd, self.radius, self.axes, self.yaws(t))
            for a in (cd, cdd, out.yaw):
                a.setflags(write=False)
        else:
            out = ObstacleStates(c, self._v, self._zeros, self.radius, self.axes, self._yaw_ro)
        c.setflags(write=False)
        self._prev, self._cache = self._cache, (t, out)
        return out

    def centres(self, ts) -> np.ndarray:
        """Centres (T, k, 2) m at the times ts (T,) s: ``states(t).c`` for each t, in one go."""
        ts = np.asarray(ts, dtype=float).reshape(-1)
        c = self._c0[None] + self._v[None] * ts[:, None, None]
        for i in self._other:
            for j, t in enumerate(ts.tolist()):
                c[j, i] = self.obstacles[i].motion.state(t)[0]
        return c

    def clearances(self, footprint, pose: tuple[float, float, float], t: float) -> np.ndarray:
        """Signed distance (k,) m from ``footprint`` (``vertices`` (P, 2) m and ``radius`` m
        in the body frame) posed at (x, y, yaw) to each obstacle's outline at t.

        A box or disc footprint takes closed forms in floats (box to point; GJK with O(1)
        support functions to an ellipse's polygon; compiled in ``clearance_kernel``); where those
        meet an overlap, or for any other footprint, the polygon distance of ``geometry`` (the
        reference) decides."""
        box = _footprint_box(footprint)
        if box is None:
            return self.polygon_clearances(footprint, pose, t)
        (lo0, lo1), (hi0, hi1) = box
        x, y, yaw = pose = (float(pose[0]), float(pose[1]), float(pose[2]))
        fr = float(footprint.radius)
        st = self.states(t)
        disc = lo0 == hi0 and lo1 == hi1
        if not (disc and self._all_circles):
            global _box_clearances
            if _box_clearances is None:  # Numba loads with the first run, not with the CLI
                from c3bf_mj.clearance_kernel import box_clearances as _box_clearances
            # NaN for an overlap (the reference decides) and for a disc's circles (just below)
            out = np.empty(len(self.obstacles))
            missing = _box_clearances(out, (lo0, lo1, hi0, hi1, x, y, yaw), fr, st.c, st.yaw, *self._closed_form)
        if disc:  # a disc's circles in plain floats: CPython's hypot, which compiled code does not have
            cs, sn = math.cos(yaw), math.sin(yaw)
            sx, sy = lo0 * cs - lo1 * sn + x, lo0 * sn + lo1 * cs + y  # the disc's centre (box_support)
            values = []
            for o, (cx, cy) in zip(self.obstacles, st.c.tolist()):
                gap = math.hypot(cx - sx, cy - sy) if isinstance(o.shape, Circle) else math.nan
                # (polygon_distance calls nearly coincident points 0: the reference decides those)
                values.append(gap - o.shape.radius - fr if gap > 1e-6 else math.nan)
            if self._all_circles:
                out, missing = np.array(values), sum(map(math.isnan, values))
            else:
                out = np.where(self._discs, values, out)
                missing = int(np.isnan(out).sum())
        if missing:  # an overlap, or touching: the reference
            robot = transform(footprint.vertices, *pose)
            for i in np.flatnonzero(np.isnan(out)).tolist():
                poly, r = self._outlines[i]
                out[i] = signed_distance(robot, fr, transform(poly, *st.c[i].tolist(), float(st.yaw[i])), r)
        return out

    @functools.cached_property
    def _closed_form(self) -> tuple:
        """``clearance_kernel.box_clearances``' shape arrays: circle (k,) bool, radius, c1, c2 (k,) m,
        the ellipses' polygons (k, P, 2) m and their vertex counts (k,)."""
        k = len(self.obstacles)
        size = max((len(poly) for poly, _ in self._outlines), default=1)
        vertices, counts = np.zeros((k, size, 2)), np.zeros(k, dtype=np.int64)
        for i, (poly, _) in enumerate(self._outlines):
            vertices[i, :len(poly)], counts[i] = poly, len(poly)
        shape = lambda name: np.array([getattr(o.shape, name, 0.0) for o in self.obstacles], dtype=float)  # noqa: E731
        return self._discs.copy(), shape("radius"), shape("c1"), shape("c2"), vertices, counts

    def polygon_clearances(self, footprint, pose: tuple[float, float, float], t: float) -> np.ndarray:
        """``clearances`` by the polygon distance of ``geometry`` for every obstacle (the reference)."""
        robot = transform(footprint.vertices, *pose)
        centres = self.states(t).c
        out = np.empty(len(self.obstacles))
        if self._discs.any():  # circles: one vectorised call
            out[self._discs] = point_distances(robot, footprint.radius, centres[self._discs], self.radius[self._discs])
        if not self._discs.all():
            yaws = self.yaws(t)
            for i in np.flatnonzero(~self._discs):
                poly, r = self._outlines[i]
                out[i] = signed_distance(robot, footprint.radius, transform(poly, *centres[i], yaws[i]), r)
        return out

    def yaws(self, t: float) -> np.ndarray:
        if self._fixed_yaw:
            return self._yaw0.copy()
        return np.array([o.yaw(t) for o in self.obstacles], dtype=float)


def _footprint_box(footprint) -> tuple[tuple, tuple] | None:
    """(lo, hi) of a footprint that is an axis-aligned rectangle (4 vertices) or one point
    (lo = hi), else None."""
    key = id(footprint)
    hit = _BOXES.get(key)
    if hit is None or hit[0] is not footprint:
        v = np.asarray(footprint.vertices, dtype=float)
        lo, hi = v.min(axis=0), v.max(axis=0)
        corners = {(a, b) for a in (lo[0], hi[0]) for b in (lo[1], hi[1])}
        ok = len(v) == 1 or (len(v) == 4 and {tuple(p) for p in v.tolist()} == corners)
        hit = (footprint, (tuple(lo.tolist()), tuple(hi.tolist())) if ok else None)
        _BOXES[key] = hit
    return hit[1]


_BOXES: dict = {}
_box_clearances = None  # clearance_kernel.box_clearances, once loaded
