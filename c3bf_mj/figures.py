"""Paper-style PNG figures of a finished run, written beside its recording.

``write_figures(folder)`` reads ``summary.json``, ``trace.npz`` and
``scenario.yaml`` from a results folder and writes:

- ``trajectory.png``: the robot's path, the obstacles' paths, and at 4 instants
  the robot footprint, the obstacles and (when sensed) their collision cones at
  the robot's reference point (like the paper's `fig: Python Unicycle Behaviours`
  and `fig: Python Bicycle Behaviours`). The cones are the ones the filter used:
  about the estimated centre, with the radius of the margin policy. With a
  tracker (``perception.obstacles.type: tracker``) also the estimated track
  (dashed, from the first tick the obstacle is sensed) and, at the 4 instants, the
  circle of radius 2 sigma about the estimate (sigma: the largest axis);
- ``h.png``: h over time per obstacle, red while the filter is active and blue
  while it is not; ticks where the obstacle is beyond the sensing radius (no row)
  are drawn faint (`fig: h_graphs of python simulations`);
- ``beta.png`` (car only): the slip angle beta (reference and applied) and the
  steering angle delta over time (`fig:python_sim2 beta plot`);
- ``estimate.png`` (tracker only): per obstacle, the estimate error |c_hat - c|
  and the tracker's sigma and 2 sigma over time, from the first tick it is sensed.

Matplotlib (Agg backend) is an optional dependency: ``pip install "c3bf-mj[plots]"``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from c3bf_mj.errors import C3BFError

NEEDED = ("summary.json", "trace.npz", "scenario.yaml")
ACTIVE, INACTIVE = "#d62728", "#1f77b4"
ESTIMATE = "#00a0c8"  # tracker estimates


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise C3BFError('figures need matplotlib: pip install "c3bf-mj[plots]" (or pip install "matplotlib>=3.7")') from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


class _Run:
    """One results folder, loaded."""

    def __init__(self, folder: Path):
        from c3bf_mj.scenario import load_scenario
        from c3bf_mj.trace import Trace

        if not folder.is_dir():
            raise C3BFError(f"{folder}: no such results folder (expected {', '.join(NEEDED)} from c3bf-mj run)")
        for name in NEEDED:
            if not (folder / name).is_file():
                raise C3BFError(f"{folder}: missing {name} (is this a folder written by c3bf-mj run?)")
        try:
            self.summary = json.loads((folder / "summary.json").read_text())
            self.trace = Trace.load(folder / "trace.npz")
        except (OSError, ValueError, KeyError) as exc:
            raise C3BFError(f"{folder}: cannot read the run's files: {exc}") from None
        self.scn = load_scenario(folder / "scenario.yaml")
        self.spec = self.scn.robot_spec()
        self.model = self.spec.control_model(heading=self.scn.initial.theta)
        self.field = self.scn.obstacle_field()
        self.tracking = self.scn.perception.obstacles.type == "tracker"


def write_figures(folder: str | Path) -> list[Path]:
    """Write the PNGs into ``folder``; returns their paths. Raises C3BFError when the
    folder or one of its files is missing, or when matplotlib is not installed."""
    folder = Path(folder)
    run = _Run(folder)
    plt = _pyplot()
    out = [_trajectory(plt, run, folder / "trajectory.png"), _h(plt, run, folder / "h.png")]
    if run.model.slip_input:  # a slip angle input (the car): beta and delta
        out.append(_beta(plt, run, folder / "beta.png"))
    if run.tracking and len(run.field):
        out.append(_estimate(plt, run, folder / "estimate.png"))
    return out


# -- trajectory -----------------------------------------------------------------
def snapshot_instants(run: _Run, count: int = 4) -> np.ndarray:
    """Up to ``count`` instants to draw: the start, the first tick the filter acts, the
    closest approach and the end, topped up with evenly spread instants."""
    tr = run.trace
    T = tr.t.shape[0]
    picks = [0]
    if tr.active.any():
        picks.append(int(np.argmax(tr.active)))
    if tr.clearance.size:
        picks.append(int(np.argmin(tr.clearance.min(axis=1))))
    picks.append(T - 1)
    gap = max(T // (2 * count), 1)  # snapshots closer than this look like one
    chosen: list[int] = []
    for p in picks + np.linspace(0, T - 1, 2 * count).round().astype(int).tolist():
        if len(chosen) < count and all(abs(p - c) >= gap for c in chosen):
            chosen.append(p)
    return np.array(sorted(chosen), dtype=int)


def _trajectory(plt, run: _Run, path: Path) -> Path:
    """The top-down trajectory PNG. Two kinds of drawing, kept apart:

    - the truth, at instant s: the robot's path, footprint and reference-point dot (the control
      model's ``reference_points`` of the true state x), the obstacles' true paths and outlines;
    - what the filter saw, at tick k = min(s, ticks - 1), as the safety layer recorded it: each
      cone drawn from the record's ``apex`` (the reference point of x̂) towards the estimated
      centre with the radius it used, the tracker's estimates.

    With robot sensor noise the cone's tip sits off the dot by the estimation error; at the final
    instant (no tick of its own) the cone is the last tick's."""
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon

    from c3bf_mj.geometry import transform
    from c3bf_mj.obstacles import outline_polygon
    from c3bf_mj.recording.series import known_ticks
    from c3bf_mj.runner import make_controller

    tr, scn, spec = run.trace, run.scn, run.spec
    fig, ax = plt.subplots(figsize=(10, 5.5), dpi=120)
    ref = make_controller(scn, run.model).path()
    if ref is not None:
        ax.plot(ref[:, 0], ref[:, 1], "--", color="0.55", lw=1, label="reference path")
    reference_true = run.model.reference_points(tr.x)  # (T, 2) m, the true robot's reference point
    ax.plot(tr.x[:, 0], tr.x[:, 1], color="k", lw=1.5, label="robot path")
    ticks = tr.u.shape[0]
    known = known_ticks(tr.sensed, 0, ticks)
    for i, o in enumerate(run.field.obstacles):
        ax.plot(tr.obstacle_c[:, i, 0], tr.obstacle_c[:, i, 1], ":", color="tab:red", lw=1,
                label="obstacle path (true)" if run.tracking and i == 0 else None)
        if run.tracking:
            est = tr.obstacle_c_hat[known[:, i], i]
            ax.plot(est[:, 0], est[:, 1], "--", color=ESTIMATE, lw=1,
                    label="obstacle estimate (tracker)" if i == 0 else None)
    # the cones the filter used (the trace's cone_r, NaN for a barrier without a cone): about the
    # estimated centres, with the radii of its margin policy
    c_hat = tr.obstacle_c_hat
    body = spec.footprint.polygon(48)
    shapes = [outline_polygon(o.shape, circle_n=64) for o in run.field.obstacles]
    snaps = snapshot_instants(run)
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(snaps)))
    two_sigma = False
    for s, col in zip(snaps, colors):
        t = tr.t[s]
        pose = run.model.pose(tr.x[s])
        ax.add_patch(Polygon(transform(body, *pose), closed=True, fill=True, fc=(*col[:3], 0.35), ec=col, lw=1.5))
        ax.plot(*reference_true[s], "o", color=col, ms=3)
        for i, shape in enumerate(shapes):
            c, yaw = tr.obstacle_c[s, i], tr.obstacle_yaw[s, i]
            ax.add_patch(Polygon(transform(shape, *c, yaw), closed=True, fc=(0.85, 0.2, 0.2, 0.25), ec=col, lw=1.2))
            k = min(s, ticks - 1)
            sensed = ticks > 0 and bool(tr.sensed[k, i])
            if sensed and np.isfinite(tr.cone_r[k, i]):  # the cone of tick k, at the apex the filter used
                _cone(ax, tr.apex[k], c_hat[k, i], tr.cone_r[k, i], col)
            if run.tracking and ticks > 0 and known[k, i]:
                ax.add_patch(CirclePatch(c_hat[k, i], 2.0 * tr.obstacle_sigma[k, i], fill=False, ls="-", ec=ESTIMATE,
                                         lw=1.0, label=None if two_sigma else "2σ circle (largest axis) of the estimate"))
                ax.plot(*c_hat[k, i], "+", color=ESTIMATE, ms=5)
                two_sigma = True
        ax.annotate(f"t={t:.1f}s", reference_true[s], textcoords="offset points", xytext=(4, 6), fontsize=8, color=col)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    s = run.summary
    ax.set_title(f"{scn.name}: {spec.name}, {scn.plant} plant, filter {scn.filter.type}; behaviour {s.get('behavior')}, "
                 f"contacts {s.get('contacts')}, min clearance {_fmt(s.get('min_clearance'))} m", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _save(plt, fig, path)


def _cone(ax, apex: np.ndarray, c: np.ndarray, r: float, col) -> None:
    """The collision cone at ``apex`` towards the circle (c, r): tangents + circle."""
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon

    from c3bf_mj.recording.draw import tangent_edges

    ax.add_patch(CirclePatch(c, r, fill=False, ls="--", ec=col, lw=0.8))
    edges, outside = tangent_edges(apex[None], c[None], np.array([r]))
    if outside[0]:
        ax.add_patch(Polygon(edges[0], closed=True, fc=(*col[:3], 0.10), ec=col, lw=0.8))


# -- h ---------------------------------------------------------------------------------
def _h(plt, run: _Run, path: Path) -> Path:
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    tr = run.trace
    k = len(run.field)
    ticks = tr.u.shape[0]
    t = tr.t[:ticks]
    fig, axes = plt.subplots(max(k, 1), 1, figsize=(9, 2.6 * max(k, 1) + 0.6), dpi=120, sharex=True, squeeze=False)
    for i in range(max(k, 1)):
        ax = axes[i, 0]
        if k == 0 or ticks < 2:
            ax.text(0.5, 0.5, "no obstacles" if k == 0 else "too few ticks", ha="center", va="center",
                    transform=ax.transAxes)
            continue
        h, sensed, active = tr.h[:, i], tr.sensed[:, i], tr.active
        seg = np.stack([np.c_[t[:-1], h[:-1]], np.c_[t[1:], h[1:]]], axis=1)
        on = sensed[:-1]
        col = np.where(active[:-1, None], np.array([[0.84, 0.15, 0.16, 1.0]]), np.array([[0.12, 0.47, 0.71, 1.0]]))
        col[~on, 3] = 0.2
        ax.add_collection(LineCollection(seg, colors=col, linewidths=1.8))
        ax.axhline(0.0, color="k", lw=0.8)
        shown = h[sensed] if sensed.any() else h
        lo, hi = float(shown.min()), float(shown.max())
        pad = 0.1 * max(hi - lo, 1e-3)
        ax.set_ylim(min(lo, 0.0) - pad, max(hi, 0.0) + pad)
        ax.set_xlim(t[0], t[-1])
        ax.set_ylabel(f"h  {run.field.obstacles[i].name}")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    handles = [Line2D([], [], color=ACTIVE, lw=2, label="filter active"),
               Line2D([], [], color=INACTIVE, lw=2, label="filter inactive"),
               Line2D([], [], color=INACTIVE, lw=2, alpha=0.2, label="not sensed (no row)")]
    axes[0, 0].legend(handles=handles, loc="best", fontsize=8)
    s = run.summary
    axes[0, 0].set_title(f"{run.scn.name}: h per obstacle (min over sensed ticks {_fmt(s.get('min_h'))}); "
                         f"active fraction {_fmt(s.get('filter_active_fraction'))}", fontsize=9)
    return _save(plt, fig, path)


# -- estimate ----------------------------------------------------------------------------
def _estimate(plt, run: _Run, path: Path) -> Path:
    """|c_hat - c|, sigma and 2 sigma per obstacle over the ticks it is known (sensed now or before)."""
    from c3bf_mj.recording.series import known_ticks

    tr, scn = run.trace, run.scn
    k = len(run.field)
    ticks = tr.u.shape[0]
    t = tr.t[:ticks]
    known = known_ticks(tr.sensed, 0, ticks)
    err = np.linalg.norm(tr.obstacle_c_hat - tr.obstacle_c[:ticks], axis=2)
    fig, axes = plt.subplots(k, 1, figsize=(9, 2.3 * k + 0.7), dpi=120, sharex=True, squeeze=False)
    for i, o in enumerate(run.field.obstacles):
        ax = axes[i, 0]
        m = known[:, i]
        ax.set_ylabel(f"m  {o.name}")
        if not m.any():
            ax.text(0.5, 0.5, "never sensed", ha="center", va="center", transform=ax.transAxes)
            continue
        e, sg = np.where(m, err[:, i], np.nan), np.where(m, tr.obstacle_sigma[:, i], np.nan)
        ax.fill_between(t, 0.0, 2.0 * sg, color="tab:orange", alpha=0.15, lw=0, label=r"0 to $2\sigma$")
        ax.plot(t, sg, color="tab:orange", lw=0.9, label=r"$\sigma$ (largest axis)")
        ax.plot(t, e, color=INACTIVE, lw=1.3, label=r"$|\hat c - c|$")
        inside = float(np.mean(err[m, i] <= 2.0 * tr.obstacle_sigma[m, i]))
        ax.set_title(f"{o.name}: error within 2σ on {100 * inside:.0f} % of the {int(m.sum())} ticks since first sensed "
                     f"(≥ 86 % expected for a consistent filter)", fontsize=8)
        ax.set_xlim(t[0], t[-1])
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    p = scn.perception.obstacles
    fig.suptitle(f"{scn.name}: tracker estimate error and σ ({p.rate_hz:g} Hz, {p.position_std:g} m noise, "
                 f"{p.latency:g} s latency, {p.dropout:g} dropout)", fontsize=9)
    return _save(plt, fig, path)


# -- beta ------------------------------------------------------------------------------
def _beta(plt, run: _Run, path: Path) -> Path:
    tr = run.trace
    ticks = tr.u.shape[0]
    t = tr.t[:ticks]
    beta, beta_ref = tr.u[:, 1], tr.u_ref[:, 1]
    delta = run.model.delta_from_beta(beta)
    fig, ax = plt.subplots(figsize=(9, 3.6), dpi=120)
    ax.plot(t, beta_ref, color="0.6", lw=1.2, ls="--", label=r"$\beta_{ref}$")
    ax.plot(t, beta, color=INACTIVE, lw=1.6, label=r"$\beta^*$ (applied)")
    ax.plot(t, delta, color="tab:orange", lw=1.2, label=r"$\delta^*$ = atan((l_f+l_r)/l_r tan $\beta^*$)")
    if ticks:
        _shade(ax, t, tr.active)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (rad)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{run.scn.name}: slip angle and steering angle (shaded: filter active)", fontsize=9)
    return _save(plt, fig, path)


def _shade(ax, t: np.ndarray, mask: np.ndarray) -> None:
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    dt = t[1] - t[0] if len(t) > 1 else 0.0
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[a], t[b - 1] + dt, color=ACTIVE, alpha=0.08, lw=0)


# -- helpers ---------------------------------------------------------------------------
def _fmt(v) -> str:
    return "n/a" if v is None else f"{v:.3f}"


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)
    return path
