"""Low-level mappings: the filter's input u* -> actuator targets, one per robot kind (each
vehicle in ``c3bf_mj/vehicles/`` builds its own).

- ``SkidSteerDrive`` (unicycle, 4x4 UGV): target v and omega integrate the
  commanded (a, alpha); wheel speeds ``(v -+ omega * B / 2) / r`` with the
  effective track ``B = skid_factor * track`` calibrated on the model
  (wheels scrub in a turn, so the geometric track under-predicts the yaw rate).
- ``AckermannDrive`` (bicycle, 1/10 car): target speed integrates a; beta ->
  delta -> the exact Ackermann inner/outer angles; rear wheels through an
  electronic differential, ``v (1 -+ kappa T / 2) / r`` with ``kappa = tan(delta) / L``.
- ``ForceDrive`` (point mass): ``F = m a + c v`` per axis, c the slide damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from c3bf_mj.dynamics import Bicycle
from c3bf_mj.sums import matmul


def _actuator_ids(model, names):
    import mujoco

    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
    missing = [n for n, i in zip(names, ids) if i < 0]
    if missing:
        from c3bf_mj.errors import ModelError

        raise ModelError(f"model lacks actuators {missing}")
    return np.array(ids)


def _joint_qvel(model, name):
    import mujoco

    return model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]


def wheel_geometry(model, wheel_bodies, chassis="chassis"):
    """Wheel radius (m) from the first wheel's geom, and the wheel body positions (k, 3) in the chassis frame."""
    import mujoco

    bid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in wheel_bodies]
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    c = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, chassis)
    R, o = data.xmat[c].reshape(3, 3), data.xpos[c]
    pos = matmul(data.xpos[bid] - o, R)
    geom = int(np.flatnonzero(model.geom_bodyid == bid[0])[0])
    return float(model.geom_size[geom][0]), pos


@dataclass
class SkidSteerDrive:
    """Velocity targets for the four wheels (fl, fr, rl, rr).

    Feedforward through the calibrated effective track, plus an integral loop on
    the measured speed and yaw rate (gain ``ki``, 1/s) that removes what the
    constant skid factor leaves: the scrub depends on v and omega.
    """

    model: object
    v_range: tuple[float, float]
    omega_max: float
    skid_factor: float
    ki: float = 4.0
    v_cmd: float = 0.0
    omega_cmd: float = 0.0

    WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")

    def __post_init__(self):
        self.ids = _actuator_ids(self.model, self.WHEELS)
        self.radius, pos = wheel_geometry(self.model, self.WHEELS)
        self.track = float(pos[0, 1] - pos[1, 1])
        self.ctrl_lo, self.ctrl_hi = self.model.actuator_ctrlrange[self.ids].T
        self._ids, self._lo, self._hi = self.ids.tolist(), self.ctrl_lo.tolist(), self.ctrl_hi.tolist()
        self.err = (0.0, 0.0)  # the integrators of speed and yaw rate

    def reset(self, x0):
        self.v_cmd, self.omega_cmd = float(x0[3]), float(x0[4])
        self.err = (0.0, 0.0)

    def wheel_speeds(self, v: float, omega: float) -> np.ndarray:
        """Wheel angular speeds (rad/s), order fl, fr, rl, rr, for body v (m/s), omega (rad/s)."""
        half = 0.5 * self.skid_factor * self.track * omega
        left, right = (v - half) / self.radius, (v + half) / self.radius
        return np.array([left, right, left, right])

    def __call__(self, u, x_hat, dt, data):
        # in floats, operation for operation the array arithmetic it replaced (same numbers)
        lo, hi = self.v_range
        w_max, ki = self.omega_max, self.ki
        self.v_cmd = v_cmd = min(max(self.v_cmd + float(u[0]) * dt, lo), hi)
        self.omega_cmd = w_cmd = min(max(self.omega_cmd + float(u[1]) * dt, -w_max), w_max)
        e0, e1 = self.err
        e0, e1 = e0 + dt * (v_cmd - float(x_hat[3])), e1 + dt * (w_cmd - float(x_hat[4]))
        l0, l1 = 0.5 * (hi - lo) / ki, w_max / ki
        e0, e1 = min(max(e0, -l0), l0), min(max(e1, -l1), l1)
        self.err = (e0, e1)
        v, omega = v_cmd + ki * e0, w_cmd + ki * e1
        half = 0.5 * self.skid_factor * self.track * omega
        left, right = (v - half) / self.radius, (v + half) / self.radius
        ctrl = data.ctrl
        for j, val, a, b in zip(self._ids, (left, right, left, right), self._lo, self._hi):
            ctrl[j] = min(max(val, a), b)


@dataclass
class AckermannDrive:
    """Position targets for the steering hinges, velocity targets for the rear wheels."""

    model: object
    bicycle: Bicycle
    v_range: tuple[float, float]
    delta_max: float
    v_cmd: float = 0.0

    def __post_init__(self):
        self.steer = _actuator_ids(self.model, ("steer_fl", "steer_fr"))
        self.drive = _actuator_ids(self.model, ("wheel_rl", "wheel_rr"))
        self.radius, pos = wheel_geometry(self.model, ("wheel_rl", "wheel_rr"))
        self.track = float(pos[0, 1] - pos[1, 1])
        self.lo, self.hi = self.model.actuator_ctrlrange.T
        # (actuator id, low, high) of the steering hinges, then the wheels
        self._targets = [(j, float(self.lo[j]), float(self.hi[j])) for j in (*self.steer.tolist(), *self.drive.tolist())]

    def reset(self, x0):
        self.v_cmd = float(x0[3])

    def steering_angles(self, delta: float) -> tuple[float, float]:
        """Exact Ackermann angles (left, right) in rad for the bicycle angle delta."""
        L, half = self.bicycle.wheelbase, 0.5 * self.track
        t = np.tan(delta)
        return float(np.arctan(L * t / (L - half * t))), float(np.arctan(L * t / (L + half * t)))

    def __call__(self, u, x_hat, dt, data):
        # in floats, operation for operation the array arithmetic it replaced (numpy's tan and arctan)
        self.v_cmd = v_cmd = _clip(self.v_cmd + float(u[0]) * dt, *self.v_range)
        delta = _clip(float(self.bicycle.delta_from_beta(float(u[1]))), -self.delta_max, self.delta_max)
        left, right = self.steering_angles(delta)
        kappa = np.tan(delta) / self.bicycle.wheelbase
        half = 0.5 * self.track
        wheels = (1.0 - kappa * half) * v_cmd / self.radius, (1.0 + kappa * half) * v_cmd / self.radius
        ctrl = data.ctrl
        for (j, a, b), val in zip(self._targets, (left, right, *wheels)):
            ctrl[j] = _clip(float(val), a, b)


@dataclass
class ForceDrive:
    """Forces on the two slide joints."""

    model: object

    def __post_init__(self):
        import mujoco

        self.ids = _actuator_ids(self.model, ("force_x", "force_y"))
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "chassis")
        self.mass = float(self.model.body_subtreemass[body])
        self.damping = np.array([self.model.dof_damping[_joint_qvel(self.model, j)] for j in ("slide_x", "slide_y")])
        self.lo, self.hi = self.model.actuator_ctrlrange[self.ids].T
        self._targets = list(zip(self.ids.tolist(), self.damping.tolist(), self.lo.tolist(), self.hi.tolist()))

    def reset(self, x0):
        pass

    def __call__(self, u, x_hat, dt, data):
        # in floats, the array arithmetic it replaced: mass u + damping v, clipped as numpy clips
        ctrl = data.ctrl
        for (j, damping, lo, hi), a, v in zip(self._targets, (float(u[0]), float(u[1])), (float(x_hat[2]), float(x_hat[3]))):
            ctrl[j] = _clip(self.mass * a + damping * v, lo, hi)


def _clip(x: float, lo: float, hi: float) -> float:
    """numpy's ``clip`` of a float: the bound where they are equal (its sign of zero), NaN kept."""
    if x != x:
        return x
    x = x if x > lo else lo
    return x if x < hi else hi


def skid_factor_of(model) -> float:
    """The effective-track factor stored in the model (``c3bf_skid_factor``), 1.0 if absent."""
    for i in range(model.nnumeric):
        if model.numeric(i).name == "c3bf_skid_factor":
            return float(model.numeric(i).data[0])
    return 1.0
