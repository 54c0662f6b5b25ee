"""Measuring one cell of Table I: what its scenes' traces show.

Per scene (:class:`SceneMetrics`), pooled per cell (:class:`Cell`):

- ``lg0_active``: ticks where the QP was active (changed clip(u_ref)) and an obstacle was sensed
  with ``|Lg h| < 1e-9``: the filter cannot change h' there; ``lg0_sensed``: the same over all
  sensed ticks;
- ``no_input``: sensed ticks with ``|Lg h| < 1e-9`` and the row violated
  (its offset ``Lf h + dh/dt + gamma h < 0``, ``Trace.row_offset``): no input whatsoever
  satisfies the CBF condition, the definition's failure; ``infeasible``: ticks where the QP had to relax its rows within the input
  bounds (status slack/brake/failed);
- ``steer_ticks`` / ``accel_ticks``: ticks on which the filter changed that input
  (``|u - clip(u_ref)| > 1e-4`` on an active tick with an obstacle sensed);
- ``contact_steps``, ``min_clearance`` (m, robot geometry to obstacle geometry);
- conservatism: time (s) and path length (m) to reach ``x_goal`` minus the same in the same scene
  without obstacles.

:meth:`Cell.verdict` turns a cell into the structured :class:`~c3bf_mj.verdicts.Measured`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields

import numpy as np

from c3bf_mj.table_scenes import Scene, scenario, scenes
from c3bf_mj.verdicts import Measured

LG_ZERO = 1e-9  # |Lg h| below this: the input cannot change h'
INPUT_TOL = 1e-4  # |u - clip(u_ref)| above this: the filter changed that input
STEER, ACCEL = 1, 0  # input indices: (a, alpha) for the unicycle, (a, beta) for the bicycle


@dataclass(frozen=True)
class SceneMetrics:
    """One scene's counts (ticks) and distances (m), times (s); None where x_goal was not reached."""

    scene: str
    label: str
    ticks: int
    active: int
    sensed: int
    lg0_active: int  # active ticks with a sensed obstacle at |Lg h| < LG_ZERO
    lg0_sensed: int
    no_input: int  # sensed, |Lg h| ~ 0 and the row violated
    infeasible: int
    changed_ticks: int  # active ticks with an obstacle sensed
    steer_ticks: int
    accel_ticks: int
    min_lg_sensed: float
    contact_steps: int
    min_clearance: float
    behavior: str
    outcome: str  # the run's outcome (README "Outcomes"): passed, deadlock, timeout, collision, ...
    t_goal: float | None
    path_goal: float | None
    t_goal_free: float | None
    path_goal_free: float | None
    error: str | None = None

    @property
    def extra_time(self) -> float | None:
        return None if self.t_goal is None or self.t_goal_free is None else self.t_goal - self.t_goal_free

    @property
    def extra_path(self) -> float | None:
        return None if self.path_goal is None or self.path_goal_free is None else self.path_goal - self.path_goal_free


def goal_crossing(t: np.ndarray, xy: np.ndarray, x_goal: float) -> tuple[float | None, float | None]:
    """Time (s) and path length (m) at which x first reaches x_goal, linearly
    interpolated between instants; (None, None) if it never does."""
    hit = np.flatnonzero(xy[:, 0] >= x_goal)
    if hit.size == 0:
        return None, None
    j = int(hit[0])
    seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    if j == 0:
        return float(t[0]), 0.0
    x0, x1 = xy[j - 1, 0], xy[j, 0]
    s = (x_goal - x0) / (x1 - x0) if x1 != x0 else 1.0
    return float(t[j - 1] + s * (t[j] - t[j - 1])), float(seg[: j - 1].sum() + s * seg[j - 1])


def measure(result, scene: Scene, free) -> SceneMetrics:
    """Metrics of one run (``result``) against its unobstructed run (``free``)."""
    from c3bf_mj.robots import load_robot
    from c3bf_mj.status import Status

    scn, tr = result.scenario, result.trace
    spec = load_robot(scn.robot)
    model = spec.control_model(heading=scn.initial.theta)
    n = tr.u.shape[0]
    sensed = tr.sensed[:n]
    any_sensed = sensed.any(axis=1)
    lg_zero = sensed & (tr.lg_norm[:n] < LG_ZERO)
    lg0 = lg_zero.any(axis=1)
    active = tr.active[:n]
    # rows that no input can satisfy: Lg h ~ 0 and the row's offset lf + gamma h < 0
    no_input = int((lg_zero & (tr.row_offset[:n] < 0.0)).any(axis=1).sum())
    infeasible = np.isin(tr.status[:n], [Status.SLACK, Status.BRAKE, Status.FAILED])
    u0 = np.clip(tr.u_ref[:n], model.u_min, model.u_max)
    du = np.abs(tr.u[:n] - u0)
    # attribute a change to the obstacle rows only where the speed-limit rows and the coupled-input
    # diamond (the skid-steer UGV's; no rows for a box) alone held at clip(u_ref)
    on = active & any_sensed & tr.limits_hold[:n]
    t_goal, path_goal = goal_crossing(tr.t, tr.x[:, :2], scene.x_goal)
    t_free, path_free = goal_crossing(free.trace.t, free.trace.x[:, :2], scene.x_goal)
    lg_s = tr.lg_norm[:n][sensed]
    return SceneMetrics(
        scene=scene.name,
        label=scene.label,
        ticks=n,
        active=int(active.sum()),
        sensed=int(any_sensed.sum()),
        lg0_active=int((lg0 & active).sum()),
        lg0_sensed=int(lg0.sum()),
        no_input=no_input,
        infeasible=int(infeasible.sum()),
        changed_ticks=int(on.sum()),
        steer_ticks=int((on & (du[:, STEER] > INPUT_TOL)).sum()),
        accel_ticks=int((on & (du[:, ACCEL] > INPUT_TOL)).sum()),
        min_lg_sensed=float(lg_s.min()) if lg_s.size else float("nan"),
        contact_steps=int(tr.contact_steps.sum()),
        min_clearance=float(tr.clearance.min()) if tr.clearance.size else float("nan"),
        behavior=str(result.summary.get("behavior")),
        outcome=str(result.summary.get("outcome")),
        t_goal=t_goal,
        path_goal=path_goal,
        t_goal_free=t_free,
        path_goal_free=path_free,
        error=None if result.error is None else str(result.summary.get("reason", result.error)),
    )


# --------------------------------------------------------------------------- one cell
@dataclass(frozen=True)
class Cell:
    """One grid cell: a filter on a robot against static or moving obstacles, over its scene family."""

    filter: str
    robot: str
    obstacle: str
    scenes: tuple[SceneMetrics, ...]
    results: tuple = ()  # RunResults, kept only when asked for
    wall_s: float = 0.0

    def total(self, name: str) -> int:
        return int(sum(getattr(s, name) for s in self.scenes))

    @property
    def n(self) -> int:
        return len(self.scenes)

    @property
    def contact_scenes(self) -> int:
        return sum(s.contact_steps > 0 for s in self.scenes)

    @property
    def min_clearance(self) -> float:
        return float(min(s.min_clearance for s in self.scenes))

    def frac(self, num: str, den: str) -> float:
        d = self.total(den)
        return self.total(num) / d if d else 0.0

    @property
    def reached(self) -> int:
        return sum(s.extra_time is not None for s in self.scenes)

    def mean_extra(self, what: str) -> float | None:
        vals = [getattr(s, what) for s in self.scenes if getattr(s, what) is not None]
        return float(np.mean(vals)) if vals else None

    def outcomes(self) -> str:
        """"passed 3, deadlock 2" (most frequent first): deadlocks and timeouts count against the filter."""
        names = [s.outcome for s in self.scenes]
        return ", ".join(f"{o} {names.count(o)}" for o in sorted(set(names), key=lambda o: (-names.count(o), o)))

    @property
    def min_lg(self) -> float:
        vals = [s.min_lg_sensed for s in self.scenes if np.isfinite(s.min_lg_sensed)]
        return float(min(vals)) if vals else float("nan")

    @property
    def unsafe(self) -> bool:
        return self.contact_scenes > 0

    @property
    def steered(self) -> bool:
        return self.total("steer_ticks") > 0

    @property
    def accelerated(self) -> bool:
        return self.total("accel_ticks") > 0

    # -- verdicts ------------------------------------------------------------
    def verdict(self, c3bf: Cell | None) -> Measured:
        """The structured measurement; conservatism against ``c3bf``, the C3BF's cell of the same
        robot and obstacle (fewer scenes past x_goal, or more mean extra time)."""
        more = None
        if c3bf is not None:
            mine, ref = self.mean_extra("extra_time"), c3bf.mean_extra("extra_time")
            more = self.reached < c3bf.reached or (mine is not None and ref is not None and mine > ref)
        return Measured(scenes=self.n, contact_scenes=self.contact_scenes, no_input_ticks=self.total("no_input"),
                        relaxed_ticks=self.total("infeasible"), steered=self.steered, accelerated=self.accelerated,
                        more_conservative=more)

    def channels(self) -> str:
        """Which inputs the filter changed, in words."""
        return {(True, True): "steering + acceleration", (True, False): "steering only (no acceleration)",
                (False, True): "acceleration only (no steering)", (False, False): "no input changed"}[
                    (self.steered, self.accelerated)]

    def measured(self) -> str:
        """The measurement in words (the table's "measured" column)."""
        parts = []
        if self.total("sensed") and self.total("lg0_sensed") == self.total("sensed"):
            parts.append("Lg h = 0 at every sensed tick (cannot act)")
        elif self.total("no_input"):
            parts.append(f"Lg h = 0 with the row violated at {self.total('no_input')} ticks")
        if self.total("infeasible"):
            parts.append(f"rows relaxed at {self.total('infeasible')} ticks")
        parts.append(f"contact in {self.contact_scenes}/{self.n} scenes" if self.unsafe else "no contact")
        parts.append(self.channels())
        if not self.unsafe:  # time to the goal means little for a robot that drove into the obstacle
            dt = self.mean_extra("extra_time")
            parts.append(f"passed {self.reached}/{self.n}" + ("" if dt is None else f", +{dt:.2f} s"))
        return "; ".join(parts)


def run_cell(filter_type: str, robot: str, obstacle: str, quick: bool, plant: str, keep: bool = False,
             free_cache: dict | None = None) -> Cell:
    """Run and measure every scene of one cell; ``keep`` keeps the RunResults. ``free_cache``:
    (robot, duration, plant) -> the unobstructed run, shared between cells."""
    from c3bf_mj.runner import run

    free_cache = {} if free_cache is None else free_cache
    metrics, results = [], []
    t0 = time.perf_counter()
    for sc in scenes(robot, obstacle, quick):
        key = (robot, sc.duration, plant)
        if key not in free_cache:  # the same scene without obstacles: only the speed-limit rows, same for every filter
            free_cache[key] = run(scenario(sc, "c3bf", plant, obstacles=False))
        res = run(scenario(sc, filter_type, plant))
        metrics.append(measure(res, sc, free_cache[key]))
        if keep:
            results.append(res)
    return Cell(filter_type, robot, obstacle, tuple(metrics), tuple(results), time.perf_counter() - t0)


def scene_fields() -> list[str]:
    """The names of :class:`SceneMetrics`' fields, in order (the per-scene CSV's columns)."""
    return [f.name for f in fields(SceneMetrics)]
