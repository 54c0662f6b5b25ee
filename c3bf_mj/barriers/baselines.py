"""The filter types beside the C3BF: ``filter.type: ellipse | hocbf | dpcbf``.

``make(filter_spec, robot_spec)`` builds the barrier the runner turns into rows:

- ``ellipse``: :class:`~c3bf_mj.barriers.ellipse.EllipseCBF` at the paper's
  point (x_p, y_p) (the unicycle's axle centre, the bicycle's centre of mass),
  semi-axes ``obstacle semi-axis + robot radius + filter.margin``, row gain
  ``filter.gamma``;
- ``hocbf``: :class:`~c3bf_mj.barriers.hocbf.HOCBF`, ``h2 = h1' + kappa h1`` on
  that ellipse, ``kappa = filter.hocbf_kappa``, row gain ``filter.gamma``;
- ``dpcbf``: :class:`~c3bf_mj.barriers.dpcbf.DynamicParabolic` (Park, Kim et al.),
  at the C3BF's reference point with the C3BF's robot radius and margin, parabola
  parameters ``filter.dpcbf_k_lambda``, ``dpcbf_k_mu``, ``dpcbf_scale``, row gain
  ``filter.gamma``. Like the Table I baselines it runs without the braking backup.

The ellipse's robot radius covers the footprint about the ellipse's point (the axle
centre of the unicycle: 0.574 m for diff_drive_4x4, against 0.693 m about the
C3BF's apex 0.15 m ahead; the car's point is its centre of mass for both).
"""

from __future__ import annotations

from c3bf_mj.barriers.dpcbf import DynamicParabolic
from c3bf_mj.barriers.ellipse import EllipseCBF
from c3bf_mj.barriers.hocbf import HOCBF

BASELINES = ("ellipse", "hocbf", "dpcbf")


def ellipse_robot_radius(robot_spec) -> float:
    """Radius (m) about the ellipse's point (the vehicle's ``ellipse_offset``: body-frame
    origin for the unicycle's axle, the reference point otherwise) that covers the whole footprint."""
    return robot_spec.footprint.cover_radius(robot_spec.vehicle.ellipse_offset(robot_spec))


def make(filter_spec, robot_spec):
    """The barrier for ``filter_spec.type`` in ``BASELINES``; ValueError otherwise."""
    ftype = filter_spec.type
    if ftype == "dpcbf":
        f = filter_spec
        return DynamicParabolic(robot_spec.robot_radius, f.margin, f.gamma, f.dpcbf_k_lambda, f.dpcbf_k_mu, f.dpcbf_scale)
    radius = ellipse_robot_radius(robot_spec)
    if ftype == "ellipse":
        return EllipseCBF(radius, filter_spec.margin, filter_spec.gamma, point="axle")
    if ftype == "hocbf":
        return HOCBF(radius, filter_spec.margin, filter_spec.gamma, filter_spec.hocbf_kappa, point="axle")
    raise ValueError(f"filter.type {ftype!r} is not a baseline; valid: {', '.join(BASELINES)}")
