"""The closed loop's record: numpy columns, one row per control tick.

T = ticks + 1 instants (the state after the last tick is kept), k obstacles,
n states, m inputs. Control columns have ``ticks`` rows: the safety layer's
:class:`~c3bf_mj.safety_layer.TickRecord` of each tick, column-wise (``store_rows``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np


#: the TickRecord fields ``Trace.store_rows`` writes, without an obstacle axis and with one
_TICK_COLUMNS = ("x_hat", "u_ref", "u", "active", "status", "slack", "filter_us", "sensed", "apex", "limits_hold")
_OBSTACLE_COLUMNS = ("h", "h_true", "lg_norm", "inside", "row_offset", "row_active", "cone_r", "v_rel",
                     "obstacle_c_hat", "obstacle_cd_hat", "obstacle_sigma")


@dataclass
class Trace:
    t: np.ndarray  # (T,) s
    x: np.ndarray  # (T, n) true state
    x_hat: np.ndarray  # (ticks, n) estimate the controller saw
    u_ref: np.ndarray  # (ticks, m)
    u: np.ndarray  # (ticks, m) applied input
    h: np.ndarray  # (ticks, k) barrier value per obstacle (whether sensed or not)
    lg_norm: np.ndarray  # (ticks, k) |Lg h|: 0 means the input cannot change h-dot
    sensed: np.ndarray  # (ticks, k) bool, inside the sensing radius
    inside: np.ndarray  # (ticks, k) bool, inside the cone's circle (margin breach)
    active: np.ndarray  # (ticks,) bool, the QP changed clip(u_ref)
    status: np.ndarray  # (ticks,) int, a c3bf_mj.status.Status value
    slack: np.ndarray  # (ticks,)
    filter_us: np.ndarray  # (ticks,) rows + QP wall time, µs
    clearance: np.ndarray  # (T, k) m, signed, robot geometry to obstacle geometry
    contact_steps: np.ndarray  # (T,) physics steps with penetration before each instant
    obstacle_c: np.ndarray  # (T, k, 2) obstacle centres
    obstacle_yaw: np.ndarray  # (T, k) rad
    qpos: np.ndarray  # (T, nq) the robot model's joint positions (for drawing its bodies)
    obstacle_c_hat: np.ndarray  # (ticks, k, 2) the obstacle centres the filter saw (= truth without a tracker)
    obstacle_cd_hat: np.ndarray  # (ticks, k, 2) m/s, their velocities
    obstacle_sigma: np.ndarray  # (ticks, k) m, the tracker's position standard deviation (0: exact)
    h_true: np.ndarray  # (ticks, k) h at the true state against the true obstacles (TickRecord.h_true)
    row_offset: np.ndarray  # (ticks, k) b of each obstacle's QP row lg u + b >= 0; NaN: no row
    row_active: np.ndarray  # (ticks, k) bool, that row was active (binding or relaxed) at u*
    limits_hold: np.ndarray  # (ticks,) bool, active ticks: the speed-limit and coupling rows held at clip(u_ref)
    apex: np.ndarray  # (ticks, 2) m, the cones' apex: the reference point of x_hat
    cone_r: np.ndarray  # (ticks, k) m, each cone's radius as the filter used it; NaN: no cone
    v_rel: np.ndarray  # (ticks, k, 2) m/s, c_hat' - v_ref(x_hat)

    @classmethod
    def allocate(cls, ticks: int, n: int, m: int, k: int, nq: int) -> "Trace":
        T = ticks + 1
        return cls(
            t=np.zeros(T),
            x=np.zeros((T, n)),
            x_hat=np.zeros((ticks, n)),
            u_ref=np.zeros((ticks, m)),
            u=np.zeros((ticks, m)),
            h=np.zeros((ticks, k)),
            lg_norm=np.zeros((ticks, k)),
            sensed=np.zeros((ticks, k), dtype=bool),
            inside=np.zeros((ticks, k), dtype=bool),
            active=np.zeros(ticks, dtype=bool),
            status=np.zeros(ticks, dtype=np.int8),
            slack=np.zeros(ticks),
            filter_us=np.zeros(ticks),
            clearance=np.zeros((T, k)),
            contact_steps=np.zeros(T, dtype=np.int64),
            obstacle_c=np.zeros((T, k, 2)),
            obstacle_yaw=np.zeros((T, k)),
            qpos=np.zeros((T, nq)),
            obstacle_c_hat=np.zeros((ticks, k, 2)),
            obstacle_cd_hat=np.zeros((ticks, k, 2)),
            obstacle_sigma=np.zeros((ticks, k)),
            h_true=np.zeros((ticks, k)),
            row_offset=np.full((ticks, k), np.nan),
            row_active=np.zeros((ticks, k), dtype=bool),
            limits_hold=np.ones(ticks, dtype=bool),
            apex=np.zeros((ticks, 2)),
            cone_r=np.full((ticks, k), np.nan),
            v_rel=np.zeros((ticks, k, 2)),
        )

    def store_rows(self, start: int, recs: list) -> None:
        """Ticks start, start + 1, ... from their records (:class:`~c3bf_mj.safety_layer.TickRecord`), column by
        column (one numpy call a column for the lot: the loop keeps a chunk's records and stores them
        before the sink reads); t and x are the instants', written when the plant is measured."""
        if not recs:
            return
        stop = start + len(recs)
        cols = dict(zip(recs[0]._fields, zip(*recs)))
        for name in _TICK_COLUMNS + (_OBSTACLE_COLUMNS if self.h.shape[1] else ()):
            getattr(self, name)[start:stop] = cols[name]

    def first_contact(self) -> tuple[int, int] | None:
        """(instant, obstacle index) of the first instant whose physics steps saw contact (the
        obstacle nearest then), or None for a run without contact."""
        hits = np.flatnonzero(self.contact_steps > 0)
        if hits.size == 0:
            return None
        ic = int(hits[0])
        return ic, int(np.argmin(self.clearance[ic])) if self.clearance.shape[1] else 0

    def truncated(self, ticks: int) -> "Trace":
        """The first ``ticks`` control ticks (and ticks + 1 instants)."""
        cut = {}
        for f in fields(self):
            a = getattr(self, f.name)
            rows = ticks + 1 if a.shape[0] == self.t.shape[0] else ticks
            cut[f.name] = a[:rows]
        return Trace(**cut)

    def save(self, path: Path) -> None:
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in fields(self)})

    @classmethod
    def load(cls, path: Path) -> "Trace":
        with np.load(path) as z:
            return cls(**{f.name: z[f.name] for f in fields(cls)})
