"""The vehicle interface: everything that differs between robot kinds, in one class per kind.

A ``Vehicle`` is stateless (one instance per kind, in ``VEHICLES``); its methods take the
robot's ``RobotSpec`` where they need its numbers. Shapes: x (n,) the control model's state,
u (m,) its input. The MuJoCo methods follow the ``models/`` conventions (docs/api.md): a
``chassis`` body, the ``chassis_*`` sensors, and the joints and actuators named below.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

from c3bf_mj.vehicles.mjcf import object_id

if TYPE_CHECKING:  # imported for annotations only: robots.py imports this package
    from c3bf_mj.dynamics import ControlModel
    from c3bf_mj.robots import RobotSpec

WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")


def frozen_array(a) -> np.ndarray:
    """A read-only float array (class attributes are shared by every robot of a kind)."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


class Vehicle(ABC):
    """One robot kind: its control model, states, MuJoCo layout and drive, and what it supports.

    Class attributes (the capabilities the scenario validator asks about):

    - ``kind``: the key in ``VEHICLES``, as ``robot.xml`` declares it (``c3bf_vehicle``);
    - ``references``: the ``reference.type`` values it can follow;
    - ``lane_keeping_gains``: the gains of ``lane_keeping`` its steering law uses;
    - ``apex_offset_settable``: ``filter.l`` moves its cone apex along the body axis;
    - ``has_yaw_rate``: ``initial.omega`` is a state;
    - ``mismatch_fields``: the ``mismatch.*`` scales that apply to its MuJoCo model
      (``c3bf_mj.plants.mismatch.FIELDS``; what each needs in the MJCF: ``apply_mismatch``).

    Rules of the dynamics themselves are capabilities of the control model, not of the vehicle
    (``ControlModel.slip_input``, ``yaw_rate_index``, ``origin_point``, ``velocity_p``).
    """

    kind: str
    references: tuple[str, ...] = ("velocity_p",)
    lane_keeping_gains: tuple[str, ...] = ()
    apex_offset_settable: bool = False
    has_yaw_rate: bool = False
    #: every robot's bodies have a mass; the other scales need wheels on the floor or steering servos
    mismatch_fields: tuple[str, ...] = ("mass_scale",)

    # -- from the MJCF (load_robot) ----------------------------------------------------
    def read_limits(self, model, data, to_body, reference: np.ndarray, input_max: np.ndarray,
                    robot: str) -> tuple[np.ndarray, dict]:
        """u_max (m,) of the control model from the numeric ``c3bf_input_max`` (2,), and the
        kind's own RobotSpec fields (a dict). ``to_body`` maps world points (3,) to the chassis
        frame at qpos0; ``reference`` (2,) m is the reference point in that frame."""
        return np.asarray(input_max, dtype=float), {}

    def root_qposadr(self, model, chassis: int, robot: str) -> tuple[int, ...]:
        """qpos address of the chassis' root: one freejoint's (the default)."""
        return (int(model.jnt_qposadr[model.body_jntadr[chassis]]),)

    # -- control model and states ------------------------------------------------------
    @abstractmethod
    def control_model(self, spec: RobotSpec, heading: float = 0.0) -> ControlModel:
        """The control model the filter plans with (``heading`` rad: the point mass's e)."""

    @abstractmethod
    def state(self, x: float, y: float, theta: float, v: float, omega: float = 0.0) -> np.ndarray:
        """The state (n,) of the body at (x, y) m heading theta (rad), moving forward at v (m/s),
        turning at omega (rad/s) when the yaw rate is a state."""

    def initial_state(self, initial) -> np.ndarray:
        """x0 (n,) from a scenario's ``initial:`` section."""
        return self.state(initial.x, initial.y, initial.theta, initial.v, initial.omega)

    @abstractmethod
    def speed_limits(self, spec: RobotSpec) -> dict[int, tuple[float, float]]:
        """State index -> (lo, hi) for the speed-limit rows."""

    def pose(self, x: np.ndarray) -> tuple[float, float, float]:
        """(x, y, theta) of the chassis drawn for state x (heading theta = x[2])."""
        return float(x[0]), float(x[1]), float(x[2])

    def ellipse_offset(self, spec: RobotSpec) -> np.ndarray:
        """The ellipse baselines' point in the body frame (2,) m: the reference point."""
        return spec.reference_offset

    # -- the qpos layout (drawing the bodies, the kinematic plant's qpos) ----------------
    #: the root's qpos at the identity pose (a freejoint: position, quaternion w x y z)
    identity_root = frozen_array([0, 0, 0, 1.0, 0, 0, 0])

    def root_qpos_columns(self, spec: RobotSpec) -> np.ndarray:
        """qpos indices of the chassis' root: the freejoint's 7 (x, y, z, qw, qx, qy, qz)."""
        return np.arange(spec.root_qposadr[0], spec.root_qposadr[0] + 7)

    def write_pose(self, q: np.ndarray, spec: RobotSpec, pose: tuple[float, float, float]) -> None:
        """Write the pose (x, y, theta) into the qpos q (nq,) in place; z and the other joints stay."""
        a = spec.root_qposadr[0]
        px, py, th = pose
        q[a : a + 2] = px, py
        q[a + 3 : a + 7] = math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)  # libm (numpy gave the same floats on 1e6 draws)

    def read_pose(self, q: np.ndarray, spec: RobotSpec) -> tuple[float, float, float]:
        """The pose (x, y, theta) written in qpos q (nq,) (the yaw of a quaternion about z)."""
        a = spec.root_qposadr[0]
        return float(q[a]), float(q[a + 1]), yaw_of(q[a + 3 : a + 7])

    def root_transforms(self, root_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Translations (N, 3) and quaternions (N, 4, wxyz) of the root for its qpos rows (N, k)."""
        return root_q[:, :3], root_q[:, 3:7]

    # -- MuJoCo ------------------------------------------------------------------------
    @abstractmethod
    def state_from_sensors(self, pos, quat, vel, gyro) -> np.ndarray:
        """The state (n,) from the chassis sensors (lists of floats): ``chassis_pos`` (3,) m,
        ``chassis_quat`` (4,) wxyz, ``chassis_linvel`` (3,) m/s in the sensor frame,
        ``chassis_gyro`` (3,) rad/s."""

    def set_mujoco_state(self, m, d, chassis: int, x0: np.ndarray) -> None:
        """Pose and velocities of a freejoint chassis on four rolling wheels for x0 (after
        ``mj_resetData``): chassis at z of its qpos0 body position, wheels spun to v / r."""
        import mujoco as mj

        x, y, th, v = x0[:4]
        omega = self.initial_yaw_rate(x0)
        jid = m.body_jntadr[chassis]
        qa, va = m.jnt_qposadr[jid], m.jnt_dofadr[jid]
        d.qpos[qa : qa + 3] = [x, y, m.body_pos[chassis][2]]
        d.qpos[qa + 3 : qa + 7] = [np.cos(th / 2), 0.0, 0.0, np.sin(th / 2)]
        d.qvel[va : va + 3] = [v * np.cos(th), v * np.sin(th), 0.0]
        d.qvel[va + 5] = omega
        for wheel in WHEELS:
            w = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, wheel)
            geom = int(np.flatnonzero(m.geom_bodyid == m.jnt_bodyid[w])[0])
            d.qvel[m.jnt_dofadr[w]] = v / m.geom_size[geom][0]

    def initial_yaw_rate(self, x0: np.ndarray) -> float:
        """The chassis' yaw rate (rad/s) that ``set_mujoco_state`` gives x0: none by default."""
        return 0.0

    @abstractmethod
    def make_drive(self, m, spec: RobotSpec, model: ControlModel):
        """The drive mapping u* to actuator targets (``plants/drives.py``), tuned on model m."""


def yaw_of(quat) -> float:
    """Yaw (rad) of a unit quaternion (w, x, y, z), by libm's atan2 (numpy's gave the same floats on 1e6 draws)."""
    w, qx, qy, qz = quat
    return math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def joint_qposadr(model, joints: tuple[str, ...], robot: str) -> tuple[int, ...]:
    """qpos addresses of the named joints (ModelError when one is missing)."""
    import mujoco

    return tuple(int(model.jnt_qposadr[object_id(model, mujoco.mjtObj.mjOBJ_JOINT, j, robot)]) for j in joints)
