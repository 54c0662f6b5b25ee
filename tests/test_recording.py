"""recording.rrd read back with Rerun's own reader: entity paths, row counts on
sim_time, h against the summary, robot poses against the trace; tracker estimates
and cones drawn from them; --no-record; interrupted runs leave a readable file."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

import c3bf_mj.plants.kinematic as kinematic
from c3bf_mj import recording
from c3bf_mj.recording.series import ESTIMATE_ARROW_S
from c3bf_mj.cli import main
from c3bf_mj.robots import load_robot
from c3bf_mj.runner import run
from c3bf_mj.scenario import load_scenario, parse_scenario
from conftest import ROOT

UNICYCLE = ROOT / "scenarios" / "unicycle_overtaking.yaml"
CAR = ROOT / "scenarios" / "bicycle_overtaking.yaml"
TIMELINE = recording.TIMELINE


# -- reading with Rerun's reader ----------------------------------------------------------
class Rrd:
    """One .rrd opened with ``rerun.chunk.RrdReader``; columns through the dataframe API
    (DataFusion, ``rerun-sdk[catalog]``) or, without it, from the chunks' Arrow batches."""

    def __init__(self, path: Path):
        import rerun.chunk as rc

        self.reader = rc.RrdReader(path)
        self.store = self.reader.stream().collect()
        self.entities = {c.entity_path for c in self.store.schema().component_columns()}
        try:
            import datafusion  # noqa: F401

            self.dataframe = True
        except ImportError:
            self.dataframe = False

    def column(self, entity: str, component: str) -> tuple[np.ndarray, list]:
        """(sim_time ns (N,), values (N,) as Python lists) of a temporal component, time-ordered."""
        if self.dataframe:
            tb = self.store.reader(TIMELINE, contents=entity).to_arrow_table()
            name = f"{entity}:{component}"
            assert name in tb.column_names, (name, tb.column_names)
            values = tb[name].to_pylist()
            times = tb[TIMELINE].cast("int64").to_numpy()
            keep = [i for i, v in enumerate(values) if v is not None]
            order = np.argsort(times[keep], kind="stable")
            return times[keep][order], [values[keep[i]] for i in order]
        times, values = [], []
        for ch in self.reader.stream():
            if ch.entity_path == entity and not ch.is_static:
                rb = ch.to_record_batch()
                if component in rb.schema.names:
                    times += rb.column(TIMELINE).cast("int64").to_pylist()
                    values += rb.column(component).to_pylist()
        order = np.argsort(times, kind="stable")
        return np.asarray(times)[order], [values[i] for i in order]

    def static_strips(self, entity: str, component: str) -> list:
        """The last static value of a strips component (a list of strips, each a list of points)."""
        value = None
        for ch in self.reader.stream():
            if ch.entity_path == entity and ch.is_static:
                rb = ch.to_record_batch()
                if component in rb.schema.names:
                    value = rb.column(component).to_pylist()[-1]
        return value

    def static_text(self, entity: str) -> str:
        for ch in self.reader.stream():
            if ch.entity_path == entity and ch.is_static:
                rb = ch.to_record_batch()
                if "TextDocument:text" in rb.schema.names:
                    text = rb.column("TextDocument:text").to_pylist()[-1]
        return text[-1] if isinstance(text, list) else text


def _summary_json(text: str) -> dict:
    return json.loads(text.split("```json", 1)[1].rsplit("```", 1)[0])


def _robot_bodies(robot: str) -> dict[str, list[str]]:
    """Body name -> geom names of the robot, straight from its MJCF file."""
    m = mujoco.MjModel.from_xml_path(str(load_robot(robot).model_path))
    out = {}
    for b in range(1, m.nbody):
        geoms = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in np.flatnonzero(m.geom_bodyid == b)]
        out[mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)] = geoms
    return out


def _yaw(q_xyzw) -> float:
    x, y, z, w = q_xyzw
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


# -- the recording of a run ------------------------------------------------------------------
CASES = [
    pytest.param((UNICYCLE, "kinematic"), id="unicycle-kinematic"),
    pytest.param((UNICYCLE, "mujoco"), id="unicycle-mujoco"),
    pytest.param((CAR, "kinematic"), id="car-kinematic"),
    pytest.param((CAR, "mujoco"), id="car-mujoco"),
]


@pytest.fixture(scope="module", params=CASES)
def recorded(request, tmp_path_factory):
    path, plant = request.param
    scn = load_scenario(path).with_overrides(plant=plant).model_copy(update={"duration": 3.0})
    rrd = tmp_path_factory.mktemp("rec") / "recording.rrd"
    result = run(scn, recording.RecordingSink(rrd))
    assert result.error is None
    return scn, result, Rrd(rrd)


def test_entity_paths(recorded):
    scn, result, rrd = recorded
    names = [o.name for o in scn.obstacles]
    expected = {"/world/floor", "/world/reference_path", "/world/robot_trail", "/top/robot/footprint",
                "/top/robot", "/top/robot/sensing", "/top/trail", "/top/reference_path", "/plots/sensed", "/plots/lg_norm",
                "/plots/slack", "/plots/qp/active", "/plots/qp/status", "/plots/filter_us", "/plots/contacts",
                "/plots/speed", "/meta/scenario", "/meta/summary", "/meta/versions"}
    for n in names:
        expected |= {f"/world/obstacles/{n}", f"/world/obstacles/{n}/shape", f"/top/obstacles/{n}",
                     f"/top/cones/{n}", f"/top/cones/{n}/minus_v_rel", f"/plots/h/{n}", f"/plots/clearance/{n}"}
    spec = load_robot(scn.robot)
    for u in spec.control_model().input_names:
        expected.add(f"/plots/input/{u}")
    for body, geoms in _robot_bodies(scn.robot).items():
        expected.add(f"/world/robot/{body}")
        expected |= {f"/world/robot/{body}/{g}" for g in geoms}
    car = {"/plots/steering/beta", "/plots/steering/delta"}
    if spec.kind == "bicycle":
        expected |= car
    else:
        assert not car & rrd.entities
    missing = expected - rrd.entities
    assert not missing, f"missing entity paths: {sorted(missing)}"


def test_rows_on_sim_time(recorded):
    scn, result, rrd = recorded
    tr = result.trace
    ticks, instants = tr.u.shape[0], tr.t.shape[0]
    assert ticks == scn.ticks == 300
    name = scn.obstacles[0].name
    t_h, h = rrd.column(f"/plots/h/{name}", "Scalars:scalars")
    assert len(h) == ticks
    assert np.abs(t_h - tr.t[:ticks] * 1e9).max() <= 1.0  # ns; the SDK converts seconds to integer ns
    for entity, rows in [("/plots/input/a", ticks), ("/plots/qp/status", ticks), ("/plots/speed", instants),
                         ("/world/robot/chassis", instants), (f"/top/cones/{name}", ticks)]:
        component = {"/world/robot/chassis": "Transform3D:translation",
                     f"/top/cones/{name}": "LineStrips2D:strips"}.get(entity, "Scalars:scalars")
        assert len(rrd.column(entity, component)[1]) == rows, entity
    # u_ref and u* are the two series of an input
    _, a = rrd.column("/plots/input/a", "Scalars:scalars")
    np.testing.assert_array_equal(np.array(a), np.c_[tr.u_ref[:, 0], tr.u[:, 0]])


def test_min_h_equals_summary(recorded):
    scn, result, rrd = recorded
    tr = result.trace
    assert tr.sensed.any(), "the scene must sense its obstacle within 3 s"
    hs, sensed = [], []
    for i, o in enumerate(scn.obstacles):
        hs.append(np.array(rrd.column(f"/plots/h/{o.name}", "Scalars:scalars")[1])[:, 0])
    sensed = np.array(rrd.column("/plots/sensed", "Scalars:scalars")[1]) > 0.5
    logged = np.stack(hs, axis=1)
    assert abs(logged[sensed].min() - result.summary["min_h"]) <= 1e-9
    np.testing.assert_array_equal(sensed, tr.sensed)


def test_cones_drawn_exactly_when_sensed(recorded):
    scn, result, rrd = recorded
    name = scn.obstacles[0].name
    _, strips = rrd.column(f"/top/cones/{name}", "LineStrips2D:strips")
    drawn = np.array([len(s) > 0 for s in strips])
    np.testing.assert_array_equal(drawn, result.trace.sensed[:, 0])
    _, arrows = rrd.column(f"/top/cones/{name}/minus_v_rel", "Arrows2D:vectors")
    assert sum(len(a) for a in arrows) == int(result.trace.sensed[:, 0].sum())


def test_chassis_pose_matches_trace(recorded):
    scn, result, rrd = recorded
    x = result.trace.x
    _, trans = rrd.column("/world/robot/chassis", "Transform3D:translation")
    _, quat = rrd.column("/world/robot/chassis", "Transform3D:quaternion")
    assert len(trans) == x.shape[0]
    for i in (0, -1):
        np.testing.assert_allclose(np.array(trans[i][0])[:2], x[i, :2], atol=2e-5)  # float32 in the file
        if load_robot(scn.robot).kind != "point_mass":
            assert abs(_wrap(_yaw(quat[i][0]) - x[i, 2])) < 1e-5
    # the top-down view poses the footprint where the trace says the robot is
    _, top = rrd.column("/top/robot", "Transform3D:translation")
    _, top_q = rrd.column("/top/robot", "Transform3D:quaternion")
    model = load_robot(scn.robot).control_model(heading=scn.initial.theta)
    for i in (0, -1):
        px, py, th = model.pose(x[i])
        np.testing.assert_allclose(np.array(top[i][0])[:2], [px, py], atol=2e-5)
        assert abs(_wrap(_yaw(top_q[i][0]) - th)) < 1e-5


def test_metadata(recorded):
    scn, result, rrd = recorded
    summary = _summary_json(rrd.static_text("/meta/summary"))
    assert summary["min_h"] == result.summary["min_h"] and summary["complete"] is True
    assert yaml.safe_load(rrd.static_text("/meta/scenario").split("```yaml", 1)[1].rsplit("```", 1)[0])["name"] == scn.name
    assert "rerun-sdk" in rrd.static_text("/meta/versions")
    assert rrd.reader.blueprints(), "the file carries a default blueprint"


# -- obstacles seen through a tracker -----------------------------------------------------------
def tracked_scene(tracker: bool = True, margin_policy: str = "fixed"):
    """3 s, kinematic UGV; a cart ahead (sensed from the first measurement on) and a runner that
    leaves the 5 m sensing radius after about 0.8 s (known, no longer sensed). The tracker is
    coarse (5 Hz, 0.1 m noise, 0.3 s latency) so that estimate and truth differ visibly."""
    data = {
        "name": "tracked_short", "robot": "diff_drive_4x4", "plant": "kinematic", "duration": 3.0,
        "initial": {"x": 0.0, "y": 0.0, "theta": 0.0, "v": 1.0},
        "reference": {"type": "velocity_p", "v_des": 1.0, "k1": 1.0, "k2": 1.0},
        "filter": {"type": "c3bf", "gamma": 1.0, "sensing_radius": 5.0, "margin": 0.05, "margin_policy": margin_policy},
        "obstacles": [
            {"name": "cart", "shape": {"type": "ellipse", "semi_axes": [0.4, 0.25], "height": 1.0},
             "motion": {"type": "constant_velocity", "position": [4.0, 0.3], "velocity": [-0.2, 0.1]}},
            {"name": "runner", "shape": {"type": "circle", "radius": 0.3},
             "motion": {"type": "constant_velocity", "position": [3.0, 2.0], "velocity": [0.0, 3.0]}},
        ],
        "seed": 3,
    }
    if tracker:
        data["perception"] = {"obstacles": {"type": "tracker", "rate_hz": 5, "position_std": 0.1, "latency": 0.3}}
    return parse_scenario(data)


@pytest.fixture(scope="module", params=["fixed", "uncertainty"])
def tracked(request, tmp_path_factory):
    scn = tracked_scene(margin_policy=request.param)
    rrd = tmp_path_factory.mktemp("tracked") / "recording.rrd"
    result = run(scn, recording.RecordingSink(rrd))
    assert result.error is None
    return scn, result, Rrd(rrd)


def _circle_of(strip) -> tuple[np.ndarray, np.ndarray]:
    """Centre (2,) and radii (N,) of a closed circle strip (N + 1 points, the first repeated)."""
    p = np.array(strip, dtype=float)[:-1]
    centre = p.mean(axis=0)
    return centre, np.linalg.norm(p - centre, axis=1)


def test_tracker_estimates_recorded_once_known(tracked):
    scn, result, rrd = tracked
    tr = result.trace
    ticks = tr.u.shape[0]
    known = np.logical_or.accumulate(tr.sensed, axis=0)
    for i, name in enumerate(o.name for o in scn.obstacles):
        rows = np.flatnonzero(known[:, i])
        assert 0 < rows.size < ticks, "the first measurement arrives only after the 0.3 s latency"
        t_expected = tr.t[rows] * 1e9
        base = f"/top/estimates/{name}"
        for entity, component in [(base, "Points2D:positions"), (f"{base}/velocity", "Arrows2D:vectors"),
                                  (f"{base}/two_sigma_max_axis", "LineStrips2D:strips"),
                                  (f"/plots/estimate_error/{name}", "Scalars:scalars"),
                                  (f"/plots/sigma/{name}", "Scalars:scalars")]:
            t, values = rrd.column(entity, component)
            assert len(values) == rows.size, entity
            assert np.abs(t - t_expected).max() <= 1.0, entity
        c_hat, sigma = tr.obstacle_c_hat[rows, i], tr.obstacle_sigma[rows, i]
        _, pos = rrd.column(base, "Points2D:positions")
        np.testing.assert_allclose(np.array(pos)[:, 0], c_hat, atol=1e-5)  # float32 in the file
        _, origins = rrd.column(f"{base}/velocity", "Arrows2D:origins")
        _, vectors = rrd.column(f"{base}/velocity", "Arrows2D:vectors")
        np.testing.assert_allclose(np.array(origins)[:, 0], c_hat, atol=1e-5)
        np.testing.assert_allclose(np.array(vectors)[:, 0], ESTIMATE_ARROW_S * tr.obstacle_cd_hat[rows, i],
                                   atol=1e-5)
        _, rings = rrd.column(f"{base}/two_sigma_max_axis", "LineStrips2D:strips")
        for j in (0, rows.size // 2, -1):
            centre, radii = _circle_of(rings[j][0])
            np.testing.assert_allclose(centre, c_hat[j], atol=1e-5)
            np.testing.assert_allclose(radii, 2.0 * sigma[j], atol=1e-5)
        _, err = rrd.column(f"/plots/estimate_error/{name}", "Scalars:scalars")
        np.testing.assert_allclose(np.array(err)[:, 0], np.linalg.norm(c_hat - tr.obstacle_c[rows, i], axis=1), atol=1e-12)
        _, sg = rrd.column(f"/plots/sigma/{name}", "Scalars:scalars")
        np.testing.assert_array_equal(np.array(sg)[:, 0], sigma)
        assert (sigma > 0).all()
    # the runner is still known (and drawn) after it has left the sensing radius
    assert (known[:, 1] & ~tr.sensed[:, 1]).any()


def test_cones_drawn_from_the_estimate(tracked):
    """The logged cone's circle is centred on obstacle_c_hat (not on the truth), its radius is the
    one the filter used (grown by runner.inflate under the uncertainty policy), its edges are
    tangent to that circle, and -v_rel uses the estimated velocity."""
    from c3bf_mj.barriers import ObstacleStates
    from c3bf_mj.runner import inflate

    scn, result, rrd = tracked
    tr = result.trace
    spec = load_robot(scn.robot)
    model = spec.control_model(heading=scn.initial.theta)
    field = scn.obstacle_field()
    r0 = field.radius + spec.robot_radius + scn.filter.margin
    i = 0  # the cart: sensed from its first measurement to the end
    sensed = np.flatnonzero(tr.sensed[:, i])
    assert sensed.size > 100
    err = np.linalg.norm(tr.obstacle_c_hat[sensed, i] - tr.obstacle_c[sensed, i], axis=1)
    assert err.max() > 0.05, "the scene must make estimate and truth differ"
    _, strips = rrd.column("/top/cones/cart", "LineStrips2D:strips")
    _, vectors = rrd.column("/top/cones/cart/minus_v_rel", "Arrows2D:vectors")
    vectors = [v for v in vectors if len(v)]
    edges_seen = 0
    for n, j in enumerate(sensed):
        c_hat, cd_hat = tr.obstacle_c_hat[j], tr.obstacle_cd_hat[j]
        p_ref, v_ref = model.reference_point(tr.x_hat[j])[0], model.reference_velocity(tr.x_hat[j])[0]
        r = r0.copy()
        if scn.filter.margin_policy == "uncertainty":  # per tick, as the runner does it
            obs = ObstacleStates(c_hat, cd_hat, np.zeros_like(c_hat), field.radius.copy())
            r = inflate(obs, scn, tr.obstacle_sigma[j], p_ref, v_ref).radius + spec.robot_radius + scn.filter.margin
        centre, radii = _circle_of(strips[j][-1])
        np.testing.assert_allclose(centre, c_hat[i], atol=2e-5)
        np.testing.assert_allclose(radii, r[i], atol=2e-5)
        if len(strips[j]) == 2:  # outside the circle: [tip, apex, tip] tangent to it
            tip1, apex, tip2 = np.array(strips[j][0], dtype=float)
            np.testing.assert_allclose(apex, p_ref, atol=2e-5)
            for tip in (tip1, tip2):
                d = tip - apex
                dist = abs(d[0] * (c_hat[i] - apex)[1] - d[1] * (c_hat[i] - apex)[0]) / np.linalg.norm(d)
                assert abs(dist - r[i]) < 1e-4, (j, dist, r[i])
            edges_seen += 1
        np.testing.assert_allclose(vectors[n][0], -(cd_hat[i] - v_ref), atol=2e-5)
    assert edges_seen > 100
    if scn.filter.margin_policy == "uncertainty":
        _, first = _circle_of(strips[sensed[0]][-1])
        assert first.mean() > r0[i] + 0.05, "the grown radius is what is drawn"


def test_trail_is_the_truth_and_cones_start_at_the_records_apex(tmp_path):
    """With noise on the robot's state estimate, x̂ differs from x: the trail (2D and 3D) is the true
    robot's reference point at every instant, while the cones start at the record's apex (the
    reference point of x̂), the drawings' split documented in Scene.log_final and figures._trajectory."""
    data = yaml.safe_load(UNICYCLE.read_text())
    data.update(plant="kinematic", duration=3.0, perception={"robot": {"position_std": 0.05}})
    scn = parse_scenario(data, "<test>")
    result = run(scn, recording.RecordingSink(tmp_path / "recording.rrd"))
    assert result.error is None
    tr, rrd = result.trace, Rrd(tmp_path / "recording.rrd")
    truth = load_robot(scn.robot).control_model(heading=scn.initial.theta).reference_points(tr.x)
    (trail,) = rrd.static_strips("/top/trail", "LineStrips2D:strips")
    np.testing.assert_allclose(np.array(trail), truth, atol=2e-5)
    (trail3d,) = rrd.static_strips("/world/robot_trail", "LineStrips3D:strips")
    np.testing.assert_allclose(np.array(trail3d)[:, :2], truth, atol=2e-5)
    ticks = tr.u.shape[0]
    off = np.linalg.norm(tr.apex - truth[:ticks], axis=1)
    assert off.max() > 0.05, "the scene must make the estimate and the truth differ"
    _, strips = rrd.column("/top/cones/cart", "LineStrips2D:strips")
    tips = [(j, np.array(s[0], dtype=float)[1]) for j, s in enumerate(strips) if len(s) == 2]
    assert len(tips) > 20
    for j, tip in tips:
        np.testing.assert_allclose(tip, tr.apex[j], atol=2e-5)


def test_no_estimates_with_ground_truth(recorded):
    """Ground truth: no estimate entities, and the cone is about the true centre."""
    scn, result, rrd = recorded
    assert scn.perception.obstacles.type == "ground_truth"
    extra = {e for e in rrd.entities if e.startswith(("/top/estimates", "/plots/estimate_error", "/plots/sigma"))}
    assert not extra, sorted(extra)
    tr = result.trace
    name = scn.obstacles[0].name
    _, strips = rrd.column(f"/top/cones/{name}", "LineStrips2D:strips")
    for j in np.flatnonzero(tr.sensed[:, 0])[[0, -1]]:
        np.testing.assert_allclose(_circle_of(strips[j][-1])[0], tr.obstacle_c[j, 0], atol=2e-5)


@pytest.mark.parametrize("tracker", [True, False])
def test_blueprint_has_the_estimate_panel_only_with_a_tracker(tracker):
    scn = tracked_scene(tracker=tracker)
    grid = recording.Scene(scn, load_robot(scn.robot)).blueprint().root_container.contents[1]
    names = [getattr(v, "name", None) for v in grid.contents]
    assert ("tracker: |c_hat - c| and sigma (m)" in names) == tracker, names


def test_known_ticks_across_chunks():
    sensed = np.zeros((10, 2), dtype=bool)
    sensed[3, 0] = sensed[6:8, 1] = True
    whole = recording.known_ticks(sensed, 0, 10)
    np.testing.assert_array_equal(whole, np.logical_or.accumulate(sensed, axis=0))
    np.testing.assert_array_equal(np.vstack([recording.known_ticks(sensed, a, b) for a, b in [(0, 4), (4, 7), (7, 10)]]),
                                  whole)


# -- the series table is the one source of the logging and of the blueprint --------------------
def _views(container):
    for c in getattr(container, "contents", None) or []:
        if hasattr(c, "origin"):
            yield c
        else:
            yield from _views(c)


def _temporal_entities(rrd) -> set[str]:
    return {ch.entity_path for ch in rrd.reader.stream() if not ch.is_static}


def _check_table_is_the_source(scn, rrd):
    """Every blueprint view shows logged entities; every time-varying entity in the file is a
    series of the table; the time-series panels show exactly the table's paths with a panel."""
    scene = recording.Scene(scn, load_robot(scn.robot))
    table = {"/" + s.path: s for s in scene.table}
    logged = _temporal_entities(rrd)
    assert logged <= set(table), f"logged but not in the table: {sorted(logged - set(table))}"
    assert set(table) <= logged, f"in the table but never logged: {sorted(set(table) - logged)}"
    views = list(_views(scene.blueprint().root_container))
    shown = set()
    for v in views:
        origin = "/" + str(v.origin).strip("/")
        if type(v).__name__ == "TimeSeriesView":
            paths = {"/" + p for p in v.contents}
            assert paths <= logged, (v.name, sorted(paths - logged))
            shown |= paths
        else:
            scope = origin if origin != "/" else "/" + str(v.contents).strip("/*")
            assert any(e == scope or e.startswith(scope.rstrip("/") + "/") for e in rrd.entities), (v.name, scope)
    assert shown == {p for p, s in table.items() if s.panel is not None}
    assert "/plots/filter_us" in table and table["/plots/filter_us"].panel is None


def test_blueprint_and_logging_come_from_the_table(recorded):
    scn, _, rrd = recorded
    _check_table_is_the_source(scn, rrd)


def test_blueprint_and_logging_come_from_the_table_with_a_tracker(tracked):
    scn, _, rrd = tracked
    _check_table_is_the_source(scn, rrd)


@pytest.mark.parametrize("filter_type", ["ellipse", "hocbf"])
def test_filters_without_a_cone_draw_none(tmp_path, filter_type):
    """The ellipse and HOCBF barriers use an inflated ellipse at the axle, not a cone: no cone entities."""
    scn = load_scenario(UNICYCLE).with_overrides(plant="kinematic", filter_type=filter_type)
    scn = scn.model_copy(update={"duration": 1.0})
    run(scn, recording.RecordingSink(tmp_path / "r.rrd"))
    rrd = Rrd(tmp_path / "r.rrd")
    assert not {e for e in rrd.entities if e.startswith("/top/cones")}
    assert "/plots/h/cart" in rrd.entities
    _check_table_is_the_source(scn, rrd)


# -- batches the sink asks the models for, against their per-state methods ---------------------
@pytest.mark.parametrize("robot", ["diff_drive_4x4", "ackermann_1_10", "point_mass"])
def test_vectorised_helpers_match_models(robot):
    spec = load_robot(robot)
    model = spec.control_model(heading=0.3)
    X = np.random.default_rng(0).normal(size=(50, model.n))
    np.testing.assert_allclose(model.reference_points(X), [model.reference_point(x)[0] for x in X], atol=1e-12)
    np.testing.assert_allclose(model.reference_velocities(X), [model.reference_velocity(x)[0] for x in X], atol=1e-12)
    np.testing.assert_allclose(model.speeds(X), [model.speed(x) for x in X], atol=1e-12)
    np.testing.assert_allclose(np.stack(model.poses(X), axis=1), [model.pose(x) for x in X], atol=1e-12)
    # body poses: the numpy fast path (only the root moves) equals mj_kinematics per row
    bodies = recording.Scene(load_scenario(UNICYCLE).model_copy(update={"robot": robot}), spec).bodies
    qpos = np.array([spec.qpos(x) for x in X])
    fast = bodies.poses(qpos)
    bodies.root_q = None
    slow = bodies.poses(qpos)
    np.testing.assert_allclose(fast[0], slow[0], atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(fast[1] * slow[1], axis=-1)), 1.0, atol=1e-12)


# -- the command line -------------------------------------------------------------------------
def _short_scenario(tmp_path: Path, src: Path = UNICYCLE, duration: float = 2.0) -> Path:
    data = yaml.safe_load(src.read_text())
    data["duration"] = duration
    f = tmp_path / src.name
    f.write_text(yaml.safe_dump(data))
    return f


def test_no_record_writes_no_rrd(tmp_path):
    scen = _short_scenario(tmp_path)
    name = load_scenario(scen).name
    assert main(["run", str(scen), "--plant", "kinematic", "--no-record", "--out", str(tmp_path / "a")]) == 0
    assert (tmp_path / "a" / name / "summary.json").exists()
    assert not list((tmp_path / "a").rglob("*.rrd"))
    assert main(["run", str(scen), "--plant", "kinematic", "--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "b" / name / "recording.rrd").is_file()


def _interrupt_after(monkeypatch, n: int, exc: BaseException) -> None:
    apply = kinematic.KinematicPlant.apply
    calls = {"n": 0}

    def failing(self, *args, **kwargs):  # apply(u, t, dt[, estimate])
        calls["n"] += 1
        if calls["n"] > n:
            raise exc
        return apply(self, *args, **kwargs)

    monkeypatch.setattr(kinematic.KinematicPlant, "apply", failing)


def test_interrupted_run_leaves_readable_rrd(tmp_path, monkeypatch, capsys):
    scen = _short_scenario(tmp_path, duration=5.0)
    name = load_scenario(scen).name
    done = 137
    _interrupt_after(monkeypatch, done, KeyboardInterrupt())
    assert main(["run", str(scen), "--plant", "kinematic", "--out", str(tmp_path / "out")]) == 130
    assert "interrupted" in capsys.readouterr().err
    folder = tmp_path / "out" / name
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["complete"] is False and "interrupted" in summary["reason"] and summary["ticks"] == done
    rrd = Rrd(folder / "recording.rrd")
    t, h = rrd.column("/plots/h/cart", "Scalars:scalars")
    assert len(h) == done
    assert len(rrd.column("/world/robot/chassis", "Transform3D:translation")[1]) == done + 1
    meta = _summary_json(rrd.static_text("/meta/summary"))
    assert meta["complete"] is False and meta["reason"] == summary["reason"]


def test_exception_in_loop_leaves_readable_rrd(tmp_path, monkeypatch):
    scen = _short_scenario(tmp_path, duration=5.0)
    name = load_scenario(scen).name
    _interrupt_after(monkeypatch, 60, RuntimeError("actuator on fire"))
    with pytest.raises(RuntimeError, match="on fire"):
        main(["run", str(scen), "--plant", "kinematic", "--out", str(tmp_path / "out")])
    folder = tmp_path / "out" / name
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["complete"] is False and "RuntimeError" in summary["reason"]
    rrd = Rrd(folder / "recording.rrd")
    assert len(rrd.column("/plots/slack", "Scalars:scalars")[1]) == 60


def test_rrd_address():
    assert recording.rrd_address("") == recording.DEFAULT_ADDRESS
    assert recording.rrd_address("10.0.0.2:9877") == "rerun+http://10.0.0.2:9877/proxy"
    assert recording.rrd_address("rerun+http://h:1/proxy") == "rerun+http://h:1/proxy"


def test_ctrl_c_is_held_until_a_batch_is_written():
    import os
    import signal

    seen = []
    with pytest.raises(KeyboardInterrupt):
        with recording.deferred():  # c3bf_mj.signals.deferred, which the sink writes batches in
            os.kill(os.getpid(), signal.SIGINT)
            seen.append("after the signal, still writing")
    assert seen
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.filterwarnings("ignore:RRD file has no footer")
def test_connect_streams_live_to_a_viewer_server(tmp_path):
    """--connect ADDRESS: the same rows reach a running Rerun server (``rerun --save``
    stands in for the viewer) as the file."""
    import os
    import shutil
    import signal
    import socket
    import subprocess
    import time

    exe = shutil.which("rerun")
    if exe is None:
        pytest.skip("the rerun CLI is not on PATH")
    port = _free_port()
    live = tmp_path / "live.rrd"
    # own session: `rerun` may be a wrapper that starts the real binary as a child; stop both
    server = subprocess.Popen([exe, "--port", str(port), "--save", str(live)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True,
                              env={**os.environ, "XDG_RUNTIME_DIR": str(tmp_path)})
    try:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                time.sleep(0.1)
        else:
            pytest.fail("rerun --save did not start listening")
        scn = load_scenario(UNICYCLE).with_overrides(plant="kinematic").model_copy(update={"duration": 1.0})
        run(scn, recording.RecordingSink(tmp_path / "file.rrd", connect=f"127.0.0.1:{port}"))
        time.sleep(1.0)
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=20)
    for path in (tmp_path / "file.rrd", live):
        assert len(Rrd(path).column("/plots/h/cart", "Scalars:scalars")[1]) == 100, path.name


def test_connect_without_viewer_warns_and_still_records(tmp_path, capsys):
    scn = load_scenario(UNICYCLE).with_overrides(plant="kinematic").model_copy(update={"duration": 0.5})
    run(scn, recording.RecordingSink(tmp_path / "r.rrd", connect=f"127.0.0.1:{_free_port()}"))
    assert "no Rerun viewer" in capsys.readouterr().err
    assert len(Rrd(tmp_path / "r.rrd").column("/plots/slack", "Scalars:scalars")[1]) == 50


@pytest.mark.parametrize("flush_every_s", [0.0, 0.25])
def test_ctrl_c_during_a_write_keeps_file_and_trace_in_step(tmp_path, flush_every_s):
    """Ctrl-C held during a write surfaces as the sink's chunk() returns; the runner then
    measures the state after the last finished tick, so every finished tick is kept, in the
    trace and in the file alike."""

    class InterruptedSink(recording.RecordingSink):
        calls = 0

        def chunk(self, trace, start, stop):
            super().chunk(trace, start, stop)
            InterruptedSink.calls += 1
            if InterruptedSink.calls == 3:
                raise KeyboardInterrupt

    scn = load_scenario(UNICYCLE).with_overrides(plant="kinematic").model_copy(update={"duration": 4.0})
    result = run(scn, InterruptedSink(tmp_path / "r.rrd", flush_every_s=flush_every_s))
    assert isinstance(result.error, KeyboardInterrupt)
    ticks = result.trace.u.shape[0]
    assert ticks == 150  # 3 chunks of 50 ticks, all kept
    rrd = Rrd(tmp_path / "r.rrd")
    assert len(rrd.column("/plots/slack", "Scalars:scalars")[1]) == ticks
    assert len(rrd.column("/plots/speed", "Scalars:scalars")[1]) == ticks + 1
    _, h = rrd.column("/plots/h/cart", "Scalars:scalars")
    np.testing.assert_array_equal(np.array(h)[:, 0], result.trace.h[:, 0])
