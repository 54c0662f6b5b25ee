"""The recording's table of series: every time-varying entity, once.

A :class:`Series` names its entity path, the trace rows it has (instants or ticks),
its style (the static archetype logged once at start: ``SeriesLines`` for a plot, draw
order and colours for a drawing), how its columns come from the trace, and the panel
of the default blueprint that shows it. The sink's logging (styles at start, columns
per batch) and the blueprint's time-series panels are both generated from this table.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np

from c3bf_mj.recording.draw import (
    ARROW_RGBA, ESTIMATE_RGBA, REFERENCE_RGB, SIGMA_RGBA, arrows_where, cone_strips, part, planar_pose, rings,
    series_color, tangent_edges,
)
from c3bf_mj.status import Status

INSTANT, TICK = "instant", "tick"
ESTIMATE_ARROW_S = 1.0  # s of travel the estimated-velocity arrow shows


@dataclass(frozen=True)
class Series:
    """One time-varying entity. ``columns(batch)`` returns (rows, component columns): rows
    None for every row of the batch, else the row indices (into the batch) the columns have."""

    path: str
    rows: str  # INSTANT (the trace's T instants) or TICK (its control ticks)
    columns: Callable[["Batch"], tuple[np.ndarray | None, object]]
    style: object | None = None  # static archetype logged once at the path, or None
    panel: str | None = None  # title of the blueprint's time-series panel, None: the 3D / top-down views


class Batch:
    """Rows [lo, hi) of the trace (instants or ticks) and what the series derive from them,
    each computed once per batch."""

    def __init__(self, scene, tr, lo: int, hi: int):
        self.scene, self.tr, self.lo, self.hi = scene, tr, lo, hi

    def __getattr__(self, name: str):  # trace fields, sliced to the batch
        return getattr(self.tr, name)[self.lo:self.hi]

    @cached_property
    def body_poses(self):
        return self.scene.bodies.poses(self.qpos)

    @cached_property
    def pose(self):
        return self.scene.model.poses(self.x)

    @cached_property
    def cone_edges(self):
        """Per obstacle: the cone's tangent edges and whether the apex is outside its circle."""
        c, r = self.obstacle_c_hat, self.cone_r
        return [tangent_edges(self.apex, c[:, i], r[:, i]) for i in range(r.shape[1])]

    @cached_property
    def coned(self):
        """(rows, k) bool: sensed, with a cone (the layer recorded its radius)."""
        return self.sensed & np.isfinite(self.cone_r)

    @cached_property
    def known(self):
        return known_ticks(self.tr.sensed, self.lo, self.hi)

    @cached_property
    def estimate_error(self):
        return np.linalg.norm(self.obstacle_c_hat - self.obstacle_c, axis=2)


def known_ticks(sensed: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """(hi - lo, k) bool: the obstacle is sensed at the tick or was at an earlier one."""
    return np.logical_or.accumulate(sensed[lo:hi], axis=0) | sensed[:lo].any(axis=0)


def _lines(names, colors, widths=None):
    import rerun as rr

    return rr.SeriesLines(names=list(names), colors=list(colors), **({} if widths is None else {"widths": widths}))


def _scalars(value: Callable) -> Callable:
    import rerun as rr

    return lambda b: (None, rr.Scalars.columns(scalars=value(b)))


def _known_scalars(i: int, value: Callable) -> Callable:
    import rerun as rr

    def columns(b):
        rows = np.flatnonzero(b.known[:, i])
        return rows, rr.Scalars.columns(scalars=value(b)[rows, i])

    return columns


def plot(path, rows, value, label, color, panel, widths=None) -> Series:
    """A one-line plot of ``value(batch)`` (n,)."""
    return Series(path, rows, _scalars(value), _lines([label], [color], widths), panel)


def series_table(scene) -> list[Series]:
    """Every series of ``scene`` (a :class:`c3bf_mj.recording.scene.Scene`), in panel order."""
    import rerun as rr

    obs, tracking = scene.obs_names, scene.tracking and scene.k > 0
    table: list[Series] = []
    add = table.append
    # -- drawings: the 3D scene and the top-down view -------------------------------------
    for b, path in enumerate(scene.bodies.paths):
        add(Series(path, INSTANT, lambda bt, b=b: (None, rr.Transform3D.columns(
            translation=bt.body_poses[0][:, b], quaternion=bt.body_poses[1][:, b]))))
    for i, name in enumerate(obs):
        pose = (lambda bt, i=i: (None, planar_pose(bt.obstacle_c[:, i], bt.obstacle_yaw[:, i])))
        add(Series(f"world/obstacles/{name}", INSTANT, pose))
        add(Series(f"top/obstacles/{name}", INSTANT, pose, scene.obstacle_outline(i)))
    add(Series("top/robot", INSTANT, lambda bt: (None, planar_pose(np.c_[bt.pose[0], bt.pose[1]], bt.pose[2]))))
    if scene.has_cones:
        for i, name in enumerate(obs):
            add(Series(f"top/cones/{name}", TICK, lambda bt, i=i: (None, cone_strips(
                *bt.cone_edges[i], bt.obstacle_c_hat[:, i], bt.cone_r[:, i], bt.coned[:, i], bt.h[:, i])),
                rr.LineStrips2D.from_fields(draw_order=20.0)))
            add(Series(f"top/cones/{name}/minus_v_rel", TICK, lambda bt, i=i: (None, arrows_where(
                bt.apex, -bt.v_rel[:, i], bt.coned[:, i], ARROW_RGBA)),
                rr.Arrows2D.from_fields(draw_order=30.0)))
    if tracking:
        for i, name in enumerate(obs):
            est = f"top/estimates/{name}"

            def known(bt, i=i):
                return np.flatnonzero(bt.known[:, i])

            add(Series(est, TICK, lambda bt, i=i: (known(bt, i), rr.Points2D.columns(
                positions=bt.obstacle_c_hat[known(bt, i), i])),
                rr.Points2D.from_fields(colors=[ESTIMATE_RGBA], radii=[0.05], draw_order=22.0)))
            add(Series(f"{est}/velocity", TICK, lambda bt, i=i: (known(bt, i), rr.Arrows2D.columns(
                origins=bt.obstacle_c_hat[known(bt, i), i],
                vectors=ESTIMATE_ARROW_S * bt.obstacle_cd_hat[known(bt, i), i])),
                rr.Arrows2D.from_fields(colors=[ESTIMATE_RGBA], draw_order=22.0)))
            add(Series(f"{est}/two_sigma_max_axis", TICK, lambda bt, i=i: (known(bt, i), rings(
                bt.obstacle_c_hat[known(bt, i), i], 2.0 * bt.obstacle_sigma[known(bt, i), i])),
                rr.LineStrips2D.from_fields(colors=[SIGMA_RGBA], draw_order=21.0)))
    # -- time-series panels, in the blueprint's order -----------------------------------------
    for i, name in enumerate(obs):
        add(plot(f"plots/h/{name}", TICK, lambda bt, i=i: bt.h[:, i], f"h {name}", series_color(i),
                 "h per obstacle (C3BF)"))
    for j, u in enumerate(scene.input_names):
        add(Series(f"plots/input/{part(u)}", TICK, _scalars(lambda bt, j=j: np.c_[bt.u_ref[:, j], bt.u[:, j]]),
                   _lines([f"{u}_ref", f"{u}*"], [REFERENCE_RGB, series_color(0)]), f"{u}: reference vs filtered"))
    qp = "QP active, status, slack"
    add(plot("plots/qp/active", TICK, lambda bt: bt.active.astype(float), "QP active", series_color(3), qp))
    add(plot("plots/qp/status", TICK, lambda bt: bt.status.astype(float),
             "QP status " + ", ".join(f"{int(s)}={s.label}" for s in Status), series_color(1), qp))
    add(plot("plots/slack", TICK, lambda bt: bt.slack, "slack", series_color(4), qp))
    near = "clearance (m) and contacts"
    for i, name in enumerate(obs):
        add(plot(f"plots/clearance/{name}", INSTANT, lambda bt, i=i: bt.clearance[:, i], f"clearance {name}",
                 series_color(i), near))
    add(plot("plots/contacts", INSTANT, lambda bt: bt.contact_steps.astype(float), "contact steps", series_color(3),
             near))
    add(plot("plots/speed", INSTANT, lambda bt: scene.model.speeds(bt.x), "speed", series_color(0), "speed (m/s)"))
    if scene.k:
        cols = [series_color(i) for i in range(scene.k)]
        sensed = "sensed, |Lg h|"
        add(Series("plots/sensed", TICK, _scalars(lambda bt: bt.sensed.astype(float)),
                   _lines([f"sensed {n}" for n in obs], cols), sensed))
        add(Series("plots/lg_norm", TICK, _scalars(lambda bt: bt.lg_norm),
                   _lines([f"|Lg h| {n}" for n in obs], cols), sensed))
    steering = scene.model.delta_from_beta if scene.model.slip_input else None  # a slip angle input (the car)
    if steering is not None:
        panel = "beta and delta (rad)"
        add(plot("plots/steering/beta", TICK, lambda bt: bt.u[:, 1], "beta*", series_color(0), panel))
        add(plot("plots/steering/delta", TICK, lambda bt: steering(bt.u[:, 1]), "delta*", series_color(1), panel))
    if tracking:
        panel = "tracker: |c_hat - c| and sigma (m)"
        for i, name in enumerate(obs):
            add(Series(f"plots/estimate_error/{name}", TICK, _known_scalars(i, lambda bt: bt.estimate_error),
                       _lines([f"|c_hat - c| {name}"], [series_color(i)]), panel))
            add(Series(f"plots/sigma/{name}", TICK, _known_scalars(i, lambda bt: bt.obstacle_sigma),
                       _lines([f"sigma {name}"], [series_color(i)], widths=[1.0]), panel))
    # rows + QP wall time: recorded, in no default panel (it differs from run to run)
    add(plot("plots/filter_us", TICK, lambda bt: bt.filter_us, "rows + QP (µs)", series_color(5), None))
    return table


def panels(table: list[Series]) -> dict[str, list[str]]:
    """Panel title -> the entity paths it shows, in the order of the table."""
    out: dict[str, list[str]] = {}
    for s in table:
        if s.panel is not None:
            out.setdefault(s.panel, []).append(s.path)
    return out
