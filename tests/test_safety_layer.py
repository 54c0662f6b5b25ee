"""The safety layer's per-tick record (issue 12 item 2): what the trace stores is the record, and
the record holds what the barrier, the QP and the perception gave (cone geometry, rows, truth)."""

from __future__ import annotations


import numpy as np
import pytest

from c3bf_mj.runner import Estimator, initial_state, run
from c3bf_mj.safety_layer import BINDING, SafetyLayer, TickRecord, obstacle_barrier
from c3bf_mj.scenario import parse_scenario
from c3bf_mj.status import Status


def _scene(filter_type="c3bf", **extra):
    data = {
        "name": "layered", "robot": "diff_drive_4x4", "plant": "kinematic", "duration": 4.0,
        "initial": {"v": 1.0}, "reference": {"type": "velocity_p", "v_des": 1.0},
        "filter": {"type": filter_type, "sensing_radius": 3.0},
        "obstacles": [
            {"name": "ahead", "shape": {"type": "circle", "radius": 0.3},
             "motion": {"type": "static", "position": [3.0, 0.1]}},
            {"name": "far", "shape": {"type": "circle", "radius": 0.3},
             "motion": {"type": "constant_velocity", "position": [9.0, -2.0], "velocity": [-0.5, 0.3]}},
        ],
    }
    data.update(extra)
    return parse_scenario(data)


NOISY = {"perception": {"robot": {"position_std": 0.02, "latency": 0.03},
                        "obstacles": {"type": "tracker", "rate_hz": 20, "position_std": 0.03}},
         "filter": {"type": "c3bf", "sensing_radius": 3.0, "margin_policy": "uncertainty"}}
CASES = {"c3bf": _scene(), "none": _scene("none"), "ellipse": _scene("ellipse"), "noisy": _scene(**NOISY)}


@pytest.fixture(scope="module", params=sorted(CASES))
def ran(request):
    scn = CASES[request.param]
    return request.param, scn, run(scn)


def _replay(scn, tr) -> list[TickRecord]:
    """A fresh layer ticked along the run's (t, x, x_hat, u_ref): the same records."""
    spec = scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    est = Estimator(scn, model, initial_state(scn, spec))
    layer = SafetyLayer(scn, spec, model, scn.obstacle_field(), estimated=not est.exact)
    return [layer.tick(float(tr.t[i]), tr.x[i], tr.x_hat[i], tr.u_ref[i]) for i in range(tr.u.shape[0])]


def test_the_trace_stores_the_records_column_wise(ran):
    name, scn, res = ran
    tr = res.trace
    records = _replay(scn, tr)
    assert len(records) == tr.u.shape[0] > 100
    for field in TickRecord._fields:
        if field in ("t", "x", "filter_us"):
            continue
        col = np.array([getattr(r, field) for r in records])
        np.testing.assert_array_equal(col, getattr(tr, field), err_msg=f"{name}: {field}")
    with pytest.raises(AttributeError):
        records[0].u = np.zeros(2)


def test_the_record_holds_the_cones_the_barrier_used(ran):
    name, scn, res = ran
    tr, spec = res.trace, scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    np.testing.assert_allclose(tr.apex, model.reference_points(tr.x_hat), atol=1e-12)
    np.testing.assert_allclose(tr.v_rel, tr.obstacle_cd_hat - model.reference_velocities(tr.x_hat)[:, None], atol=1e-12)
    if name == "ellipse":  # an inflated ellipse at the axle: no cone
        assert np.isnan(tr.cone_r).all()
        return
    r0 = obstacle_barrier(scn, spec).radius_of(scn.obstacle_field().radius)
    if name == "noisy":  # grown by k sigma + closing speed x latency, never shrunk
        assert (tr.cone_r >= r0 - 1e-12).all() and (tr.cone_r > r0 + 1e-3).any()
    else:
        np.testing.assert_allclose(tr.cone_r, np.broadcast_to(r0, tr.cone_r.shape), atol=1e-12)


def test_rows_are_recorded_where_the_qp_had_them(ran):
    name, scn, res = ran
    tr, spec = res.trace, scn.robot_spec()
    model = spec.control_model(heading=scn.initial.theta)
    assert tr.sensed.any() and (~tr.sensed).any()
    if name == "none":  # the pass-through: clip(u_ref), no row, but the C3BF values are recorded
        assert np.isnan(tr.row_offset).all() and not tr.row_active.any() and not tr.active.any()
        np.testing.assert_array_equal(tr.u, np.clip(tr.u_ref, model.u_min, model.u_max))
        assert (tr.status == Status.INACTIVE).all() and np.isfinite(tr.h).all()
        return
    assert np.array_equal(np.isfinite(tr.row_offset), tr.sensed)
    assert tr.active.any() and tr.row_active.any()
    assert not (tr.row_active & ~tr.active[:, None]).any() or name == "ellipse"
    # each row is the barrier's own, recomputed on the recorded measurement; active rows bind at u*
    barrier, field = obstacle_barrier(scn, spec), scn.obstacle_field()
    for i in np.flatnonzero(tr.sensed.any(axis=1))[::7]:
        if name == "noisy":
            continue  # the rows used the grown radii; their offsets are checked by the replay
        rows = barrier.rows(model, tr.x_hat[i], float(tr.t[i]), field.states(float(tr.t[i])))
        s = tr.sensed[i]
        np.testing.assert_allclose(tr.row_offset[i, s], rows.offset[s], rtol=1e-9, atol=1e-9)
        residual = rows.slack_at(tr.u[i])[s]
        assert (residual[tr.row_active[i, s]] <= BINDING + 1e-9).all()
        assert (residual[~tr.row_active[i, s]] > BINDING - 1e-9).all()


def test_h_true_is_the_barrier_on_the_truth(ran):
    name, scn, res = ran
    tr, spec = res.trace, scn.robot_spec()
    if name != "noisy":  # the estimate is the state: nothing to evaluate twice
        np.testing.assert_array_equal(tr.h_true, tr.h)
        return
    model = spec.control_model(heading=scn.initial.theta)
    barrier, field = obstacle_barrier(scn, spec), scn.obstacle_field()
    on = np.flatnonzero(tr.sensed.any(axis=1))
    assert on.size > 50 and not np.allclose(tr.h_true[on], tr.h[on])
    for i in on[::11]:
        want = barrier.value_and_gradient(model, tr.x[i], float(tr.t[i]), field.states(float(tr.t[i])))[0]
        np.testing.assert_array_equal(tr.h_true[i], want)
    off = np.setdiff1d(np.arange(tr.u.shape[0]), on)
    np.testing.assert_array_equal(tr.h_true[off], tr.h[off])
