"""Seeded random traffic: N moving obstacles whose paths conflict with the robot's route.

A sweep file's ``traffic:`` section (``scenarios/density/*.yaml``) replaces the
base scene's obstacles with ``count`` generated ones, drawn for run i from
``numpy.random.default_rng([seed, i, TRAFFIC_STREAM])``::

    traffic:
      pattern: mixed          # crossing | oncoming | mixed (each obstacle crossing or oncoming, 1:1)
      count: 20               # obstacles, 1..200
      radius: [0.1, 0.25]     # m, circles, uniform
      speed: [0.2, 0.6]       # m/s, uniform
      band: [2.0, 12.0]       # m along the route: where the conflict points lie
      lateral: 1.5            # m: conflict points within this of the route, uniform
      spread: 2.0             # s: conflict time = (route distance) / v_des + uniform(-spread, spread)
      heading_jitter: 0.3     # rad: direction of travel within this of the pattern's direction
      clear: 1.0              # m, kept clear round the start and the goal (obstacle outline to the point)
      clear_s: 2.0            # s: the start is kept clear for this long from t = 0

Each obstacle is aimed at the robot's nominal motion: it passes its conflict
point q (route distance s ~ U(band), lateral offset ~ U(-lateral, lateral)) at
about the time the unobstructed robot, driving at ``v_des`` from the start,
gets there. Crossing obstacles move across the route (either side), oncoming
ones against it; all at constant velocity. The start S (the scene's
``initial`` position) and the goal G = S + (band[1] + clear) along the route are
kept clear: a draw whose outline comes within ``clear`` of S during
[0, clear_s] or of G from the time the unobstructed robot would reach it to
the end of the run is drawn again (at most ``MAX_TRIES`` times, then an error).
The route is the initial heading (``velocity_p``; ``stanley`` is not supported).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from c3bf_mj.errors import ScenarioError
from c3bf_mj.scenario import MAX_OBSTACLES, Finite, Positive, Section
from c3bf_mj.sums import dot, norm

PATTERNS = ("crossing", "oncoming", "mixed")
#: the third word of run i's generator seed [seed, i, TRAFFIC_STREAM] (the sweep's own draws use [seed, i])
TRAFFIC_STREAM = 7
MAX_TRIES = 1000

Range = Annotated[list[Annotated[float, Field(ge=0, allow_inf_nan=False)]], Field(min_length=2, max_length=2)]


class TrafficSpec(Section):
    pattern: Literal["crossing", "oncoming", "mixed"] = "mixed"
    count: Annotated[int, Field(ge=1, le=MAX_OBSTACLES)]
    radius: Range = [0.1, 0.3]
    speed: Range = [0.2, 0.6]
    band: Annotated[list[Finite], Field(min_length=2, max_length=2)] = [2.0, 12.0]
    lateral: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 1.5
    spread: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 2.0
    heading_jitter: Annotated[float, Field(ge=0, le=1.5, allow_inf_nan=False)] = 0.3
    clear: Positive = 1.0
    clear_s: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 2.0
    height: Positive = 1.0

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("radius", "speed", "band"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name}: [low, high] needs low <= high")
        if self.radius[0] <= 0 or self.speed[0] <= 0:
            raise ValueError("radius and speed ranges must be > 0")
        if self.band[0] <= self.clear:
            raise ValueError(f"band starts at {self.band[0]:g} m, within clear = {self.clear:g} m of the start")
        return self


def _min_distance(c0: np.ndarray, u: np.ndarray, point: np.ndarray, t0: float, t1: float) -> float:
    """min over t in [t0, t1] of |c0 + u t - point| (m)."""
    if t1 < t0:
        return np.inf
    d = c0 - point
    uu = dot(u, u)
    t = t0 if uu == 0.0 else float(np.clip(-dot(d, u) / uu, t0, t1))
    return norm(d + u * t)


def generate(spec: TrafficSpec, scene: dict, rng: np.random.Generator, where: str = "traffic") -> list[dict]:
    """``spec.count`` obstacle mappings (scenario format) for the scene mapping ``scene``."""
    ref = scene.get("reference", {})
    if ref.get("type") != "velocity_p":
        raise ScenarioError(f"{where}: traffic needs a velocity_p reference (the route is the initial heading)")
    v_des = float(ref["v_des"])
    if v_des <= 0:
        raise ScenarioError(f"{where}: traffic needs reference.v_des > 0, got {v_des:g}")
    init = scene.get("initial", {})
    start = np.array([float(init.get("x", 0.0)), float(init.get("y", 0.0))])
    th = float(init.get("theta", 0.0))
    e = np.array([np.cos(th), np.sin(th)])
    e_perp = np.array([-e[1], e[0]])
    duration = float(scene["duration"])
    goal_s = spec.band[1] + spec.clear
    goal, t_goal = start + goal_s * e, goal_s / v_des
    out = []
    for j in range(spec.count):
        for _ in range(MAX_TRIES):
            pattern = spec.pattern if spec.pattern != "mixed" else ("crossing" if rng.random() < 0.5 else "oncoming")
            radius = float(rng.uniform(*spec.radius))
            speed = float(rng.uniform(*spec.speed))
            s = float(rng.uniform(*spec.band))
            q = start + s * e + float(rng.uniform(-spec.lateral, spec.lateral)) * e_perp
            t_c = max(s / v_des + float(rng.uniform(-spec.spread, spec.spread)), 0.0)
            base = (e_perp if rng.random() < 0.5 else -e_perp) if pattern == "crossing" else -e
            a = float(rng.uniform(-spec.heading_jitter, spec.heading_jitter))
            u = speed * np.array([np.cos(a) * base[0] - np.sin(a) * base[1], np.sin(a) * base[0] + np.cos(a) * base[1]])
            c0 = q - t_c * u
            if (_min_distance(c0, u, start, 0.0, spec.clear_s) - radius >= spec.clear
                    and _min_distance(c0, u, goal, t_goal, duration) - radius >= spec.clear):
                break
        else:
            raise ScenarioError(f"{where}: obstacle {j}: no draw in {MAX_TRIES} kept the start and goal clear; "
                                f"widen traffic.band or traffic.lateral, or lower traffic.clear")
        out.append({"name": f"{pattern}_{j:03d}", "shape": {"type": "circle", "radius": round(radius, 6), "height": spec.height},
                    "motion": {"type": "constant_velocity", "position": [round(float(c0[0]), 6), round(float(c0[1]), 6)],
                               "velocity": [round(float(u[0]), 6), round(float(u[1]), 6)]}})
    return out


def goal_point(spec: TrafficSpec, scene: dict) -> tuple[np.ndarray, np.ndarray]:
    """The start S (2,) and the goal G (2,) m that ``generate`` keeps clear."""
    init = scene.get("initial", {})
    start = np.array([float(init.get("x", 0.0)), float(init.get("y", 0.0))])
    th = float(init.get("theta", 0.0))
    return start, start + (spec.band[1] + spec.clear) * np.array([np.cos(th), np.sin(th)])
