"""The bicycle: a 1/10 Ackermann car (models/ackermann_1_10), state (x, y, theta, v) of the
centre of mass, input (a, beta) with beta the slip angle of the virtual bicycle."""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import Bicycle
from c3bf_mj.vehicles.base import Vehicle, yaw_of
from c3bf_mj.vehicles.mjcf import object_id
from c3bf_mj.vehicles.registry import register_vehicle


class BicycleVehicle(Vehicle):
    kind = "bicycle"
    references = ("velocity_p", "lane_keeping", "stanley")
    lane_keeping_gains = ("k", "k_soft")
    mismatch_fields = ("mass_scale", "friction_scale", "wheel_radius_scale", "steering_lag_scale")

    def read_limits(self, model, data, to_body, reference, input_max, robot):
        """l_f, l_r (m) from the wheel bodies about the reference point; ``c3bf_input_max[1]`` is
        the steering bound delta_max (rad), the control model's bound is beta_max = atan(l_r/L tan delta_max)."""
        import mujoco

        def x_of(b):
            return to_body(data.xpos[object_id(model, mujoco.mjtObj.mjOBJ_BODY, b, robot)])[0]

        front = [x_of(b) for b in ("wheel_fl", "wheel_fr")]
        rear = [x_of(b) for b in ("wheel_rl", "wheel_rr")]
        l_f, l_r = float(np.mean(front) - reference[0]), float(reference[0] - np.mean(rear))
        delta_max = float(input_max[1])
        beta_max = float(np.arctan(l_r / (l_f + l_r) * np.tan(delta_max)))
        return np.array([input_max[0], beta_max]), {"l_f": l_f, "l_r": l_r, "delta_max": delta_max}

    def control_model(self, spec, heading=0.0):
        return Bicycle(spec.l_f, spec.l_r, spec.u_min, spec.u_max)

    def state(self, x, y, theta, v, omega=0.0):
        return np.array([x, y, theta, v])

    def speed_limits(self, spec):
        return {3: spec.speed_range}

    def state_from_sensors(self, pos, quat, vel, gyro):
        speed = np.copysign(np.hypot(vel[0], vel[1]), vel[0])
        return np.array([pos[0], pos[1], yaw_of(quat), speed])

    def make_drive(self, m, spec, model):
        from c3bf_mj.plants.drives import AckermannDrive

        return AckermannDrive(m, model, spec.speed_range, spec.delta_max)


register_vehicle(BicycleVehicle())
