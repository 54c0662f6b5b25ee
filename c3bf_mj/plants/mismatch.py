"""Model mismatch: the MuJoCo robot differs from the nominal one the filter and
the drives were tuned for.

``apply_mismatch`` changes the compiled ``mujoco.MjModel`` in place (after
``compose_world``); the filter's control model, the robot spec and the drives
stay nominal (the plant builds its drive from an untouched copy of the model).
When every scale is 1.0 the plant does not call it, so the model is the
compiled one, bit for bit.

Which fields apply to a robot is its vehicle's ``mismatch_fields``
(``c3bf_mj/vehicles/``); ``mismatch_problems`` turns a non-applicable
non-default field (and any mismatch on the kinematic plant) into a
``path: message`` string for the scenario's cross-field checks.
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.errors import ModelError

#: every mismatch field (the ``mismatch:`` section's keys); a vehicle lists those that apply to it
FIELDS = ("mass_scale", "friction_scale", "wheel_radius_scale", "steering_lag_scale")
WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")
STEERING = ("steer_fl", "steer_fr")  # position actuators, each on the hinge of the same name
FLOOR = "floor"


def robots_with(field: str) -> tuple[str, ...]:
    """The robots (shipped, then registered) whose vehicle lists the mismatch ``field``."""
    from c3bf_mj.robots import load_robot, robot_names

    return tuple(r for r in robot_names() if field in load_robot(r).vehicle.mismatch_fields)


def mismatch_problems(mismatch, robot: str, plant: str) -> list[str]:
    """``mismatch.<field>: ...`` for every non-default field that does not apply here (the
    message names the robots it applies to)."""
    from c3bf_mj.robots import load_robot

    out = []
    for field in FIELDS:
        if getattr(mismatch, field) == 1.0:
            continue
        if plant != "mujoco":
            out.append(f"mismatch.{field}: mismatch applies to the MuJoCo plant only, not plant {plant}")
        elif field not in load_robot(robot).vehicle.mismatch_fields:
            out.append(f"mismatch.{field}: applies to {', '.join(robots_with(field))} only, not {robot}")
    return out


def is_nominal(mismatch) -> bool:
    """True when every scale is 1.0 (then the model is left untouched)."""
    return all(getattr(mismatch, f) == 1.0 for f in FIELDS)


def apply_mismatch(model, spec, mismatch) -> None:
    """Scale the robot in the compiled ``model`` (in place); nominal when every scale is 1.0.

    The robot is the body subtree rooted at ``chassis``; the world body, the
    floor and the obstacles (mocap bodies) are never changed except as stated.

    - ``mass_scale`` s: ``body_mass`` and ``body_inertia`` (3 principal moments)
      of every robot body times s (a uniform change of density: centres of mass
      and principal axes stay). Not scaled: joint ``dof_armature`` (reflected
      motor inertia), joint damping, actuator gains and force limits; the
      puck's force drive keeps the nominal mass (F = m a), so it accelerates at
      a / s. The
      derived constants are refreshed as a recompile would give them:
      ``mj_setConst`` (``body_subtreemass``, ``dof_M0``, ``dof_invweight0``,
      ``body_invweight0``, ``actuator_acc0``, ...), ``stat.meanmass`` (mean of
      ``body_mass[1:]``) and ``stat.meaninertia`` (mean of ``dof_M0``).
    - ``friction_scale`` s: sliding friction ``geom_friction[:, 0]`` times s of
      the floor geom and of every robot geom that can touch it (collision bits
      against the floor's: the wheels). MuJoCo takes the larger coefficient of
      the two geoms in contact, so scaling both makes every wheel-floor contact
      exactly s times the nominal 0.8 (scaling one side only would do nothing
      for s < 1). Torsional and rolling friction (columns 1, 2) are not scaled;
      obstacles never touch the floor; a wheel-obstacle contact has
      max(0.8 s, obstacle's) (a contact is a failure anyway).
    - ``wheel_radius_scale`` s (UGV and car): every geom of the four wheel bodies
      (``wheel_fl``, ``wheel_fr``, ``wheel_rl``, ``wheel_rr``; cylinders): radius
      ``geom_size[:, 0]`` times s; ``mj_setConst`` (MuJoCo 4.0) then recomputes
      ``geom_rbound``, ``geom_aabb`` and ``bvh_aabb`` from the sizes, as a
      recompile would (tested). The wheel centres stay where they are in the chassis frame, so
      the chassis starts (s - 1) r higher: ``body_pos[chassis, 2]`` and the free
      joint's ``qpos0`` and ``qpos_spring`` z (the plant's initial state reads
      ``body_pos``), and the wheels start on the floor as they do nominally.
      Wheel mass and inertia are unchanged. The drives keep the nominal radius r, so a commanded
      wheel speed v / r drives the ground at s v: that is the mismatch (the UGV's
      integral speed loop removes it in steady state; the car has no speed loop).
      The filter's footprint stays nominal, while MuJoCo's contacts see the
      resized wheels.
    - ``steering_lag_scale`` s (car): the steering servos (position actuators
      ``steer_fl``, ``steer_fr`` on the hinges of the same names) run s times
      slower: the actuator's kv (``actuator_biasprm[:, 2] = -kv``) and the
      hinge's ``dof_damping`` (the servo's back-EMF term) times s, the hinge's
      ``dof_armature`` (reflected inertia of the gear train) times s**2. kp
      (``actuator_gainprm[:, 0] = -actuator_biasprm[:, 1]``) and the force range
      stay. Then I q'' + B q' + kp q = kp u becomes I s^2 q'' + B s q' + kp q = kp u,
      whose solution is the nominal one stretched in time by s, saturated slew
      included: the small-signal time constant (kv + b) / kp = 0.032 s and the
      mean delay of a step (integral of the normalised error) grow by s and the
      damping ratio stays; off the floor to within 1 % (the knuckle's and
      wheel's own small body inertias are not scaled). On the floor the tyre's
      scrub torque is not scaled, so a small step's mean delay grows by about
      1.8 at s = 2.

    Raises ModelError when the model lacks what a non-default scale needs.
    """
    import mujoco

    if is_nominal(mismatch):
        return
    obj = mujoco.mjtObj
    chassis = mujoco.mj_name2id(model, obj.mjOBJ_BODY, "chassis")
    if chassis < 0:
        raise ModelError(f"{spec.name}: the model has no body 'chassis'")
    robot_body = model.body_rootid == model.body_rootid[chassis]
    robot_body[0] = False
    robot_geom = robot_body[model.geom_bodyid]

    if mismatch.mass_scale != 1.0:
        s = mismatch.mass_scale
        model.body_mass[robot_body] *= s
        model.body_inertia[robot_body] *= s

    if mismatch.friction_scale != 1.0:
        floor = mujoco.mj_name2id(model, obj.mjOBJ_GEOM, FLOOR)
        if floor < 0:
            raise ModelError(f"{spec.name}: friction_scale needs a geom {FLOOR!r} in the scene")
        touches = robot_geom & (
            ((model.geom_contype & model.geom_conaffinity[floor]) != 0)
            | ((model.geom_conaffinity & model.geom_contype[floor]) != 0)
        )
        if not touches.any():
            raise ModelError(f"{spec.name}: friction_scale: no robot geom touches the floor")
        touches[floor] = True
        model.geom_friction[touches, 0] *= mismatch.friction_scale

    if mismatch.wheel_radius_scale != 1.0:
        _scale_wheels(model, spec, chassis, mismatch.wheel_radius_scale)

    if mismatch.steering_lag_scale != 1.0:
        s = mismatch.steering_lag_scale
        for name in STEERING:
            a = mujoco.mj_name2id(model, obj.mjOBJ_ACTUATOR, name)
            if a < 0 or int(model.actuator_trntype[a]) != mujoco.mjtTrn.mjTRN_JOINT:
                raise ModelError(f"{spec.name}: steering_lag_scale needs a joint actuator {name!r}")
            kp = model.actuator_gainprm[a, 0]
            if (int(model.actuator_gaintype[a]) != mujoco.mjtGain.mjGAIN_FIXED
                    or int(model.actuator_biastype[a]) != mujoco.mjtBias.mjBIAS_AFFINE
                    or model.actuator_biasprm[a, 1] != -kp):
                raise ModelError(f"{spec.name}: actuator {name!r} is not a position servo")
            dof = model.jnt_dofadr[model.actuator_trnid[a, 0]]
            model.actuator_biasprm[a, 2] *= s
            model.dof_damping[dof] *= s
            model.dof_armature[dof] *= s * s

    data = mujoco.MjData(model)
    mujoco.mj_setConst(model, data)
    model.stat.meanmass = float(np.mean(model.body_mass[1:]))
    model.stat.meaninertia = float(np.mean(model.dof_M0))


def _scale_wheels(model, spec, chassis: int, s: float) -> None:
    """Wheel radii times s, the chassis raised by (s - 1) r (bounding volumes: ``mj_setConst``)."""
    import mujoco

    round_types = (int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_SPHERE))  # size[0]: radius
    geoms = []
    for name in WHEELS:
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        found = np.flatnonzero(model.geom_bodyid == b) if b >= 0 else np.zeros(0, int)
        if not found.size:
            raise ModelError(f"{spec.name}: wheel_radius_scale needs a wheel body {name!r} with a geom")
        if not all(int(model.geom_type[g]) in round_types for g in found):
            raise ModelError(f"{spec.name}: wheel_radius_scale expects cylinder or sphere geoms on {name!r}")
        geoms.extend(found)
    radii = model.geom_size[geoms, 0]
    if np.ptp(radii) > 1e-12:
        raise ModelError(f"{spec.name}: wheel_radius_scale expects equal wheel radii, got {radii.tolist()}")
    model.geom_size[geoms, 0] *= s
    lift = (s - 1.0) * float(radii[0])
    model.body_pos[chassis, 2] += lift
    jnt = model.body_jntadr[chassis]
    if jnt >= 0 and int(model.jnt_type[jnt]) == mujoco.mjtJoint.mjJNT_FREE:
        z = model.jnt_qposadr[jnt] + 2
        model.qpos0[z] += lift
        model.qpos_spring[z] += lift  # as a recompile sets it (a free joint has no spring)
