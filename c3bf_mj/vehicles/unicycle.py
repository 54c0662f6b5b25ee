"""The unicycle: a skid-steer UGV (models/diff_drive_4x4), state (x, y, theta, v, omega),
input (a, alpha), the cone's apex l ahead of the drive axle."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import Unicycle
from c3bf_mj.vehicles.base import Vehicle, yaw_of
from c3bf_mj.vehicles.mjcf import numeric
from c3bf_mj.vehicles.registry import register_vehicle


class UnicycleVehicle(Vehicle):
    kind = "unicycle"
    references = ("velocity_p", "lane_keeping")
    lane_keeping_gains = ("k_lat", "k_head", "k2")
    apex_offset_settable = True
    has_yaw_rate = True
    mismatch_fields = ("mass_scale", "friction_scale", "wheel_radius_scale")

    def read_limits(self, model, data, to_body, reference, input_max, robot):
        """Also ``c3bf_yaw_rate_max`` (rad/s) and ``c3bf_coupled_inputs`` (0/1, default 0)."""
        extra = {"yaw_rate_max": float(numeric(model, "c3bf_yaw_rate_max", robot, 1)[0]),
                 "coupled_inputs": bool(numeric(model, "c3bf_coupled_inputs", robot, 1, default=[0.0])[0])}
        return np.asarray(input_max, dtype=float), extra

    def control_model(self, spec, heading=0.0):
        return Unicycle(spec.reference_offset[0], spec.u_min, spec.u_max, spec.coupled_inputs)

    def state(self, x, y, theta, v, omega=0.0):
        return np.array([x, y, theta, v, omega])

    def speed_limits(self, spec):
        return {3: spec.speed_range, 4: (-spec.yaw_rate_max, spec.yaw_rate_max)}

    def ellipse_offset(self, spec):
        """The drive axle's centre, the body frame's origin (the paper's unicycle point)."""
        return np.zeros(2)

    def state_from_sensors(self, pos, quat, vel, gyro):
        return np.array([pos[0], pos[1], yaw_of(quat), vel[0], gyro[2]])

    def initial_yaw_rate(self, x0):
        return x0[4]

    def make_drive(self, m, spec, model):
        from c3bf_mj.plants.drives import SkidSteerDrive, skid_factor_of

        return SkidSteerDrive(m, spec.speed_range, spec.yaw_rate_max, skid_factor_of(m))


register_vehicle(UnicycleVehicle())
