"""The robot's MuJoCo bodies for the recording: their geoms (static, in body frames) and
their poses per instant, by forward kinematics on the trace's qpos (the layout of
``RobotSpec.root_qpos_columns``, the vehicle's)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.errors import ModelError
from c3bf_mj.recording.draw import flat_mesh, part


class RobotBodies:
    """The bodies of ``spec.model_path`` (robot.xml) under the chassis' root body."""

    def __init__(self, spec):
        import mujoco

        self.mj = mujoco
        self.m = mujoco.MjModel.from_xml_path(str(spec.model_path))
        self.d = mujoco.MjData(self.m)
        if self.m.nq != spec.qpos0.size:
            raise ModelError(f"{spec.model_path} has nq={self.m.nq}, the trace {spec.qpos0.size}")
        chassis = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_BODY, "chassis")
        root = self.m.body_rootid[chassis]
        self.ids = [b for b in range(1, self.m.nbody) if self.m.body_rootid[b] == root]
        self.paths = [f"world/robot/{part(self._name(mujoco.mjtObj.mjOBJ_BODY, b))}" for b in self.ids]
        # qpos columns of the root joint (None: mj_kinematics per row) and of the other joints
        self.root_q = spec.root_qpos_columns
        self.vehicle = spec.vehicle  # the root's layout: identity qpos, root qpos rows -> transforms
        self.identity_root = self.vehicle.identity_root
        self.other_q = np.setdiff1d(np.arange(self.m.nq), self.root_q)

    def _name(self, objtype, i: int) -> str:
        return self.mj.mj_id2name(self.m, objtype, i) or f"{objtype.name[6:].lower()}_{i}"

    def poses(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions (N, B, 3) and quaternions (N, B, 4, xyzw) of the bodies.

        When only the root joint moves in ``qpos`` (the kinematic plant, or a rigid
        robot), one mj_kinematics gives the bodies' poses relative to the root and the
        root's pose is composed with them in numpy; otherwise mj_kinematics per row."""
        mj, m, d = self.mj, self.m, self.d
        bodies = self.ids
        n = qpos.shape[0]
        if self.root_q is not None and n and np.all(qpos[:, self.other_q] == qpos[0, self.other_q]):
            d.qpos[:] = qpos[0]
            d.qpos[self.root_q] = self.identity_root
            mj.mj_kinematics(m, d)
            rel_p, rel_q = d.xpos[bodies].copy(), d.xquat[bodies].copy()  # relative to the root frame
            t, q = self.vehicle.root_transforms(qpos[:, self.root_q])
            pos = t[:, None, :] + np.einsum("nij,bj->nbi", rotations(q), rel_p)
            quat = _qmul(q[:, None, :], rel_q[None, :, :])
        else:
            pos, quat = np.empty((n, m.nbody, 3)), np.empty((n, m.nbody, 4))
            for j, q in enumerate(qpos):
                d.qpos[:] = q
                mj.mj_kinematics(m, d)
                pos[j], quat[j] = d.xpos, d.xquat
            pos, quat = pos[:, bodies], quat[:, bodies]
        return pos, quat[..., [1, 2, 3, 0]]

    def log_geoms(self, rec) -> None:
        """Every drawable geom of the bodies, static at ``<body path>/<geom>``."""
        for b, path in zip(self.ids, self.paths):
            for g in np.flatnonzero(self.m.geom_bodyid == b):
                arch = self._geom_archetype(int(g))
                if arch is not None:
                    rec.log(f"{path}/{part(self._name(self.mj.mjtObj.mjOBJ_GEOM, int(g)))}", arch, static=True)

    def _geom_archetype(self, g: int):
        import rerun as rr

        mj, m = self.mj, self.m
        T = mj.mjtGeom
        typ, size, pos = m.geom_type[g], m.geom_size[g], m.geom_pos[g]
        quat = _xyzw(m.geom_quat[g])
        rgba = m.mat_rgba[m.geom_matid[g]] if m.geom_matid[g] >= 0 else m.geom_rgba[g]
        color = [tuple(int(round(255 * c)) for c in rgba)]
        if typ == T.mjGEOM_BOX:
            return rr.Boxes3D(half_sizes=[size], centers=[pos], quaternions=[quat], colors=color, fill_mode="solid")
        if typ == T.mjGEOM_CYLINDER:
            return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], centers=[pos], quaternions=[quat],
                                  colors=color, fill_mode="solid")
        if typ in (T.mjGEOM_SPHERE, T.mjGEOM_ELLIPSOID):
            half = [size[0]] * 3 if typ == T.mjGEOM_SPHERE else size
            return rr.Ellipsoids3D(half_sizes=[half], centers=[pos], quaternions=[quat], colors=color, fill_mode="solid")
        if typ == T.mjGEOM_CAPSULE:
            R = rotations(m.geom_quat[g][None])[0]
            return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[pos - R[:, 2] * size[1]],
                                 quaternions=[quat], colors=color)
        if typ == T.mjGEOM_MESH:
            mid = m.geom_dataid[g]
            va, vn = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
            fa, fn = m.mesh_faceadr[mid], m.mesh_facenum[mid]
            verts = m.mesh_vert[va : va + vn] @ rotations(m.geom_quat[g][None])[0].T + pos
            return flat_mesh(verts, m.mesh_face[fa : fa + fn], color[0])
        return None  # planes, height fields: not part of our robots


def _xyzw(q_wxyz) -> list[float]:
    w, x, y, z = (float(v) for v in q_wxyz)
    return [x, y, z, w]


def rotations(q_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) of quaternions (N, 4, wxyz), normalised."""
    q = q_wxyz / np.linalg.norm(q_wxyz, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1),
    ], axis=1)


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of wxyz quaternions, broadcasting."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], axis=-1)
