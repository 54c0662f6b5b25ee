"""A cubic spline through waypoints, parametrised by arc length."""

from __future__ import annotations

import numpy as np


class CubicPath:
    """Cubic spline x(s), y(s) through points (N, 2) m, sampled every ``ds`` m.

    ``xy`` (S, 2), ``heading`` (S,) rad and ``s`` (S,) m hold the samples.
    """

    def __init__(self, points, ds: float = 0.01):
        from scipy.interpolate import CubicSpline  # 0.4 s to import: only where a path is followed

        pts = np.asarray(points, dtype=float)
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        spline = CubicSpline(chord, pts, axis=0, bc_type="natural")
        s = np.linspace(0.0, chord[-1], max(int(np.ceil(chord[-1] / ds)) + 1, 2))
        self.xy = spline(s)
        d = spline(s, 1)
        self.heading = np.arctan2(d[:, 1], d[:, 0])
        self.s = s

    def nearest(self, p: np.ndarray, hint: int | None = None, window: int = 300) -> int:
        """Index of the sample nearest to p (2,), searched near ``hint`` when given."""
        lo, hi = (0, len(self.s)) if hint is None else (max(hint - 30, 0), min(hint + window, len(self.s)))
        d2 = np.sum((self.xy[lo:hi] - p) ** 2, axis=1)
        return lo + int(np.argmin(d2))
