"""Everything drawn for one scenario: the static scene, the series table's rows, the blueprint."""

from __future__ import annotations

import json

import numpy as np

from c3bf_mj.barriers import Barrier
from c3bf_mj.obstacles import Circle, outline_polygon
from c3bf_mj.recording.bodies import RobotBodies
from c3bf_mj.recording.draw import (
    FOOTPRINT_RGBA, OBSTACLE_RGBA, PATH_RGBA, SENSING_RGBA, TRAIL_RGBA, UNIT_CIRCLE, closed, part, prism,
)
from c3bf_mj.recording.series import INSTANT, TICK, Batch, panels, series_table

TIMELINE = "sim_time"

# the views that are not time-series panels: (kind, origin, contents, name)
SPATIAL_VIEWS = (
    ("Spatial3DView", "world", None, "3D scene"),
    ("TextDocumentView", "meta/scenario", None, "scenario"),
    ("TextDocumentView", "meta/summary", None, "summary"),
    ("TextDocumentView", "meta/versions", None, "versions"),
    # origin "/" so that the y-flip logged at "top" applies: Rerun's 2D views draw y down
    ("Spatial2DView", "/", "/top/**", "top-down: footprint, cones, -v_rel"),
)


class Scene:
    """One scenario's drawing: geometry, the series table, and the row writers."""

    def __init__(self, scn, spec):
        self.scn, self.spec = scn, spec
        self.model = spec.control_model(heading=scn.initial.theta)
        self.field = scn.obstacle_field()
        self.k = len(self.field)
        self.obs_names = [part(o.name) for o in self.field.obstacles]
        self.input_names = list(self.model.input_names)
        self.tracking = scn.perception.obstacles.type == "tracker"
        self.has_cones = self.k > 0 and _has_cone(scn, spec)
        self.bodies = RobotBodies(spec)
        self.outlines = [outline_polygon(o.shape) for o in self.field.obstacles]
        self.table = series_table(self)

    def obstacle_outline(self, i: int):
        import rerun as rr

        return rr.LineStrips2D([closed(self.outlines[i][None])[0]], colors=[OBSTACLE_RGBA], draw_order=10.0)

    # -- blueprint --------------------------------------------------------------
    def blueprint(self, play_state: str | None = None):
        """The default layout: 3D scene (tabs: scenario, summary, versions) over the
        top-down view, and a grid of the series table's time-series panels. ``play_state``:
        e.g. "following" to open at the last instant (None: the viewer's default)."""
        import rerun.blueprint as rrb

        views = [getattr(rrb, kind)(origin=origin, name=name, **({} if contents is None else {"contents": contents}))
                 for kind, origin, contents, name in SPATIAL_VIEWS]
        plots = [rrb.TimeSeriesView(origin="plots", contents=paths, name=title)
                 for title, paths in panels(self.table).items()]
        return rrb.Blueprint(
            rrb.Horizontal(rrb.Vertical(rrb.Tabs(*views[:4]), views[4]), rrb.Grid(*plots, grid_columns=2),
                           column_shares=[1, 1]),
            rrb.BlueprintPanel(state="collapsed"),
            rrb.SelectionPanel(state="collapsed"),
            rrb.TimePanel(state="expanded", timeline=TIMELINE, play_state=play_state),
        )

    # -- static ------------------------------------------------------------------
    def log_static(self, rec, yaml_text: str) -> None:
        import rerun as rr

        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        # top/ holds world x, y; this flip makes +y point up on screen in the 2D view
        rec.log("top", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        # rigid shapes are static in their own frames; top/robot and top/obstacles/<obs> get poses per instant
        ref = np.asarray(self.spec.reference_offset, dtype=float)
        rec.log("top/robot/footprint", rr.LineStrips2D([closed(self.spec.footprint.polygon()[None])[0]],
                                                       colors=[FOOTPRINT_RGBA], draw_order=25.0), static=True)
        sensing = float(self.scn.filter.sensing_radius)
        rec.log("top/robot/sensing", rr.LineStrips2D([closed((ref + sensing * UNIT_CIRCLE)[None])[0]],
                                                     colors=[SENSING_RGBA], draw_order=5.0), static=True)
        rec.log("meta/scenario", rr.TextDocument(f"```yaml\n{yaml_text}```", media_type="text/markdown"), static=True)
        # floor: a slab under the region the run can reach, with a 1 m grid
        lo, hi = self._extent()
        rec.log("world/floor", rr.Boxes3D(mins=[[lo[0], lo[1], -0.01]], sizes=[[hi[0] - lo[0], hi[1] - lo[1], 0.01]],
                                          colors=[(200, 200, 200, 255)], fill_mode="solid"), static=True)
        xs, ys = np.arange(np.floor(lo[0]), hi[0] + 1e-9), np.arange(np.floor(lo[1]), hi[1] + 1e-9)
        grid = [[[x, lo[1], 0.001], [x, hi[1], 0.001]] for x in xs] + [[[lo[0], y, 0.001], [hi[0], y, 0.001]] for y in ys]
        rec.log("world/floor/grid", rr.LineStrips3D(grid, colors=[(150, 150, 150, 255)], radii=[0.004]), static=True)
        self.bodies.log_geoms(rec)
        for o, name, outline in zip(self.field.obstacles, self.obs_names, self.outlines):
            h = o.shape.height
            if isinstance(o.shape, Circle):
                shape = rr.Cylinders3D(lengths=[h], radii=[o.shape.radius], centers=[[0, 0, h / 2]],
                                       colors=[OBSTACLE_RGBA], fill_mode="solid")
            else:
                shape = prism(outline, h, OBSTACLE_RGBA)
            rec.log(f"world/obstacles/{name}/shape", shape, static=True)
        path = self._reference_path()
        if path is not None:
            rec.log("world/reference_path", rr.LineStrips3D([np.c_[path, np.full(len(path), 0.005)]],
                                                            colors=[PATH_RGBA], radii=[0.01]), static=True)
            rec.log("top/reference_path", rr.LineStrips2D([path], colors=[PATH_RGBA], draw_order=1.0), static=True)
        for s in self.table:  # the series' styles
            if s.style is not None:
                rec.log(s.path, s.style, static=True)

    def _reference_path(self) -> np.ndarray | None:
        from c3bf_mj.runner import make_controller

        path = make_controller(self.scn, self.model).path()
        if path is not None:
            return np.asarray(path, dtype=float)
        ref, i = self.scn.reference, self.scn.initial
        if getattr(ref, "v_des", None) is None:
            return None
        length = max(abs(ref.v_des) * self.scn.duration, 1.0)  # the straight reference ray
        return np.array([[i.x, i.y], [i.x + length * np.cos(i.theta), i.y + length * np.sin(i.theta)]])

    def _extent(self) -> tuple[np.ndarray, np.ndarray]:
        i = self.scn.initial
        pts = [[i.x, i.y]]
        path = self._reference_path()
        if path is not None:
            pts += path.tolist()
        for t in (0.0, self.scn.duration):
            if self.k:
                pts += self.field.states(t).c.tolist()
        pts = np.asarray(pts)
        # room for the largest C3BF cone circle (bounding radius + robot radius + margin)
        pad = 2.0 + ((self.field.radius + self.scn.cone_robot_radius + self.scn.filter.margin).max() if self.k else 0.0)
        return pts.min(0) - pad, pts.max(0) + pad

    # -- rows ---------------------------------------------------------------------
    def log_rows(self, rec, tr, instants: tuple[int, int], ticks: tuple[int, int]) -> None:
        """Instants [a, b) and ticks [c, d) of the trace as columns, one send per series."""
        import rerun as rr

        for rows, (lo, hi) in ((INSTANT, instants), (TICK, ticks)):
            if hi <= lo:
                continue
            batch = Batch(self, tr, lo, hi)
            t = tr.t[lo:hi]
            every = [rr.TimeColumn(TIMELINE, duration=t)]
            for s in self.table:
                if s.rows != rows:
                    continue
                which, columns = s.columns(batch)
                if which is None:
                    rec.send_columns(s.path, every, columns)
                elif which.size:
                    rec.send_columns(s.path, [rr.TimeColumn(TIMELINE, duration=t[which])], columns)

    # -- finish --------------------------------------------------------------------
    def log_final(self, rec, tr, summary: dict) -> None:
        """The trail, the versions and the summary (static). The trail is the truth: the true
        robot's reference point over the T instants (``model.reference_points`` of the true state
        x), like the drawn bodies; the record's ``apex`` (the reference point of x̂, per tick) is
        where ``top/cones`` start, so sensor noise shows in the cones, not in the trail."""
        import rerun as rr

        from c3bf_mj.runner import versions

        trail = self.model.reference_points(tr.x)
        if len(trail) >= 2:
            rec.log("top/trail", rr.LineStrips2D([trail], colors=[TRAIL_RGBA], draw_order=2.0), static=True)
            rec.log("world/robot_trail", rr.LineStrips3D([np.c_[trail, np.full(len(trail), 0.01)]],
                                                         colors=[TRAIL_RGBA], radii=[0.01]), static=True)
        vers = summary.get("versions") or versions()
        rec.log("meta/versions", rr.TextDocument("```json\n" + json.dumps(vers, indent=2) + "\n```",
                                                 media_type="text/markdown"), static=True)
        rec.log("meta/summary", rr.TextDocument("```json\n" + json.dumps(summary, indent=2) + "\n```",
                                                media_type="text/markdown"), static=True)


def _has_cone(scn, spec) -> bool:
    """Whether the scenario's obstacle barrier has collision cones to draw (``Barrier.cone_radius``)."""
    from c3bf_mj.safety_layer import obstacle_barrier

    return type(obstacle_barrier(scn, spec)).cone_radius is not Barrier.cone_radius
