"""The point mass: a puck on two slide joints (models/point_mass), state (x, y, vx, vy),
input (ax, ay); it has no heading (drawn at yaw 0)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import PointMass
from c3bf_mj.vehicles.base import Vehicle, frozen_array, joint_qposadr
from c3bf_mj.vehicles.registry import register_vehicle

SLIDES = ("slide_x", "slide_y")


class PointMassVehicle(Vehicle):
    kind = "point_mass"
    identity_root = frozen_array(np.zeros(2))
    mismatch_fields = ("mass_scale",)  # the puck never touches the floor, has no wheels nor steering

    def root_qposadr(self, model, chassis, robot):
        """The two slide joints' (along world x, y)."""
        return joint_qposadr(model, SLIDES, robot)

    def control_model(self, spec, heading=0.0):
        return PointMass(spec.u_min, spec.u_max, heading=heading)

    def state(self, x, y, theta, v, omega=0.0):
        return np.array([x, y, v * np.cos(theta), v * np.sin(theta)])

    def speed_limits(self, spec):
        return {2: spec.speed_range, 3: spec.speed_range}

    def pose(self, x):
        return float(x[0]), float(x[1]), 0.0

    def root_qpos_columns(self, spec):
        return np.array(spec.root_qposadr, dtype=int)

    def write_pose(self, q, spec, pose):
        q[spec.root_qposadr[0]], q[spec.root_qposadr[1]] = pose[0], pose[1]

    def read_pose(self, q, spec):
        return float(q[spec.root_qposadr[0]]), float(q[spec.root_qposadr[1]]), 0.0

    def root_transforms(self, root_q):
        """Translation only: two slides."""
        n = len(root_q)
        t = np.zeros((n, 3))
        t[:, :2] = root_q
        return t, np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))

    def state_from_sensors(self, pos, quat, vel, gyro):
        return np.array([pos[0], pos[1], vel[0], vel[1]])

    def set_mujoco_state(self, m, d, chassis, x0):
        """Slide positions relative to the chassis' body position, slide velocities (vx, vy)."""
        import mujoco as mj

        for j, (name, p, v) in enumerate(((SLIDES[0], x0[0], x0[2]), (SLIDES[1], x0[1], x0[3]))):
            jid = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, name)
            d.qpos[m.jnt_qposadr[jid]] = p - m.body_pos[chassis][j]
            d.qvel[m.jnt_dofadr[jid]] = v

    def make_drive(self, m, spec, model):
        from c3bf_mj.plants.drives import ForceDrive

        return ForceDrive(m)


register_vehicle(PointMassVehicle())
