"""Obstacle tracking: a constant-velocity Kalman filter per obstacle.

Measurements of each obstacle's centre are taken every ``1/rate_hz`` s
(at t_j = j / rate_hz), with Gaussian noise of ``position_std`` m per axis,
lost with probability ``dropout``, and reach the filter ``latency`` s after
they were taken. At a control tick t the filter folds in every measurement
that has arrived (t_j + latency <= t), in the order taken, then predicts to t.

Model: state (c_x, c_y, c'_x, c'_y), c'' white noise of ``accel_std`` m/s^2
(the continuous white-noise acceleration model), measurement H = [I 0].
Initialised from the first detection: position = the measurement, velocity 0
with a standard deviation of ``V0_STD`` (so the second detection sets it).
The obstacle is unknown (adds no row) until its first measurement arrives.
Shape, size and orientation are taken as known; c'' is reported as 0.
"""

from __future__ import annotations

import math

import numpy as np

from c3bf_mj.barriers import ObstacleStates
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.sums import matmul, matvec

V0_STD = 3.0  # m/s, prior on the velocity at the first detection
MIN_STD = 1e-6  # m, measurement noise floor so the update stays well posed with position_std = 0


class ConstantVelocityKalman:
    """One obstacle's filter. ``s`` (4,) state, ``P`` (4, 4) covariance, ``t`` (s) its time."""

    def __init__(self, z: np.ndarray, t: float, position_std: float, accel_std: float):
        self.r2 = max(position_std, MIN_STD) ** 2
        self.q2 = accel_std**2
        self.s = np.array([z[0], z[1], 0.0, 0.0])
        self.P = np.diag([self.r2, self.r2, V0_STD**2, V0_STD**2])
        self.t = float(t)

    def predicted(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """State (4,) and covariance (4, 4) predicted to t >= self.t."""
        d = t - self.t
        if d <= 0.0:
            return self.s.copy(), self.P.copy()
        F = np.eye(4)
        F[0, 2] = F[1, 3] = d
        q = self.q2
        Q = np.zeros((4, 4))
        Q[0, 0] = Q[1, 1] = q * d**3 / 3.0
        Q[0, 2] = Q[2, 0] = Q[1, 3] = Q[3, 1] = q * d**2 / 2.0
        Q[2, 2] = Q[3, 3] = q * d
        return matvec(F, self.s), matmul(matmul(F, self.P), F.T) + Q

    def update(self, z: np.ndarray, t: float) -> None:
        """Fold in a position measurement z (2,) taken at t >= self.t."""
        s, P = self.predicted(t)
        S = P[:2, :2] + self.r2 * np.eye(2)
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        K = matmul(P[:, :2], np.array([[S[1, 1], -S[0, 1]], [-S[1, 0], S[0, 0]]]) / det)  # P H^T S^-1
        self.s = s + matvec(K, z - s[:2])
        IKH = np.eye(4)
        IKH[:, :2] -= K  # I - K H, H = [I 0]
        self.P = matmul(IKH, P)
        self.P = 0.5 * (self.P + self.P.T)
        self.t = float(t)


class ObstaclePerceiver:
    """The obstacles as the filter sees them at each control tick.

    ``spec`` is the scenario's ``perception.obstacles`` section; ``seed`` seeds the
    measurement noise and dropouts (one stream per obstacle). ``ground_truth``
    returns the field's exact states.
    """

    def __init__(self, field: ObstacleField, spec, seed: int):
        self.field, self.spec = field, spec
        self.tracking = spec.type == "tracker"
        k = len(field)
        self._filters: list[ConstantVelocityKalman | None] = [None] * k
        self._next = [0] * k  # index j of the next measurement to take
        self._rngs = [np.random.default_rng([seed, 7919, i]) for i in range(k)]
        self.sigma = np.zeros(k)  # m, position standard deviation of each estimate
        self.known = np.ones(k, dtype=bool) if not self.tracking else np.zeros(k, dtype=bool)

    def __call__(self, t: float) -> ObstacleStates:
        truth = self.field.states(t)
        if not self.tracking:
            return truth
        k = len(self.field)
        c, cd = np.zeros((k, 2)), np.zeros((k, 2))
        period, lat = 1.0 / self.spec.rate_hz, self.spec.latency
        for i in range(k):
            while True:
                tj = self._next[i] * period
                if tj + lat > t + 1e-12:
                    break
                self._next[i] += 1
                rng = self._rngs[i]
                noise = rng.standard_normal(2) * self.spec.position_std
                if rng.random() < self.spec.dropout:
                    continue
                z = self.field.obstacles[i].motion.state(tj)[0] + noise
                f = self._filters[i]
                if f is None:
                    self._filters[i] = ConstantVelocityKalman(z, tj, self.spec.position_std, self.spec.accel_std)
                else:
                    f.update(z, tj)
            f = self._filters[i]
            if f is None:
                c[i] = truth.c[i]  # placeholder: unknown obstacles add no row
                self.known[i], self.sigma[i] = False, 0.0
                continue
            s, P = f.predicted(t)
            c[i], cd[i] = s[:2], s[2:]
            self.known[i] = True
            self.sigma[i] = _largest_std(P)
        cdd = np.zeros((k, 2))
        for a in (c, cd, cdd):  # read-only, as the field's own states
            a.setflags(write=False)
        return ObstacleStates(c, cd, cdd, truth.radius, truth.axes, truth.yaw)


def _largest_std(P: np.ndarray) -> float:
    """sqrt of the largest eigenvalue of the position block P[:2, :2] (symmetric), in floats."""
    a, b, c = float(P[0, 0]), float(P[0, 1]), float(P[1, 1])
    half = 0.5 * (a - c)
    return math.sqrt(max(0.5 * (a + c) + math.sqrt(half * half + b * b), 0.0))
