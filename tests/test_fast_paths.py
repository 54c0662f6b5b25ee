"""The hot path's float versions against the array code they stand beside.

Each fast path must give the numbers of its reference: the barriers' scalar rows
(to rounding), RK4 in floats (bit for bit), the closed-form clearances (to 1e-12),
the MuJoCo plant's pruned clearance (exactly), the ``exact2`` QP (PIQP + polish to
1e-9 on random and degenerate instances, with the same status), and a whole run
with ``filter.solver: piqp`` (the same summary as the default exact2).
"""

from __future__ import annotations

import collections
import functools
import itertools
from dataclasses import fields
import math

import numpy as np
import pytest

from c3bf_mj.barriers import BrakingBackup, CollisionCone, ObstacleStates, Rows, SpeedLimits
from c3bf_mj.dynamics.base import ControlModel
from c3bf_mj.errors import C3BFError
from c3bf_mj.obstacles import Circle, Ellipse, Obstacle, ObstacleField, Static
from c3bf_mj.robots import ROBOT_KINDS, load_robot
from c3bf_mj.runner import TIMING_FIELDS, run
from c3bf_mj.safety_filter import SafetyFilter
from c3bf_mj.scenario import load_scenario, parse_scenario
from c3bf_mj.status import Status
from conftest import ROOT, random_state, scenario_params

ROBOTS = sorted(ROBOT_KINDS)
ROW_FIELDS = ("h", "lf", "lg", "gamma", "inside", "level", "offset")


def _barriers(spec, model):
    v = spec.footprint.vertices
    backup = BrakingBackup((v.min(axis=0), v.max(axis=0)), spec.footprint.radius, model.braking_deceleration,
                           0.05, 5.0, reaction=0.01)
    cones = [CollisionCone(spec.robot_radius, 0.05, 1.0, inside=m) for m in ("hold", "brake")]
    return cones + [backup]


def _obstacles(rng, k):
    """k obstacles within 3 m (some inside the cone's circle or the footprint), moving."""
    return ObstacleStates(rng.uniform(-3.0, 3.0, (k, 2)), rng.normal(size=(k, 2)), rng.normal(size=(k, 2)),
                          rng.uniform(0.1, 0.6, k))


def _assert_rows_close(ref: Rows, fast: Rows, tol=1e-12):
    for f in ROW_FIELDS:
        a, b = getattr(ref, f), getattr(fast, f)
        assert a.shape == b.shape, f
        if a.dtype.kind == "f":
            assert np.all(np.abs(a - b) <= tol * (1.0 + np.abs(a))), (f, a, b)
        else:
            assert np.array_equal(a, b), (f, a, b)


@pytest.mark.parametrize("robot", ROBOTS)
def test_kinematics_equal_the_array_methods(robot):
    model = load_robot(robot).control_model(heading=0.4)
    rng = np.random.default_rng(1)
    for _ in range(200):
        x = random_state(model, rng)
        fast, ref = model.kinematics(x), ControlModel.kinematics(model, x)
        for a, b in zip(fast, ref):
            np.testing.assert_array_equal(np.array(a, dtype=float), np.array(b, dtype=float))


@pytest.mark.parametrize("robot", ROBOTS)
def test_scalar_rows_equal_value_and_gradient_rows(robot):
    spec = load_robot(robot)
    model = spec.control_model(heading=0.4)
    rng = np.random.default_rng(2)
    inside_seen = 0
    for bar in _barriers(spec, model):
        for _ in range(150):
            x, obs = random_state(model, rng), _obstacles(rng, 5)
            h, dh, dt, inside = bar.value_and_gradient(model, x, 0.0, obs)
            index = [j for j in range(obs.count) if rng.random() < 0.7]
            sub = obs.subset(np.isin(np.arange(obs.count), index))
            ref = bar.rows_from(model, x, sub, h[index], dh[index], dt[index], inside[index])
            kin = model.kinematics(x)
            terms = bar.scalar_terms(model, kin, obs)
            assert [t[3] for t in terms] == inside.tolist()
            np.testing.assert_allclose([t[0] for t in terms], h, rtol=1e-12, atol=1e-12)
            lg = dh @ model.g(x)
            np.testing.assert_allclose([t[2] for t in terms], lg.reshape(-1, model.m), rtol=1e-12, atol=1e-12)
            # the subset path (braking rows are computed for the sensed obstacles only)
            assert bar.scalar_terms(model, kin, obs, index) == [terms[j] for j in index]
            fast = Rows.from_scalar(bar.scalar_rows(model, kin, obs, [terms[j] for j in index], index), model.m)
            _assert_rows_close(ref, fast)
            inside_seen += int(inside.any())
    assert inside_seen > 10  # the inside branches were exercised


@pytest.mark.parametrize("robot", ROBOTS)
def test_many_obstacle_scalar_terms_on_arrays_equal_the_float_loop(robot, monkeypatch):
    """Past CollisionCone.MANY obstacles the cone's scalar terms run on arrays: the same floats
    as the loop (bit for bit), for all obstacles and for a subset."""
    spec = load_robot(robot)
    model = spec.control_model(heading=0.4)
    rng = np.random.default_rng(7)
    cone = CollisionCone(spec.robot_radius, 0.05, 1.0, inside="brake")
    inside_seen = 0
    for _ in range(30):
        x, obs = random_state(model, rng), _obstacles(rng, 40)
        kin = model.kinematics(x)
        index = sorted(rng.choice(40, 25, replace=False).tolist())
        fast = cone.scalar_terms(model, kin, obs), cone.scalar_terms(model, kin, obs, index)
        monkeypatch.setattr(CollisionCone, "MANY", 10**9)
        loop = cone.scalar_terms(model, kin, obs), cone.scalar_terms(model, kin, obs, index)
        monkeypatch.undo()
        assert fast == loop
        inside_seen += any(t[3] for t in loop[0])
    assert inside_seen > 0  # the inside branch was exercised


class _Given:
    """A perceiver that reports the given obstacles (no tracker)."""

    tracking = False

    def __init__(self, obs):
        self.obs, self.sigma, self.known = obs, np.zeros(obs.count), np.ones(obs.count, dtype=bool)

    def __call__(self, t):
        return self.obs


def test_many_obstacle_sensing_on_arrays_equals_the_float_loop(monkeypatch):
    """Past ``CollisionCone.MANY`` obstacles the sensing mask is computed on arrays: the same mask,
    with obstacles on the sensing circle to rounding; ``row_kernel.screen``'s sensing (the layer's
    default path) gives that mask too, and ``_sense``'s apex and v_rel."""
    layer = _layer("diff_drive_4x4", "c3bf", "braking", 40)
    rng = np.random.default_rng(4)
    edge = 0
    for _ in range(200):
        x = random_state(layer.model, rng)
        p = np.array(layer.model.kinematics(x).p)
        ang = rng.uniform(0.0, 2.0 * np.pi, 40)
        dist = np.where(rng.random(40) < 0.3, layer.radius, rng.uniform(0.0, 2.0 * layer.radius, 40))
        c = p + dist[:, None] * np.c_[np.cos(ang), np.sin(ang)]
        obs = ObstacleStates(c, np.zeros((40, 2)), np.zeros((40, 2)), np.full(40, 0.2), np.full((40, 2), 0.2), np.zeros(40))
        layer.perceive = _Given(obs)
        ref = layer._sense(0.0, x)
        monkeypatch.setattr(CollisionCone, "MANY", 10**9)
        loop = layer._sense(0.0, x).sensed
        monkeypatch.undo()
        np.testing.assert_array_equal(ref.sensed, loop)
        fused = layer._sensed_and_screened(0.0, x, np.zeros(2))[0]
        for name in ("sensed", "apex", "v_rel"):
            np.testing.assert_array_equal(getattr(fused, name), getattr(ref, name), err_msg=name)
        edge += int(np.sum(np.abs(np.hypot(*(c - p).T) - layer.radius) < 1e-12))
    assert edge > 100  # obstacles right on the circle, where a different rounding would show


@pytest.mark.parametrize("path", scenario_params())
def test_whole_runs_with_the_compiled_layer_give_the_python_layers_trace(path, monkeypatch):
    """Every shipped scenario on the kinematic plant: with ``row_kernel`` (sensing, rows, the guard's
    wake-up, the active tick) the trace equals, bit for bit, the trace of the layer's Python float path,
    and the guard is asked on the same ticks (on ``unicycle_overtaking`` on some)."""
    import c3bf_mj.evasion as evasion
    import c3bf_mj.safety_layer as safety_layer

    scn = load_scenario(path).with_overrides(plant="kinematic")
    guard, asked = evasion.Evasion.guard, []

    def counted(self, x_hat, t, *args):
        asked.append(t)
        return guard(self, x_hat, t, *args)

    monkeypatch.setattr(evasion.Evasion, "guard", counted)
    fast = run(scn)
    fast_asked, asked[:] = list(asked), []
    monkeypatch.setattr(safety_layer, "COMPILED", False)
    slow = run(scn)
    assert fast_asked == asked
    _assert_same_trace(fast.trace, slow.trace, scn.name)
    if path.stem == "unicycle_overtaking":
        assert len(asked) > 100, len(asked)


def _assert_same_trace(a, b, label: str) -> None:
    """Traces a and b equal in bytes, field for field, but the wall times (filter_us)."""
    for f in fields(a):
        if f.name != "filter_us":
            assert getattr(a, f.name).tobytes() == getattr(b, f.name).tobytes(), (label, f.name)


def _layer(robot, filter_type, backup, k):
    from c3bf_mj.safety_layer import SafetyLayer

    scn = parse_scenario({
        "name": "screened", "robot": robot, "plant": "kinematic", "duration": 1.0, "initial": {"v": 1.0},
        "reference": {"type": "velocity_p", "v_des": 1.0},
        "filter": {"type": filter_type, "sensing_radius": 2.5, "backup": backup},
        "obstacles": [{"name": f"post{i}", "shape": {"type": "circle", "radius": 0.3},
                       "motion": {"type": "static", "position": [3.0 + i, 0.0]}} for i in range(k)]}, "screened")
    spec = scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    return SafetyLayer(scn, spec, model, scn.obstacle_field())


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_compiled_float_path_gives_the_numbers_of_the_python_one(robot, monkeypatch):
    """``row_kernel.screen`` (and on the active ticks ``row_kernel.decide``) against
    ``SafetyLayer._scalar`` in Python: every field of the decision equal as floats, and on the ticks
    the QP decides every field of every row it sees, on random states, obstacles (some inside the
    cone's circle or the footprint, 0 to 20 of them), sensing masks and references (inside and
    outside the bounds)."""
    from c3bf_mj import row_kernel
    from c3bf_mj.safety_layer import SafetyLayer

    seen_rows = {}
    decide, complete, compiled = SafetyLayer._decide, SafetyLayer._complete, row_kernel.decide

    def recording(self, *args):
        seen_rows[id(self)] = args[-2]  # the stacked rows
        return decide(self, *args)

    def completed(self, buf, near):  # the kernel's rows, as the QP sees them
        level = complete(self, buf, near)
        seen_rows[id(self)] = self._kernel_rows(buf.copy(), level)
        return level

    def counted(*args):
        code = compiled(*args)
        if code != row_kernel.PYTHON:  # settled; out[4]: a backup row broken, the evasion asked
            seen["compiled decide, evasion asked" if args[-2][4] else "compiled decide"] += 1
        return code

    monkeypatch.setattr(SafetyLayer, "_decide", recording)
    monkeypatch.setattr(SafetyLayer, "_complete", completed)
    monkeypatch.setattr(row_kernel, "decide", counted)
    rng = np.random.default_rng(11)
    seen = {"inactive": 0, "arrays": 0, "inside": 0, "compiled decide": 0, "compiled decide, evasion asked": 0}
    filters = (("c3bf", "braking"), ("c3bf", "none"), ("none", "none"))
    for (filter_type, backup), k in itertools.product(filters, (0, 1, 3, 6, 20)):
        layer = _layer(robot, filter_type, backup, k)  # rows sized for its field's k obstacles
        python = _layer(robot, filter_type, backup, k)  # its own QP and evasion state, the same history
        assert layer._screen is not None
        python._screen = None
        model = layer.model
        for _ in range(60):
            o, x = _obstacles(rng, k), random_state(model, rng)
            for a in (o.c, o.cd, o.cdd):  # read-only, as the field and the tracker give them
                a.setflags(write=False)
            shapes = np.c_[o.radius, o.radius], np.zeros(k)  # axes and yaw, for the evasion
            obs = ObstacleStates(o.c, o.cd, o.cdd, o.radius, *shapes)
            sensed = rng.random(k) < 0.8
            u_ref = rng.uniform(1.5 * model.u_min, 1.5 * model.u_max)
            seen_rows.clear()
            fast = layer._scalar(model, None, obs, sensed, x, u_ref, 0.0)
            ref = python._scalar(model, model.kinematics(x), obs, sensed, x, u_ref, 0.0)
            assert (id(layer) in seen_rows) == (id(python) in seen_rows)
            if seen_rows:
                got, want = seen_rows[id(layer)], seen_rows[id(python)]
                for name in ("h", "lf", "lg", "gamma", "inside", "level", "offset"):
                    np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)
            for name, a, b in zip(ref._fields, ref, fast):
                if name == "res":
                    assert np.array_equal(a.u, b.u) and a[1:4] == b[1:4], (a, b)  # all but solve_us
                else:
                    np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=name)
            seen["inactive" if not ref.res.active else "arrays"] += 1
            seen["inside"] += int(np.asarray(ref.inside).any())
    assert min(seen.values()) > 20, seen  # both paths, the inside rows and both ends of decide were exercised
    # (decide's PYTHON answer leads to _decide, the path every tick of the reference layer takes)


def test_decide_reads_a_diamond_row_within_1e_9_of_tight_as_holding():
    """The UGV's coupled-input diamond rows at clip(u_ref) count as holding down to -1e-9 (``BINDING``),
    in ``row_kernel.decide`` as in ``_decide``: u_ref is drawn on the diamond's edge scaled by 1 + d,
    d within a few 1e-9 either side, on ticks where a cone row binds; limits_hold agrees tick for tick,
    and ticks with a diamond row just below tight (-1e-9 <= residual < 0) holding are among them."""
    layer, python = _layer("diff_drive_4x4", "c3bf", "braking", 1), _layer("diff_drive_4x4", "c3bf", "braking", 1)
    python._screen = None
    model, rng = layer.model, np.random.default_rng(5)
    a0, a1 = model.u_max.tolist()
    lg, b = model.input_rows()
    seen = collections.Counter()
    for _ in range(600):
        x = random_state(model, rng)
        x[3], x[4] = rng.uniform(0.2, 0.9), rng.uniform(-0.5, 0.5)  # within the speed limits
        p = np.array(model.pose(x)[:2])
        heading = np.array([math.cos(x[2]), math.sin(x[2])])
        obs = ObstacleStates((p + rng.uniform(0.9, 1.6) * heading)[None], np.zeros((1, 2)), np.zeros((1, 2)),
                             np.array([0.3]), np.array([[0.3, 0.3]]), np.zeros(1))  # ahead: the cone binds
        share = rng.uniform(0.0, 1.0)
        u_ref = np.array([-share * a0, rng.choice([-1.0, 1.0]) * (1.0 - share) * a1]) * (1.0 + rng.choice(
            [-3e-9, -1e-9, -5e-10, 0.0, 5e-10, 1e-9, 3e-9]))
        sensed = np.ones(1, dtype=bool)
        fast = layer._scalar(model, None, obs, sensed, x, u_ref, 0.0)
        ref = python._scalar(model, model.kinematics(x), obs, sensed, x, u_ref, 0.0)
        assert fast.limits_hold == ref.limits_hold and np.array_equal(fast.res.u, ref.res.u)
        if ref.res.active and fast.res.status != Status.EVASION:
            residual = (lg @ np.clip(u_ref, model.u_min, model.u_max) + b).min()
            seen["just below, holding" if -1e-9 <= residual < 0.0 and ref.limits_hold else
                 "below -1e-9, not holding" if residual < -1e-9 and not ref.limits_hold else "other"] += 1
    assert seen["just below, holding"] > 10 and seen["below -1e-9, not holding"] > 10, seen


@pytest.mark.parametrize("robot", ROBOTS)
def test_runs_with_the_compiled_decide_give_the_python_steps_traces(robot, monkeypatch):
    """Generated family scenes (every twelfth, both backups) on the kinematic plant: the trace with
    ``row_kernel.decide`` settling the active ticks equals, bit for bit, the trace with every active
    tick left to the Python steps (``SafetyFilter.solve`` and ``_decide``). Settled ticks with a backup
    row broken (the evasion asked after the compiled QP) and without are both among them."""
    from c3bf_mj import row_kernel
    from c3bf_mj.families import all_scenes

    compiled, settled = row_kernel.decide, []
    scenes = [fs.scenario for backup in ("braking", "none") for fs in all_scenes(robot, "kinematic", backup)][::12]
    for scn in scenes:
        monkeypatch.setattr(row_kernel, "decide", functools.partial(_settling, compiled, settled))
        fast = run(scn)
        monkeypatch.setattr(row_kernel, "decide", lambda *a: row_kernel.PYTHON)
        slow = run(scn)
        _assert_same_trace(fast.trace, slow.trace, scn.name)
    asked = sum(s == "evasion asked" for s in settled)
    assert sum(s != "python" for s in settled) > 500 and asked > 5, (asked, collections.Counter(settled))


def _settling(decide, log, *args):
    """``decide(*args)``, logging how it settled the tick: python, evasion asked or settled."""
    from c3bf_mj import row_kernel

    code = decide(*args)
    log.append("python" if code == row_kernel.PYTHON else "evasion asked" if args[-2][4] else "settled")
    return code


@pytest.mark.parametrize("robot", ROBOTS)
def test_speed_limit_scalar_rows_equal_rows(robot):
    spec = load_robot(robot)
    model = spec.control_model()
    rng = np.random.default_rng(3)
    for level in (0, 2):
        bar = SpeedLimits(spec.speed_limits(), 5.0, level=level)
        for _ in range(50):
            x = random_state(model, rng)
            ref = bar.rows(model, x, 0.0)
            fast = Rows.from_scalar(bar.scalar_rows(model, model.kinematics(x)), model.m)
            _assert_rows_close(ref, fast, tol=0.0)


@pytest.mark.parametrize("robot", ROBOTS)
def test_rk4_in_floats_is_bit_identical(robot):
    model = load_robot(robot).control_model(heading=0.4)
    rng = np.random.default_rng(4)
    for _ in range(300):
        x, u = random_state(model, rng), rng.uniform(model.u_min, model.u_max)
        fast = model.step_scalar(tuple(x.tolist()), tuple(u.tolist()), 0.01)
        np.testing.assert_array_equal(np.array(fast), model.step(x, u, 0.01))
    X = np.array([random_state(model, rng) for _ in range(50)])
    np.testing.assert_array_equal(model.reference_points(X), np.array([model.reference_point(x)[0] for x in X]))


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_footprint_clearance_of_one_state_in_floats_is_bit_identical(robot):
    """``manoeuvres.footprint_clearance`` of one state (the guard's first check) takes floats; the
    same numbers as its array path (two copies of the state), obstacles on the footprint included."""
    from c3bf_mj.manoeuvres import footprint_clearance

    spec = load_robot(robot)
    model = spec.control_model(heading=0.3)
    rng = np.random.default_rng(8)
    for _ in range(400):
        k = int(rng.integers(1, 8))
        x = random_state(model, rng)[None]
        centres = rng.normal(size=(1, k, 2)) * 1.5 + x[0, :2]
        centres[0, 0] = x[0, :2] if rng.random() < 0.2 else centres[0, 0]  # inside the footprint
        radii = rng.uniform(0.05, 0.8, k)
        one = footprint_clearance(spec, model, x, centres, radii)
        two = footprint_clearance(spec, model, np.vstack([x, x]), np.concatenate([centres, centres]), radii)
        assert one.tobytes() == two[:1].tobytes()


@pytest.mark.parametrize("robot", ROBOTS)
def test_closed_form_clearance_equals_polygon_distance(robot):
    fp = load_robot(robot).footprint
    rng = np.random.default_rng(5)
    obstacles = [Obstacle(f"o{i}", Ellipse(*rng.uniform(0.1, 1.0, 2)) if i % 2 else Circle(float(rng.uniform(0.1, 0.6))),
                          Static(tuple(rng.uniform(-2.0, 2.0, 2))), float(rng.uniform(-3.0, 3.0))) for i in range(8)]
    field = ObstacleField(obstacles)
    overlaps = 0
    for _ in range(300):
        pose = (*rng.uniform(-2.5, 2.5, 2), float(rng.uniform(-4.0, 4.0)))
        ref = field.polygon_clearances(fp, pose, 0.0)
        np.testing.assert_allclose(field.clearances(fp, pose, 0.0), ref, rtol=0, atol=1e-12)
        overlaps += int((ref < 0).any())
    assert overlaps > 10


def test_the_compiled_closed_forms_give_the_floats_of_their_python_source():
    """``clearance_kernel`` compiles ``geometry``'s closed forms: box to point and GJK from a box
    (or a disc) to an ellipse's polygon, equal float for float to the same functions interpreted."""
    from c3bf_mj import clearance_kernel as ck
    from c3bf_mj import geometry

    rng = np.random.default_rng(12)
    overlaps = 0
    for _ in range(2000):
        lo = rng.uniform(-1.0, 0.0, 2) if rng.random() < 0.8 else np.zeros(2)  # some discs (lo = hi)
        hi = lo + (rng.uniform(0.1, 1.0, 2) if lo.any() else 0.0)
        yaw = float(rng.uniform(-4.0, 4.0))
        box = (*lo.tolist(), *hi.tolist(), *rng.uniform(-2.0, 2.0, 2).tolist(), math.cos(yaw), math.sin(yaw))
        c1, c2 = rng.uniform(0.1, 1.0, 2).tolist()
        verts = geometry.ellipse_polygon(c1, c2, int(rng.choice([8, 64])))
        X, Y = rng.uniform(-2.0, 2.0, 2).tolist()
        yaw = float(rng.uniform(-4.0, 4.0))
        cs, sn = math.cos(yaw), math.sin(yaw)
        assert ck._box_point_distance(box, X, Y) == geometry.box_point_distance(box, X, Y)
        args = (box, verts, c1, c2, X, Y, cs, sn)
        fast, ref = ck._gjk(*args), geometry.gjk_box_ellipse(*args)
        assert fast == ref or (np.isnan(fast) and np.isnan(ref)), (fast, ref)
        overlaps += int(np.isnan(ref))
    assert 50 < overlaps < 1950  # both separated and overlapping pairs


@pytest.mark.parametrize("path", scenario_params())
def test_mujoco_pruned_clearance_is_the_minimum_over_every_pair(path, monkeypatch):
    """The compiled clearance (``mujoco_kernel.clearances``) and the plant's Python loop both give the
    minimum of ``mj_geomDistance`` over every robot-obstacle geom pair, bit for bit, as the robot
    drives about (near the obstacles too: their poses are moved onto its path)."""
    from c3bf_mj.plants import mujoco as plant_module
    from c3bf_mj.plants.mujoco import DIST_MAX, MujocoPlant
    from c3bf_mj.runner import initial_state

    scn = load_scenario(path)
    spec = scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    plant = MujocoPlant(scn, spec, model, initial_state(scn, spec))
    assert plant_module._kernel.AVAILABLE, "libmujoco's functions were not found: the compiled clearance is off"
    buf = np.zeros(6)
    for i in range(60):
        plant.measure(i * 0.01)
        if i % 20 == 10 and len(plant.mocap):  # an obstacle where the robot is: pairs near and overlapping
            plant.d.mocap_pos[plant.mocap[0], :2] = plant.d.xpos[plant.chassis, :2] + (0.3 * (i // 20), 0.0)
            plant.mj.mj_forward(plant.m, plant.d)
        want = [min(plant.mj.mj_geomDistance(plant.m, plant.d, int(r), int(o), DIST_MAX, buf)
                    for r in plant.robot_geoms for o in geoms) for geoms in plant.obstacle_geoms]
        monkeypatch.setattr(plant_module, "COMPILED", False)
        python = plant._clearance()
        monkeypatch.setattr(plant_module, "COMPILED", True)
        compiled = plant._clearance()
        assert python.tobytes() == compiled.tobytes() == np.array(want, dtype=float).tobytes()
        plant.apply(np.array([1.0, 0.3 * np.sin(i / 10)]), i * 0.01, 0.01)


@pytest.mark.parametrize("name, filter_type", [("unicycle_overtaking", "c3bf"), ("bicycle_multi_car", "c3bf"),
                                               ("point_mass_overtaking_tracked", "c3bf"), ("unicycle_braking", "none")])
def test_the_compiled_physics_steps_give_the_python_loops_run(name, filter_type, monkeypatch):
    """A MuJoCo run with ``mujoco_kernel`` (its compiled clearance and quiet physics steps, which call
    libmujoco directly) has the trace of the run through the plant's Python loops, bit for bit (the
    contacts of the unfiltered run among them); the compiled steps did run on most ticks, and the
    Python loop where the contact monitor watched."""
    from c3bf_mj import mujoco_kernel
    from c3bf_mj.plants import mujoco as plant_module
    from c3bf_mj.runner import initial_state

    scn = load_scenario(ROOT / "scenarios" / f"{name}.yaml").with_overrides(plant="mujoco", duration=6.0,
                                                                            filter_type=filter_type)
    calls = []
    real = mujoco_kernel.steps
    monkeypatch.setattr(mujoco_kernel, "steps", lambda *a: calls.append(a[4]) or real(*a))
    compiled = run(scn)
    monkeypatch.setattr(plant_module, "COMPILED", False)
    python = run(scn)
    # the physics data after each control period, obstacle poses included (a moving obstacle's pose
    # during the quiet steps shows in no trace)
    spec = scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    plants = [plant_module.MujocoPlant(scn, spec, model, initial_state(scn, spec)) for _ in range(2)]
    for i in range(50):
        for plant, flag in zip(plants, (True, False)):
            monkeypatch.setattr(plant_module, "COMPILED", flag)
            plant.measure(i * 0.01)
            plant.apply(compiled.trace.u[i], i * 0.01, 0.01)
        a, b = (p.d for p in plants)
        for name in ("qpos", "qvel", "mocap_pos", "mocap_quat", "sensordata", "time"):
            assert np.asarray(getattr(a, name)).tobytes() == np.asarray(getattr(b, name)).tobytes(), (i, name)
    ticks = len(set(calls))  # the ticks that stepped compiled (the verdict's replays of a contact step again)
    assert scn.ticks // 2 < ticks <= scn.ticks, ticks
    if filter_type == "none":
        assert compiled.summary["contacts"] > 0 and ticks < scn.ticks
    _assert_same_trace(compiled.trace, python.trace, scn.name)


def test_compiled_model_cache_gives_independent_copies():
    from c3bf_mj.plants.world import compose_world

    spec = load_robot("diff_drive_4x4")
    field = ObstacleField([Obstacle("post", Circle(0.3), Static((4.0, 0.0)))])
    a = compose_world(spec, field, 0.002)
    a.geom_size[:] *= 2.0
    b = compose_world(spec, field, 0.002)
    assert not np.array_equal(a.geom_size, b.geom_size)
    assert compose_world(spec, field, 0.001).opt.timestep == 0.001


# -- the exact 2-input QP against PIQP ----------------------------------------------------
def _random_qp(rng):
    lo = rng.uniform(-3.0, 1.0, 2)
    hi = lo + rng.uniform(0.2, 4.0, 2)
    u_feas = rng.uniform(lo, hi)
    if rng.random() < 0.3:  # on a bound or a corner
        j = rng.integers(0, 2)
        u_feas[j] = (lo, hi)[rng.integers(0, 2)][j]
    k = int(rng.integers(1, 12))
    lg = rng.normal(size=(k, 2)) * 10.0 ** rng.uniform(-1.0, 1.0, (k, 1))
    margin = rng.exponential(0.5, k) * np.linalg.norm(lg, axis=1)
    margin[rng.random(k) < 0.3] = 0.0  # tight at u_feas: degenerate vertices
    if rng.random() < 0.2:  # a duplicated and a parallel row
        lg = np.vstack([lg, lg[:1], 2.0 * lg[:1]])
        margin = np.concatenate([margin, margin[:1], 2.0 * margin[:1]])
    b = -lg @ u_feas + margin
    if rng.random() < 0.15:  # infeasible: a row that no u in the box meets
        lg = np.vstack([lg, [[1.0, 0.0]]])
        b = np.concatenate([b, [-hi[0] - 1.0]])
    return lo, hi, rng.uniform(lo - 3.0, hi + 3.0), lg, b


def _rows(lg, b):
    k = b.size
    return Rows(np.zeros(k), b.astype(float), np.asarray(lg, float).reshape(k, 2), np.zeros(k), np.zeros(k, dtype=bool))


def test_exact2_equals_piqp_on_random_and_degenerate_instances():
    """Same status and u to 1e-9 (bit for bit where both end on the same active set); where the
    rows conflict, exact2's own slack stages agree with PIQP's to PIQP's tolerance (test_qp2 checks
    them against the brute-force KKT point)."""
    rng = np.random.default_rng(6)
    statuses, identical, hard = set(), 0, 0
    for _ in range(1500):
        lo, hi, u_ref, lg, b = _random_qp(rng)
        rows = _rows(lg, b)
        brake = np.clip(np.zeros(2), lo, hi)
        for infeasible in ("slack", "brake"):
            ref = SafetyFilter(lo, hi, 14, infeasible).solve(u_ref, rows, brake)
            got = SafetyFilter(lo, hi, 14, infeasible, solver="exact2").solve(u_ref, rows, brake)
            assert got.status == ref.status and got.active == ref.active
            tol = 1e-4 * (1.0 + np.abs(ref.u).max()) if ref.status == Status.SLACK else 1e-9  # as test_qp2
            assert np.max(np.abs(got.u - ref.u)) <= tol, (got, ref, u_ref, lg, b, lo, hi)
            statuses.add(ref.status)
            if ref.status != Status.SLACK:
                hard += 1
                identical += np.array_equal(got.u, ref.u)
    assert {Status.INACTIVE, Status.SOLVED, Status.SLACK, Status.BRAKE} <= statuses
    assert identical > 0.9 * hard


def test_exact2_corner_with_three_tight_constraints():
    # rows u0 + u1 <= 1, u0 - u1 <= 1 and u0 <= 1 all tight at (1, 0); u_ref to the right of it
    lg, b = np.array([[-1.0, -1.0], [-1.0, 1.0], [-1.0, 0.0]]), np.array([1.0, 1.0, 1.0])
    for u_ref in ([3.0, 0.0], [3.0, 1e-12], [1.5, 0.2], [1.5, -0.2]):
        ref = SafetyFilter([-2.0, -2.0], [2.0, 2.0], 3).solve(np.array(u_ref), _rows(lg, b))
        got = SafetyFilter([-2.0, -2.0], [2.0, 2.0], 3, solver="exact2").solve(np.array(u_ref), _rows(lg, b))
        assert np.max(np.abs(got.u - ref.u)) <= 1e-9 and got.status == ref.status == Status.SOLVED


def test_inactive_check_defers_to_the_arrays_on_a_tight_row():
    f = SafetyFilter([-1.0, -1.0], [1.0, 1.0], 2)
    assert f.holds_at_clip([0.0, 0.0], [(1.0, 0.0)], [0.5]) is True
    assert f.holds_at_clip([0.0, 0.0], [(1.0, 0.0)], [-0.5]) is False
    assert f.holds_at_clip([0.0, 0.0], [(1.0, 0.0)], [1e-12]) is None
    assert f.holds_at_clip([np.nan, 0.0], [(1.0, 0.0)], [0.5]) is None


def test_solver_is_validated_and_exact2_reproduces_the_piqp_run():
    path = ROOT / "scenarios" / "unicycle_multi_static.yaml"
    scn = load_scenario(path).with_overrides(plant="kinematic")
    assert scn.filter.solver == "exact2"  # the default
    data = scn.model_dump(mode="json", exclude_none=True)
    data["filter"]["solver"] = "gurobi"
    with pytest.raises(C3BFError, match="filter.solver"):
        parse_scenario(data, "bad")
    data["filter"]["solver"] = "piqp"
    ref = run(parse_scenario(data, "piqp"))
    fast = run(scn)
    strip = lambda s: {k: v for k, v in s.items() if k not in TIMING_FIELDS}  # noqa: E731
    assert strip(fast.summary) == strip(ref.summary)
    # the slack ticks: exact2's exact stages against PIQP's (polished) answer
    np.testing.assert_allclose(fast.trace.u, ref.trace.u, rtol=0, atol=1e-9)


def test_contact_monitor_skip_counts_every_contact(monkeypatch):
    """The monitor's skip of control periods that cannot touch changes no count (a scene that
    collides, checked against the monitor watching every physics step)."""
    import c3bf_mj.plants.mujoco as mujoco_plant

    scn = load_scenario(ROOT / "scenarios" / "failures" / "unicycle_pure_c3bf_collides.yaml")
    scn = scn.model_copy(update={"duration": 2.0})
    skipping = run(scn).trace.contact_steps
    monkeypatch.setattr(mujoco_plant, "CONTACT_WATCH", 1e9)
    watching = run(scn).trace.contact_steps
    assert watching.sum() > 0
    np.testing.assert_array_equal(skipping, watching)


@pytest.mark.parametrize("robot", ROBOTS)
def test_manoeuvre_inputs_in_floats_equal_the_arrays(robot):
    from c3bf_mj.dynamics import Unicycle
    from c3bf_mj.manoeuvres import NAMES, _input_scalar, manoeuvre_input

    base = load_robot(robot).control_model(heading=0.4)
    models = [base]
    if isinstance(base, Unicycle):  # both the box and the coupled diamond
        models.append(Unicycle(base.l, -base.u_max, base.u_max, coupled=not base.coupled))
    rng = np.random.default_rng(5)
    for model in models:
        for _ in range(200):
            x = random_state(model, rng) * rng.choice([1e-4, 1.0, 10.0])
            x[rng.random(x.size) < 0.2] = 0.0
            for name in NAMES:
                fast = _input_scalar(model, name)(tuple(x.tolist()), 0.01)
                assert fast == tuple(manoeuvre_input(model, name, x, 0.01).tolist()), (model, name, x)


def test_field_centres_equal_states_at_each_time():
    from c3bf_mj.obstacles import ConstantVelocity, Waypoints

    field = ObstacleField([
        Obstacle("a", Circle(0.3), Static((1.0, 2.0))),
        Obstacle("b", Circle(0.2), ConstantVelocity((0.5, -1.0), (0.3, 0.7))),
        Obstacle("c", Ellipse(0.4, 0.2), Waypoints(((0.0, 0.0, 0.0), (2.0, 2.0, 1.0), (5.0, 3.0, -1.0)))),
    ])
    ts = np.linspace(0.0, 6.0, 37)
    np.testing.assert_array_equal(field.centres(ts), np.stack([field.states(t).c for t in ts]))


@pytest.mark.parametrize("robot", ROBOT_KINDS)
def test_a_manoeuvre_rollout_is_the_stepped_trajectory_after_rest_too(robot):
    """``manoeuvres.rollout`` repeats a fixed point instead of stepping it (at rest among moving obstacles
    the braking rollout runs on to t_end): every row must still be one step of the row before it."""
    from c3bf_mj.manoeuvres import NAMES, _input_scalar, rollout

    spec = load_robot(robot)
    model, limits = spec.control_model(), spec.speed_limits()
    rng = np.random.default_rng(3)
    rested = 0
    for _ in range(20):
        x = random_state(model, rng)
        for idx, (lo, hi) in limits.items():
            x[idx] = min(max(x[idx], lo), hi)
        for name in NAMES:
            X, ts = rollout(model, limits, name, x, 0.0, 3.0, 0.05, np.inf)
            assert ts.size == X.shape[0] and abs(ts[-1] - 3.0) < 1e-9
            prev = tuple(x.tolist())
            for row in X:
                nxt = list(model.step_scalar(prev, _input_scalar(model, name)(prev, 0.05), 0.05))
                for idx, (lo, hi) in limits.items():
                    nxt[idx] = min(max(nxt[idx], lo), hi)
                assert tuple(row.tolist()) == tuple(nxt)
                prev = tuple(nxt)
            rested += bool(np.all(X[-1] == X[-2]))
    assert rested > 0  # some rollouts did come to rest, so the repeated rows were checked


def _random_field(rng, k):
    """k circles within 3 m, some static, the rest at constant velocity up to 1 m/s."""
    from c3bf_mj.obstacles import ConstantVelocity

    obstacles = []
    for i in range(k):
        pos = tuple(rng.uniform(-3.0, 3.0, 2).tolist())
        motion = Static(pos) if rng.random() < 0.3 else ConstantVelocity(pos, tuple(rng.uniform(-1.0, 1.0, 2).tolist()))
        obstacles.append(Obstacle(f"o{i}", Circle(float(rng.uniform(0.1, 0.5))), motion))
    return ObstacleField(obstacles)


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_compiled_rollout_is_the_python_rollout(robot, monkeypatch):
    """``manoeuvres.clear_until`` by the Numba kernel and by Python: the same answer, the same last state
    and time bit for bit, with and without an ``exact`` re-check (the kernel resumes after each step
    it passes), on both the box and the coupled input sets of the unicycle."""
    import c3bf_mj.manoeuvres as mv
    from c3bf_mj.dynamics import Unicycle

    spec = load_robot(robot)
    base = spec.control_model(heading=0.4)
    models = [base]
    if isinstance(base, Unicycle):
        models.append(Unicycle(base.l, -base.u_max, base.u_max, coupled=not base.coupled))
    rng = np.random.default_rng(7)
    outcomes, rechecked = set(), 0

    def exact(x, t):  # a deterministic stand-in for the real shapes: 4 cm more room than the circles
        nonlocal rechecked
        rechecked += 1
        return mv.footprint_clearance(spec, model, x[None], field.centres([t]), field.radius)[0] + 0.04

    for model in models:
        for _ in range(40):
            field = _random_field(rng, int(rng.integers(1, 6)))
            x = random_state(model, rng)
            t, t_end, clear = float(rng.uniform(0.0, 2.0)), float(rng.uniform(0.3, 4.0)), float(rng.choice([0.0, 0.1]))
            for name in mv.NAMES:
                for check in (None, exact):
                    answers = []
                    for compiled in (False, True):
                        monkeypatch.setattr(mv, "COMPILED", compiled)
                        answers.append(mv.clear_until(spec, model, field, name, x, t, t + t_end, 0.05, clear, check))
                    py, nb = answers
                    assert (py is None) == (nb is None), (name, x)
                    if py is not None:
                        assert py[1] == nb[1] and np.array_equal(py[0], nb[0]), (name, x, py, nb)
                    outcomes.add(py is None)
    assert outcomes == {True, False} and rechecked > 0  # both answers, and the exact path, were exercised


def test_the_compiled_rollout_is_used_only_where_it_applies():
    """A registered robot's own model (a subclass) and a field with waypoint motions take the Python path."""
    from c3bf_mj import manoeuvre_kernel
    from c3bf_mj.dynamics import Unicycle
    from c3bf_mj.obstacles import Waypoints

    class Tuned(Unicycle):
        pass

    assert manoeuvre_kernel.model_args(Unicycle(0.1, [-1, -1], [1, 1])) is not None
    assert manoeuvre_kernel.model_args(Tuned(0.1, [-1, -1], [1, 1])) is None
    field = ObstacleField([Obstacle("w", Circle(0.2), Waypoints(((0.0, 0.0, 0.0), (1.0, 1.0, 0.0))))])
    assert field.linear_motion() is None
    assert _random_field(np.random.default_rng(0), 3).linear_motion() is not None


def test_the_compiled_rollout_has_one_signature_whatever_the_state_array():
    """A read-only or strided state is copied before the kernel: no second compilation (seconds each)."""
    import c3bf_mj.manoeuvres as mv
    from c3bf_mj import manoeuvre_kernel

    spec = load_robot("diff_drive_4x4")
    model, field = spec.control_model(), _random_field(np.random.default_rng(1), 2)
    x = np.zeros(5)
    x.setflags(write=False)
    mv.clear_until(spec, model, field, "brake", x, 0.0, 1.0, 0.05)
    mv.clear_until(spec, model, field, "swerve_left", np.zeros((5, 3))[:, 1], 0.0, 1.0, 0.05)
    assert len(manoeuvre_kernel.clear_until.signatures) == 1


def _waypoint_centre(points: np.ndarray, t: float) -> np.ndarray:
    """A waypoint motion's centre (2,) at t as arrays: the formulation ``Waypoints`` had before its floats."""
    i = int(np.searchsorted(points[:, 0], t, side="right") - 1)
    if t < points[0, 0] or t >= points[-1, 0]:
        return (points[0] if t < points[0, 0] else points[-1])[1:].copy()
    (t0, x0, y0), (t1, x1, y1) = points[i], points[i + 1]
    return np.array([x0, y0]) + np.array([x1 - x0, y1 - y0]) / (t1 - t0) * (t - t0)


def test_a_waypoint_motions_centre_in_floats_is_its_array_formula():
    """``Waypoints.centre`` (the MuJoCo plant poses waypoint obstacles with it at every physics step,
    and ``state`` takes its centre from it) gives the array formula's bits, before, between, on and
    after the waypoints."""
    from c3bf_mj.obstacles import Static, Waypoints

    rng = np.random.default_rng(9)
    for _ in range(300):
        times = np.sort(rng.uniform(0.0, 10.0, int(rng.integers(2, 6))))
        points = np.column_stack([times, rng.uniform(-5.0, 5.0, (times.size, 2))])
        motion = Waypoints(tuple(map(tuple, points.tolist())))
        for t in [*rng.uniform(-1.0, 11.0, 40).tolist(), *times.tolist()]:
            want = _waypoint_centre(points, t).tobytes()
            assert np.array(motion.centre(t)).tobytes() == want and motion.state(t)[0].tobytes() == want, t
    assert Static((1.0, 2.0)).centre(3.0) == (1.0, 2.0)  # the base class's: state(t)'s centre
