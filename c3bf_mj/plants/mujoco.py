"""The MuJoCo plant: the MJCF robot driven by its actuators, obstacles as mocap
bodies, a contact monitor on every physics step.

Each control tick: ``measure(t)`` poses the obstacles, runs ``mj_step1`` (so the
sensors and contacts describe the current state) and counts robot-obstacle
contacts with ``dist < 0``; ``state()`` reads the chassis sensors;
``apply(u)`` maps u* to actuator targets, runs ``mj_step2`` and then the
remaining physics steps of the control period with ``mj_step``, checking
``d.contact`` after each (it describes the state before that step's
integration). The last ``measure`` checks the final state, so every physics
state visited is checked exactly once. Signed clearance comes from
``mj_geomDistance`` between every robot geom and every obstacle geom.

A scenario's ``mismatch`` changes the compiled model (``plants/mismatch.py``)
while the drive is built from the nominal one (its wheel radius and mass); with
every scale 1.0 the model is the compiled one, untouched.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.errors import ContractError
from c3bf_mj.obstacles import ConstantVelocity
from c3bf_mj.plants.base import Measurement, Plant
from c3bf_mj.plants.drives import skid_factor_of  # noqa: F401  (re-exported)
from c3bf_mj.plants.mismatch import apply_mismatch
from c3bf_mj.plants.world import compose_world, obstacle_body_name
from c3bf_mj.robots import OBSTACLE_BIT, RobotSpec
from c3bf_mj.sums import matmul, norm

#: clearance beyond this is reported as this (m): far obstacles cost no exact distance
DIST_MAX = 20.0
#: the contact monitor checks the physics steps of a control period only when the clearance at its
#: start is below this (m) plus twice the distance a robot or obstacle point can travel in it
CONTACT_WATCH = 0.05
#: bounding-sphere distances within this (m) of the best pair are computed exactly
SPHERE_SLACK = 1e-3
_kernel = None  # c3bf_mj.mujoco_kernel, once loaded
#: the clearance and the quiet physics steps through ``mujoco_kernel`` where it is available (False: the
#: Python loops, for comparison)
COMPILED = True


class MujocoPlant(Plant):
    name = "mujoco"

    def __init__(self, scn, spec: RobotSpec, model: ControlModel, x0: np.ndarray, field=None):
        """``field``: the run's ObstacleField (built from scn when None)."""
        import mujoco

        global _kernel
        if _kernel is None:  # Numba loads with the first run, not with the CLI
            from c3bf_mj import mujoco_kernel as _kernel
        self.mj = mujoco
        self.spec, self.model = spec, model
        self.field = scn.obstacle_field() if field is None else field
        self.m = compose_world(spec, self.field, scn.physics_dt)
        #: the model the drive is tuned on: the compiled one, before any mismatch
        self.nominal_m = self.m
        if not scn.mismatch.is_nominal:
            self.nominal_m = copy.copy(self.m)
            apply_mismatch(self.m, spec, scn.mismatch)
        self.d = mujoco.MjData(self.m)
        period = 1.0 / scn.control_hz
        self.substeps = int(round(period / scn.physics_dt))
        # the scenario's validation (scenario.physics_dt_problems) guarantees whole substeps
        assert self.substeps >= 1 and abs(self.substeps * scn.physics_dt - period) <= 1e-9, "physics_dt"
        self.h = scn.physics_dt
        m = self.m
        self.chassis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "chassis")
        robot_body = m.body_rootid == m.body_rootid[self.chassis]
        self.robot_geoms = np.flatnonzero(robot_body[m.geom_bodyid] & (m.geom_contype & OBSTACLE_BIT > 0))
        bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, obstacle_body_name(i)) for i in range(len(self.field))]
        self.mocap = np.array([m.body_mocapid[b] for b in bodies], dtype=int)
        self.obstacle_geoms = [np.flatnonzero(m.geom_bodyid == b) for b in bodies]
        self.is_robot = np.zeros(m.ngeom, dtype=bool)
        self.is_robot[self.robot_geoms] = True
        self.is_obstacle = np.zeros(m.ngeom, dtype=bool)
        for g in self.obstacle_geoms:
            self.is_obstacle[g] = True
        self._robot_flags, self._obstacle_flags = self.is_robot.tolist(), self.is_obstacle.tolist()
        self._moving = np.flatnonzero(self.field.moving)
        # poses of the moving obstacles in floats: (mocap id, x0, y0, vx, vy) of the constant-velocity
        # ones, the rest (waypoints) through their motion; yaws change only for waypoint obstacles
        self._linear, self._varying = [], []
        for i in self._moving.tolist():
            mo = self.field.obstacles[i].motion
            if isinstance(mo, ConstantVelocity):
                self._linear.append((int(self.mocap[i]), *map(float, mo.position), *map(float, mo.velocity)))
            else:
                self._varying.append(i)
        self._varying_mocap = self.mocap[np.array(self._varying, dtype=int)]
        #: m/s, the fastest constant-velocity obstacle (-inf: none); the waypoint ones are read at each t
        self._linear_speed = max((math.hypot(vx, vy) for *_, vx, vy in self._linear), default=-math.inf)
        self._linear_rows = np.array(self._linear, dtype=float).reshape(-1, 5)  # for mujoco_kernel.steps
        # bounding spheres for the clearance: pairs whose spheres are farther apart than the
        # best distance found so far cannot be nearer (MuJoCo's own broad phase uses the same bound);
        # an obstacle geom (its mocap body only yaws) bounds tighter by the horizontal distance to
        # the vertical line through it less its horizontal reach (NaN: no such bound)
        rb = m.geom_rbound
        pairs = [(int(r), int(o)) for geoms in self.obstacle_geoms for r in self.robot_geoms for o in geoms]
        horizontal = {int(o): _horizontal_reach(m, o) for geoms in self.obstacle_geoms for o in geoms}
        self._pair_geoms = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        self._pair_reach = np.array([(rb[r] + rb[o], np.nan if horizontal[o] is None else rb[r] + horizontal[o])
                                     for r, o in pairs], dtype=float).reshape(-1, 2)
        self._pair_starts = np.cumsum([0] + [len(self.robot_geoms) * len(g) for g in self.obstacle_geoms], dtype=np.int64)
        self._pair_low, self._pair_order = np.empty(len(pairs)), np.empty(len(pairs), dtype=np.int64)
        self._pair_list = pairs
        self._pair_spans = list(zip(self._pair_starts[:-1].tolist(), self._pair_starts[1:].tolist()))  # per obstacle
        self._check_steps = True
        self._fromto = np.zeros(6)
        # mujoco_kernel.clearances' run-constant arguments (and its scratch), after the geom positions
        self._pair_args = (self._pair_geoms, self._pair_reach, self._pair_starts, self._pair_low, self._pair_order,
                           self._fromto, DIST_MAX, SPHERE_SLACK)
        self.sensor = {n: slice(m.sensor(n).adr[0], m.sensor(n).adr[0] + m.sensor(n).dim[0])
                       for n in ("chassis_pos", "chassis_quat", "chassis_linvel", "chassis_gyro")}
        self._vel_adr, self._gyro_adr = self.sensor["chassis_linvel"].start, self.sensor["chassis_gyro"].start
        self._sensor_slices = tuple(self.sensor[n] for n in ("chassis_pos", "chassis_quat", "chassis_linvel", "chassis_gyro"))
        # the drive is tuned on the nominal model (its wheel radius, track and mass)
        self.drive = spec.vehicle.make_drive(self.nominal_m, spec, model)
        self._sensors_to_state = spec.vehicle.state_from_sensors
        self.step_log: list | None = None
        self._contacts = 0
        self._measured = False  # measure(t) runs mj_step1; apply completes that step (Plant contract)
        self._set_initial_state(np.asarray(x0, dtype=float))
        # reach (m) of any robot geom point from the chassis origin, for the contact monitor's skip
        d = self.d
        self._reach = max((norm(d.geom_xpos[g] - d.xpos[self.chassis]) + float(m.geom_rbound[g])
                           for g in self.robot_geoms), default=0.0)

    # -- set-up ----------------------------------------------------------------
    def _set_initial_state(self, x0):
        mj, m, d = self.mj, self.m, self.d
        mj.mj_resetData(m, d)
        self.spec.vehicle.set_mujoco_state(m, d, self.chassis, x0)
        self.drive.reset(x0)
        self._pose_obstacles(0.0, np.arange(len(self.field)))  # all once; later only the moving ones
        mj.mj_forward(m, d)

    # -- the loop ----------------------------------------------------------------
    def _pose_obstacles(self, t: float, idx: np.ndarray | None = None) -> None:
        """Move the mocap bodies ``idx`` (default: the moving ones) to c(t), and turn them to their yaw."""
        if idx is None:
            pos = self.d.mocap_pos
            for mid, x0, y0, vx, vy in self._linear:  # = c0 + v t, as ObstacleField.states
                pos[mid, 0], pos[mid, 1] = x0 + vx * t, y0 + vy * t
            if self._varying:  # waypoint motions, one by one as ObstacleField.states (a static or
                # constant-velocity obstacle keeps the yaw it was given at 0)
                obstacles = self.field.obstacles
                c = np.array([obstacles[i].motion.centre(t) for i in self._varying])
                yaw = np.array([obstacles[i].yaw(t) for i in self._varying], dtype=float)
                self._place(self._varying_mocap, c, yaw)
            return
        if idx.size:
            st = self.field.states(t)
            self._place(self.mocap[idx], st.c[idx], st.yaw[idx])

    def _place(self, mocap: np.ndarray, c: np.ndarray, yaw: np.ndarray) -> None:
        """Mocap bodies (j,) to centres c (j, 2) m, turned by yaw (j,) rad about z."""
        self.d.mocap_pos[mocap, :2] = c
        half = 0.5 * yaw
        self.d.mocap_quat[mocap, 0] = np.cos(half)
        self.d.mocap_quat[mocap, 3] = np.sin(half)

    def _count_contact(self) -> None:
        """Count this physics state if any robot-obstacle contact has dist < 0 (a few contacts: in floats)."""
        c = self.d.contact
        robot, obstacle = self._robot_flags, self._obstacle_flags
        for dist, (a, b) in zip(c.dist.tolist(), c.geom.tolist()):
            if dist < 0.0 and ((robot[a] and obstacle[b]) or (obstacle[a] and robot[b])):
                self._contacts += 1
                return

    def measure(self, t):
        self._measured = True
        if self._compiled():  # the three steps below in one compiled call
            d, clearance = self.d, np.empty(len(self._pair_spans))
            _kernel.measure(self.m._address, d._address, d.mocap_pos, self._linear_rows, t, d.geom_xpos,
                            *self._pair_args, clearance)
        else:
            self._pose_obstacles(t)
            self.mj.mj_step1(self.m, self.d)
            clearance = self._clearance()
        nearest = min(clearance.tolist(), default=math.inf)  # = clearance.min(): no NaN in it
        if nearest < CONTACT_WATCH or not clearance.size:  # farther than that nothing penetrates
            self._count_contact()
        self._check_steps = self._may_touch(nearest, t)
        contacts, self._contacts = self._contacts, 0
        return Measurement(clearance, contacts)

    def _clearance(self) -> np.ndarray:
        """min over robot geom x obstacle geom pairs of ``mj_geomDistance`` (k,) m; pairs whose
        lower bound (bounding spheres; an upright cylinder's axis: ``clearance_kernel.pair_bounds``)
        exceeds the best distance so far by SPHERE_SLACK are skipped, which leaves the minimum as it is."""
        d = self.d
        if _kernel.AVAILABLE and COMPILED:  # the loop below in one compiled call, the same floats
            out = np.empty(len(self._pair_spans))
            _kernel.clearances(self.m._address, d._address, d.geom_xpos, *self._pair_args, out)
            return out
        _kernel.clearance_kernel.pair_bounds(d.geom_xpos, self._pair_geoms, self._pair_reach, self._pair_starts,
                                             self._pair_low, self._pair_order)
        mj, m, fromto, pairs = self.mj, self.m, self._fromto, self._pair_list
        low, order = self._pair_low.tolist(), self._pair_order.tolist()
        out = []
        for start, stop in self._pair_spans:
            best = DIST_MAX
            for p in order[start:stop]:
                if low[p] > best + SPHERE_SLACK:
                    break
                r, o = pairs[p]
                best = min(best, mj.mj_geomDistance(m, d, r, o, DIST_MAX, fromto))
            out.append(best)
        return np.array(out)

    def _may_touch(self, nearest: float, t: float) -> bool:
        """Whether a robot-obstacle contact can occur in the physics steps of the control period
        from t: the clearance ``nearest`` (m; inf without obstacles) is below CONTACT_WATCH plus
        twice what the robot's points (speed + yaw rate x reach) and the obstacles can travel in it."""
        if nearest == math.inf:
            return False
        s = self.d.sensordata.tolist()
        a, b = self._vel_adr, self._gyro_adr
        reach = math.hypot(*s[a:a + 3]) + math.hypot(*s[b:b + 3]) * self._reach
        if self._moving.size:  # the fastest moving obstacle: c' is constant but for the waypoint ones
            fastest = self._linear_speed
            if self._varying:
                cd = self.field.states(t).cd
                fastest = max(fastest, *(math.hypot(*cd[i].tolist()) for i in self._varying))
            reach += fastest
        return nearest < CONTACT_WATCH + 2.0 * reach * self.substeps * self.h

    def state(self):
        s = self.d.sensordata.tolist()
        pos, quat, vel, gyro = self._sensor_slices
        return self._sensors_to_state(s[pos], s[quat], s[vel], s[gyro])

    def qpos(self):
        return self.d.qpos.copy()

    def apply(self, u, t, dt, estimate=None):
        if not self._measured:
            raise ContractError("MujocoPlant.apply before measure: each tick is measure(t), state(), apply(u, t, dt)")
        self._measured = False
        self.drive(u, self.state() if estimate is None else estimate, dt, self.d)
        self._log_step()
        self.mj.mj_step2(self.m, self.d)
        if not self._check_steps and self._compiled():
            # no contact to watch and only constant-velocity obstacles: the loop below in one compiled call
            _kernel.steps(self.m._address, self.d._address, self.d.mocap_pos, self._linear_rows, t, self.h, self.substeps)
            return
        for j in range(1, self.substeps):
            self._pose_obstacles(t + j * self.h)
            self._log_step()
            self.mj.mj_step(self.m, self.d)
            if self._check_steps:
                self._count_contact()

    def _compiled(self) -> bool:
        """Whether ``mujoco_kernel`` poses the obstacles and steps: it is available, every moving obstacle
        moves at constant velocity and no step is logged."""
        return _kernel.AVAILABLE and COMPILED and not self._varying and self.step_log is None

    def _log_step(self) -> None:
        """Keep each physics step's inputs when ``step_log`` is a list (benchmark replay)."""
        if self.step_log is not None:
            self.step_log.append((self.d.mocap_pos.copy(), self.d.mocap_quat.copy(), self.d.ctrl.copy()))

    def snapshot(self) -> tuple:
        """Everything ``restore`` needs to resume from this instant (between ``apply`` and the
        next ``measure``): the physics data, the drive's command and integrator, the monitor."""
        return copy.copy(self.d), copy.copy(self.drive), self._contacts, self._check_steps, self._measured

    def restore(self, snap: tuple) -> None:
        """Back to the instant of ``snapshot()`` (the snapshot stays usable)."""
        d, drive, self._contacts, self._check_steps, self._measured = snap
        self.d, self.drive = copy.copy(d), copy.copy(drive)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far, by name (empty when none)."""
        return {
            self.mj.mjtWarning(i).name: int(self.d.warning[i].number)
            for i in range(len(self.d.warning))
            if self.d.warning[i].number
        }


def _horizontal_reach(m, g: int) -> float | None:
    """Largest horizontal distance (m) of geom g's points from the vertical line through its
    frame, for a body that only yaws: an upright cylinder's radius, a mesh's farthest vertex;
    None for other geoms."""
    import mujoco

    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, m.geom_quat[g])
    rot = rot.reshape(3, 3)
    if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER and np.allclose(rot[:, 2], (0.0, 0.0, 1.0)):
        return float(m.geom_size[g, 0])
    if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
        mesh = m.geom_dataid[g]
        verts = matmul(m.mesh_vert[m.mesh_vertadr[mesh]:m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]], rot.T)
        return float(np.hypot(verts[:, 0], verts[:, 1]).max())
    return None
