"""The ellipse CBF (`eqn:Ellipse-CBF`), the first baseline of the paper's Table I.

``h = ((c - p) . e1 / A1)^2 + ((c - p) . e2 / A2)^2 - 1 = d^T M d - 1``

with ``d = c - p(x)`` the obstacle centre seen from the robot's point p, e1, e2
the obstacle's axes (e1 at the obstacle's yaw), and
``M = R diag(1/A1^2, 1/A2^2) R^T``. ``h >= 0`` outside the ellipse.

Which point p. The paper writes the ellipse in the robot's position
``(x_p, y_p)``: the axle centre for the acceleration-controlled unicycle, the
centre of mass for the bicycle. This module uses the same points
(``point="axle"``, the default): for the unicycle the state's own (x, y), not the
C3BF's apex at distance l ahead of the axle; for the bicycle and the point mass
``model.reference_point``, which already is (x, y). The choice matters only for
the HOCBF built on this h (``hocbf.py``): with the axle point ``h1'`` has no
omega in it, so h2 loses steering exactly as Table I says; with the offset apex
``h1'`` would contain ``l omega`` and h2 would steer. For the ellipse CBF
itself, ``Lg h`` on the unicycle is identically zero for *any* point that
depends on the pose (x, y, theta) only, because the inputs (a, alpha) act on
(v, omega): the paper's "not a valid CBF" does not depend on l.
``point="reference"`` selects ``model.reference_point`` for every model
(the unicycle's offset apex), for experiments.

Radii. ``A_i = obstacle semi-axis_i + robot_radius + margin`` (m), the ellipse
analogue of the C3BF's ``r = max(c1, c2) + robot_radius + margin``;
``robot_radius`` must cover the robot's footprint about the point p
(``baselines.make`` computes it about the axle for the unicycle). The inflated
ellipse slightly under-approximates the footprint-inflated obstacle (the
Minkowski sum of an ellipse and a disc is not an ellipse: for semi-axes
(0.4, 0.25) inflated by 0.6 m the sum pokes out by ~6 mm); the margin covers it.

Time. Obstacles move: ``dh/dt = 2 (M d) . c'``. The obstacle's yaw is taken as
constant in time (true for every motion in ``c3bf_mj.obstacles``: static and
constant-velocity obstacles keep their yaw, waypoint obstacles change it only
at the waypoints, where c' jumps anyway).

Inside (``h < 0``) the function stays finite and smooth; the row is flagged
``inside``.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.barriers.barrier import Barrier, ObstacleStates
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.sums import matmul

POINTS = ("axle", "reference")


def ellipse_point(model: ControlModel, x: np.ndarray, point: str = "axle"):
    """The robot's point for the ellipse and its drift velocity.

    Returns p (2,) m, dp/dx (2, n), q = dp/dx f(x) (2,) m/s, the point's velocity
    with zero input, and dq/dx (2, n). For the unicycle and the point mass that is
    the point's whole velocity (the inputs act on speeds only); for the bicycle the
    slip adds ``v (-sin theta, cos theta) beta`` (``dp/dx g`` has a beta column).
    """
    if point not in POINTS:
        raise ValueError(f"ellipse point must be one of {POINTS}, got {point!r}")
    if point == "axle":  # the body frame's origin: the unicycle's axle, the others' reference point
        return model.origin_point(x)
    p, Jp = model.reference_point(x)
    q, Jq = model.reference_velocity(x)  # == dp/dx f(x) for every model (tested)
    return p, Jp, q, Jq


def shape_matrices(obstacles: ObstacleStates, inflate: float) -> tuple[np.ndarray, np.ndarray]:
    """Inflated semi-axes A (k, 2) m and the quadratic forms M (k, 2, 2) 1/m^2."""
    k = obstacles.count
    axes = obstacles.axes if obstacles.axes is not None else np.repeat(obstacles.radius[:, None], 2, axis=1)
    yaw = obstacles.yaw if obstacles.yaw is not None else np.zeros(k)
    A = np.asarray(axes, dtype=float).reshape(k, 2) + inflate
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.empty((k, 2, 2))  # columns e1, e2
    R[:, 0, 0], R[:, 1, 0], R[:, 0, 1], R[:, 1, 1] = c, s, -s, c
    M = np.einsum("kij,kj,klj->kil", R, 1.0 / (A * A), R)
    return A, M


class EllipseCBF(Barrier):
    """Ellipse CBF rows, one per obstacle.

    ``robot_radius`` (m) covers the footprint about the chosen point; ``margin``
    (m) is added to both semi-axes; ``gamma`` (1/s) is the linear class-K gain of
    the row ``h' + gamma h >= 0``; ``point`` is ``"axle"`` (the paper's
    (x_p, y_p), default) or ``"reference"`` (the model's C3BF apex).
    """

    def __init__(self, robot_radius: float, margin: float, gamma: float, point: str = "axle"):
        if point not in POINTS:
            raise ValueError(f"ellipse point must be one of {POINTS}, got {point!r}")
        self.robot_radius = float(robot_radius)
        self.margin = float(margin)
        self.gamma = float(gamma)
        self.point = point

    @property
    def inflate(self) -> float:
        """What is added to each obstacle semi-axis, m."""
        return self.robot_radius + self.margin

    def terms(self, model, x, obstacles):
        """d (k, 2) = c - p, M (k, 2, 2), Md (k, 2), h (k,), and the point's
        (p, Jp, q, Jq) from :func:`ellipse_point`."""
        p, Jp, q, Jq = ellipse_point(model, x, self.point)
        _, M = shape_matrices(obstacles, self.inflate)
        d = obstacles.c - p
        Md = np.einsum("kij,kj->ki", M, d)
        h = np.einsum("ki,ki->k", d, Md) - 1.0
        return d, M, Md, h, (p, Jp, q, Jq)

    def value_and_gradient(self, model, x, t, obstacles):
        _, _, Md, h, (_, Jp, _, _) = self.terms(model, x, obstacles)
        dh_dx = matmul(-2.0 * Md, Jp)
        dh_dt = 2.0 * np.einsum("ki,ki->k", Md, obstacles.cd)
        return h, dh_dx, dh_dt, h < 0.0
