"""Trace -> Rerun ``recording.rrd``: the scene, the collision cones and the time
series on a ``sim_time`` timeline (duration), with a default blueprint.

:class:`RecordingSink` is a :class:`c3bf_mj.runner.TraceSink`. ``start`` opens a
``RecordingStream`` (application id ``c3bf-mj``) that writes the file and, with
``connect``, streams to a running viewer as well, and logs everything static:
the blueprint, the floor, every robot geom in its body frame (read from the
compiled MJCF model), the obstacles' shapes, the reference path and metadata.
``chunk`` receives final rows of the trace and writes them as columns with
``rr.send_columns`` (never one ``rr.log`` per tick: that costs 45-115 µs per
call); rows are coalesced so that at most one batch of columns is written every
``flush_every_s`` wall seconds (each ``send_columns`` call costs ~0.2-0.4 ms,
whatever its length). ``finish`` writes what is pending, the summary and the
robot's trail, then flushes and closes the file, also after an interrupted run.

What is drawn: :class:`~c3bf_mj.recording.scene.Scene` (static scene, blueprint); every
time-varying entity is one row of the table in :mod:`c3bf_mj.recording.series`, from which
both its logging and the blueprint's time-series panels are generated.

Entity paths (``<obs>`` is an obstacle's name, ``<body>`` / ``<geom>`` MuJoCo names,
``<u>`` an input name):

==============================================  ========  ==========================================
``world/floor``                                 static    floor slab and a 1 m grid
``world/robot/<body>``                          instant   body pose (Transform3D, from mj_kinematics on qpos)
``world/robot/<body>/<geom>``                   static    the geom's shape in its body frame
``world/obstacles/<obs>``                       instant   obstacle pose (Transform3D)
``world/obstacles/<obs>/shape``                 static    cylinder or elliptic prism of its height
``world/reference_path``                        static    Stanley spline, or the velocity_p reference ray
``world/robot_trail``                           finish    path of the true robot's reference point (x, not x̂)
``top/robot``                                   instant   robot pose in the plane (Transform3D: x, y, yaw)
``top/robot/footprint``                         static    footprint polygon in the body frame (LineStrips2D)
``top/robot/sensing``                           static    sensing circle about the reference point
``top/obstacles/<obs>``                         instant   obstacle pose (Transform3D) + static outline
``top/cones/<obs>``                             tick      sensed obstacle as the filter saw it (estimate):
                                                          cone edges + circle of the radius r it used
``top/cones/<obs>/minus_v_rel``                 tick      -v_rel = v_ref - estimated c' from the apex (Arrows2D)
``top/estimates/<obs>``                         tick      tracker only, once sensed: estimated centre (Points2D)
``top/estimates/<obs>/velocity``                tick      tracker only: estimated c' x 1 s from the centre (Arrows2D)
``top/estimates/<obs>/two_sigma_max_axis``      tick      tracker only: circle of radius 2 sigma about the estimate,
                                                          sigma = sqrt(largest eigenvalue of the position covariance)
``top/reference_path``, ``top/trail``           static    as in 3D (the trail at finish)
``plots/h/<obs>``                               tick      h (every tick, sensed or not)
``plots/sensed``, ``plots/lg_norm``             tick      per obstacle: 1 if sensed; ``|Lg h|``
``plots/input/<u>``                             tick      two series: ``<u>_ref`` and ``<u>*``
``plots/slack``, ``plots/filter_us``            tick      QP slack; rows + QP wall time (µs)
``plots/qp/active``, ``plots/qp/status``        tick      1 if the QP changed clip(u_ref); Status
``plots/estimate_error/<obs>``                  tick      tracker only, once sensed: |c_hat - c| (m)
``plots/sigma/<obs>``                           tick      tracker only, once sensed: the tracker's sigma (m)
``plots/clearance/<obs>``                       instant   signed clearance robot geometry - obstacle (m)
``plots/contacts``, ``plots/speed``             instant   penetrating physics steps; signed speed (m/s)
``plots/steering/beta``, ``.../delta``          tick      car only: applied beta and delta (rad)
``meta/scenario``, ``meta/versions``            static    scenario YAML; package versions
``meta/summary``                                finish    summary.json (complete or not)
==============================================  ========  ==========================================

"instant" rows are the trace's T = ticks + 1 instants, "tick" rows its control ticks.
The cones are drawn from what the filter saw, as the safety layer recorded it (the trace's
``apex``, ``obstacle_c_hat``, ``cone_r`` — grown with ``filter.margin_policy: uncertainty`` —
and ``v_rel``): with ``ground_truth`` perception that is the truth. Filters without a cone (``ellipse``,
``hocbf``) have no ``top/cones`` entities. The ``top/estimates`` and ``plots/estimate_error``,
``plots/sigma`` entities exist only with ``perception.obstacles.type: tracker``, and have
rows only on ticks where the obstacle is known: sensed now or at an earlier tick (before
its first measurement the trace holds the true centre as a placeholder).
"""

from __future__ import annotations

import socket
import sys
import time
from pathlib import Path

from c3bf_mj.recording.scene import TIMELINE, Scene
from c3bf_mj.recording.series import Series, known_ticks, series_table
from c3bf_mj.runner import TraceSink, scenario_yaml
from c3bf_mj.signals import deferred

__all__ = ["APPLICATION_ID", "DEFAULT_ADDRESS", "TIMELINE", "RecordingSink", "Scene", "Series", "deferred",
           "known_ticks", "rrd_address", "series_table"]

APPLICATION_ID = "c3bf-mj"
DEFAULT_ADDRESS = "rerun+http://127.0.0.1:9876/proxy"


def rrd_address(connect: str) -> str:
    """The gRPC URL for ``--connect ADDRESS``: "" is the default viewer; "host:port" gets the proxy URL."""
    if not connect:
        return DEFAULT_ADDRESS
    if "://" in connect:
        return connect
    return f"rerun+http://{connect}/proxy"


def _reachable(url: str, timeout: float = 0.5) -> bool:
    """Whether something listens at the URL's host:port (the gRPC sink blocks ~5 s otherwise)."""
    from urllib.parse import urlsplit

    parts = urlsplit(url.replace("rerun://", "rerun+http://", 1))
    host, port = parts.hostname or "127.0.0.1", parts.port or (443 if parts.scheme.endswith("https") else 9876)
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return True
    except OSError:
        return False


class RecordingSink(TraceSink):
    """Writes the run to ``path`` (``.rrd``); with ``connect`` (None: no live stream;
    "": the default viewer address; else an address) also streams it to a viewer.

    ``flush_every_s``: wall seconds between two writes of pending rows (0: write
    every chunk the runner hands over)."""

    def __init__(self, path: str | Path, connect: str | None = None, flush_every_s: float = 0.25):
        self.path = Path(path)
        self.connect = connect
        self.flush_every_s = float(flush_every_s)
        self.rec = None
        self._written = 0  # instants [0, _written) are in the stream
        self._ticks_written = 0  # ticks [0, _ticks_written) are in the stream
        self._pending = 0  # instants [0, _pending) are final
        self._last_write = 0.0

    # -- TraceSink ---------------------------------------------------------------
    def start(self, scn, spec, trace) -> None:
        import rerun as rr

        self.scene = Scene(scn, spec)
        rec = rr.RecordingStream(APPLICATION_ID)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        sinks = [rr.FileSink(str(self.path))]
        if self.connect is not None:
            url = rrd_address(self.connect)
            if _reachable(url):
                sinks.append(rr.GrpcSink(url))
            else:
                print(f"c3bf-mj: warning: no Rerun viewer listening at {url}; recording to {self.path} only",
                      file=sys.stderr)
        rec.set_sinks(*sinks, default_blueprint=self.scene.blueprint())
        self.rec = rec
        rec.send_recording_name(f"{scn.name} ({scn.plant}, {scn.filter.type})")
        self.scene.log_static(rec, scenario_yaml(scn))
        self._written = self._ticks_written = self._pending = 0
        self._last_write = time.perf_counter()

    def chunk(self, trace, start: int, stop: int) -> None:
        self._pending = max(self._pending, stop)
        if time.perf_counter() - self._last_write >= self.flush_every_s:
            self._write(trace)

    def finish(self, trace, summary: dict) -> None:
        if self.rec is None:
            return
        try:
            self._pending = min(max(self._pending, 0), trace.t.shape[0])
            self._write(trace, final=True)
            with deferred():
                self.scene.log_final(self.rec, trace, summary)
        finally:
            self.close()

    # -- internals ---------------------------------------------------------------
    def _write(self, trace, final: bool = False) -> None:
        """Send the pending rows. Until ``final``, the last final tick is held back: if
        the run is interrupted before the state after it is measured, the runner drops
        that tick from the trace (and so must the file)."""
        lo, hi = self._written, min(self._pending, trace.t.shape[0])
        ticks = trace.u.shape[0]
        k_lo, k_hi = self._ticks_written, min(ticks if final else hi - 1, ticks)
        if hi > lo or k_hi > k_lo:
            with deferred():
                # marked before sending: a retried range is never written twice
                self._written, self._ticks_written = max(hi, lo), max(k_hi, k_lo)
                self.scene.log_rows(self.rec, trace, (lo, hi), (k_lo, k_hi))
        self._last_write = time.perf_counter()

    def close(self) -> None:
        """Flush and close the file (and the live stream); safe to call twice."""
        rec, self.rec = self.rec, None
        if rec is None:
            return
        try:
            rec.flush(timeout_sec=10.0)
        except Exception as exc:  # a live viewer that went away must not lose the file
            print(f"c3bf-mj: warning: recording flush: {exc}", file=sys.stderr)
        finally:
            rec.disconnect()
