"""The Dynamic Parabolic CBF (DPCBF; Park, Kim, Panagou, arXiv 2510.01402).

In the line-of-sight (LoS) frame, whose first axis points from the robot's
reference point to the obstacle (``e = p/|p|``, ``e_perp = (-e_y, e_x)``), the
relative velocity ``v = c' - v_ref(x)`` has components

    v_x = <e, v>        (> 0: the obstacle recedes; -v_x is the closing speed)
    v_y = <e_perp, v>   (the sideways component)

and the safe set is the region on the receding side of a parabola,

    h = v_x + lambda * v_y^2 + mu >= 0,
    lambda = k_lambda * kappa * sqrt(|p|^2 - R^2) / |v|_eps      (s/m)
    mu     = k_mu     * kappa * sqrt(|p|^2 - R^2)                 (m/s)
    R      = scale * r,   kappa = sqrt(scale^2 - 1) / R           (1/m)

with r the C3BF's radius (obstacle bounding circle + robot radius +
``filter.margin``). The vertex ``-mu`` (the closing speed allowed head-on)
shrinks to 0 at the circle of radius R, and the curvature ``lambda`` grows with
distance and falls with relative speed: far away or slowly, a sideways relative
velocity makes any closing speed safe; close and fast, the parabola closes on
the LoS axis. Defaults are the paper's and the public code's
(``robots/kinematic_bicycle2D_dpcbf.py`` in tkkim-robot/safe_control):
k_lambda = 0.1, k_mu = 0.5, scale s = 1.05 (R = 1.05 r). kappa is the public
code's normalisation ``sqrt(s^2 - 1)/R``: at |p| = s R it makes
``kappa sqrt(|p|^2 - R^2) = s^2 - 1``.

Where it applies. The paper states and proves it for the kinematic bicycle,
with the reference point at the centre of mass and ``v_ref = v (cos th, sin th)``
(the same pair as this package's C3BF for the bicycle). h uses only the
reference point and its velocity, so it carries over unchanged to any model
whose ``reference_velocity`` is driven by the inputs at relative degree one:

- point mass: ``v_ref = (vx, vy)`` are states and ``(ax, ay)`` drive them, so
  ``Lg h = -dh/dv`` has full rank wherever ``dh/dv != 0`` (derived here, not in
  the paper);
- acceleration-controlled unicycle: with the C3BF's apex ``l`` ahead of the
  axle, ``v_ref = v (cos, sin) + l w (-sin, cos)`` holds both ``a`` (through v)
  and ``alpha`` (through w): ``Lg h = -dh/dv [e_th, l e_th_perp]``, steering
  included, exactly as for the C3BF (with l = 0 the alpha column would vanish).
  Derived here; the paper's validity proof (input constraints) is for the
  bicycle only.

Smoothing and the inside. ``|v|_eps = sqrt(|v|^2 + eps^2)`` (eps =
``velocity_eps`` m/s; the public code divides by |v| and fails at v = 0).
Inside the circle (``|p|^2 - R^2 < inside_eps^2``) the root is held at
``inside_eps`` (gradient dropped) and the row is flagged ``inside``, like the
public code's ``max(d, 1e-6)``: there h ~ v_x, the pure C3BF's behaviour. There
is no braking backup for this filter: it is the paper's pure DPCBF.

The public code's analytic gradient multiplies by k_lambda, k_mu but not by
kappa, so it differs from its own h by that factor; the gradient here is exact
and checked against finite differences (``tests/test_dpcbf.py``). Moving
obstacles: ``dh/dt = dh/dp . c' + dh/dv . c''``.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.barriers.barrier import Barrier, ObstacleStates
from c3bf_mj.sums import matmul

#: the paper's defaults (and the public code's)
K_LAMBDA, K_MU, SCALE = 0.1, 0.5, 1.05


class DynamicParabolic(Barrier):
    """DPCBF rows, one per obstacle.

    ``robot_radius`` (m) covers the footprint about the reference point,
    ``margin`` (m) is added to the obstacle's bounding radius, ``gamma`` (1/s)
    is the row's class-K gain; ``k_lambda``, ``k_mu`` (dimensionless, > 0) and
    ``scale`` (> 1) shape the parabola (module docstring).
    """

    def __init__(self, robot_radius: float, margin: float, gamma: float, k_lambda: float = K_LAMBDA,
                 k_mu: float = K_MU, scale: float = SCALE, velocity_eps: float = 1e-3, inside_eps: float = 1e-3):
        if not (k_lambda > 0 and k_mu > 0 and scale > 1 and gamma > 0 and inside_eps > 0 and velocity_eps >= 0):
            raise ValueError(f"bad DPCBF: need k_lambda > 0, k_mu > 0, scale > 1, gamma > 0; got k_lambda={k_lambda}, "
                             f"k_mu={k_mu}, scale={scale}, gamma={gamma}")
        self.robot_radius, self.margin, self.gamma = float(robot_radius), float(margin), float(gamma)
        self.k_lambda, self.k_mu, self.scale = float(k_lambda), float(k_mu), float(scale)
        self.velocity_eps, self.inside_eps = float(velocity_eps), float(inside_eps)

    def radius(self, obstacles: ObstacleStates) -> np.ndarray:
        """R (k,) m: scale x (obstacle bounding circle + robot radius + margin)."""
        return self.scale * (obstacles.radius + self.robot_radius + self.margin)

    def value_and_gradient(self, model, x, t, obstacles):
        p_ref, Jp = model.reference_point(x)
        v_ref, Jv = model.reference_velocity(x)
        p = obstacles.c - p_ref  # (k, 2)
        v = obstacles.cd - v_ref
        R = self.radius(obstacles)
        kappa = np.sqrt(self.scale**2 - 1.0) / R
        a, b = self.k_lambda * kappa, self.k_mu * kappa  # (k,)
        n = np.maximum(np.sqrt(np.einsum("ij,ij->i", p, p)), 1e-12)
        e = p / n[:, None]
        e_perp = np.stack([-e[:, 1], e[:, 0]], axis=1)
        vx = np.einsum("ij,ij->i", e, v)
        vy = np.einsum("ij,ij->i", e_perp, v)
        d = n * n - R * R
        inside = d < self.inside_eps**2
        q = np.sqrt(np.where(inside, self.inside_eps**2, d))
        w = np.sqrt(np.einsum("ij,ij->i", v, v) + self.velocity_eps**2)
        h = vx + a * q * vy * vy / w + b * q
        # d vx/dp = vy e_perp / n, d vy/dp = -vx e_perp / n, dq/dp = p / q (0 inside), dw/dv = v / w
        dq_dp = np.where(inside, 0.0, 1.0 / q)[:, None] * p
        dh_dp = ((vy - 2.0 * a * q * vy * vx / w) / n)[:, None] * e_perp + (a * vy * vy / w + b)[:, None] * dq_dp
        dh_dv = e + (2.0 * a * q * vy / w)[:, None] * e_perp - (a * q * vy * vy / w**3)[:, None] * v
        dh_dx = -matmul(dh_dp, Jp) - matmul(dh_dv, Jv)
        dh_dt = np.einsum("ij,ij->i", dh_dp, obstacles.cd) + np.einsum("ij,ij->i", dh_dv, obstacles.cdd)
        return h, dh_dx, dh_dt, inside
