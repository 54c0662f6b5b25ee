"""Generated scene families that try to break the filter, for every robot.

Each family is a function ``(robot, plant, backup) -> list[FamilyScene]`` that
builds validated scenarios from a grid of parameters (no hand-picked scenes):

- ``head_on_scan``: a static barrel (r 0.3 m) ahead, front clearance
  0.55-1.5 m x lateral offset 0-0.35 m, at the robot's top speed;
- ``inside_circle``: the barrel already inside the cone's circle at the start
  (the reference point closer than r), at rest, slow (0.2 m/s) and brisk (0.5 m/s);
- ``crosser_stops``: an obstacle crosses at 0.6 m/s and stops in the lane,
  0.3-1.0 m ahead of where the robot's front would be, at 0.5 and 1.0 m/s;
- ``lead_stops``: a lead vehicle in the lane at half the robot's speed stops
  dead after 1 or 2 s, starting 1 or 2 m ahead;
- ``dead_ahead``: a barrel on the centre line 0.3-2.5 m ahead at 0.5, 1.0 m/s
  and top speed;
- ``traffic``: seeded mixed traffic (``c3bf_mj.traffic``), 8 moving circles
  (r 0.1-0.25 m, 0.2-0.6 m/s, crossing or oncoming) aimed at the robot's path
  2-6 m ahead at 1 m/s, 4 draws: obstacles that keep moving, several at once.

The robot starts at the origin heading +x with ``v_des`` = its speed, filter
c3bf (``filter.backup`` as given), sensing radius 5 m, margin 0.05 m.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from c3bf_mj.barriers import CollisionCone
from c3bf_mj.robots import load_robot
from c3bf_mj.scenario import Scenario, parse_scenario
from c3bf_mj.traffic import TRAFFIC_STREAM, TrafficSpec, generate

BARREL = 0.3  # m, radius of the static obstacles
MARGIN = 0.05  # m
ROBOTS = ("diff_drive_4x4", "ackermann_1_10", "point_mass")


@dataclass(frozen=True)
class FamilyScene:
    family: str
    params: dict = field(hash=False)
    scenario: Scenario = field(hash=False)

    @property
    def label(self) -> str:
        return f"{self.scenario.robot}-{self.family}-" + "-".join(f"{k}{v}" for k, v in self.params.items())


def _front(robot: str) -> float:
    """Distance (m) from the state's origin to the front of the footprint."""
    fp = load_robot(robot).footprint
    return float(fp.vertices[:, 0].max() + fp.radius)


def _top_speed(robot: str) -> float:
    return float(load_robot(robot).speed_range[1])


def _scene(family, params, robot, plant, backup, v, obstacles, duration=8.0, v_des=None) -> FamilyScene:
    """``obstacles``: obstacle mappings, or a callable (scene mapping) -> them."""
    tag = "_".join(f"{k}{v}".replace(".", "p").replace("-", "m") for k, v in params.items())
    data = {
        "name": f"{family}_{robot}_{tag}",
        "description": f"{family} {params}",
        "robot": robot,
        "plant": plant,
        "duration": duration,
        "initial": {"x": 0.0, "y": 0.0, "theta": 0.0, "v": v},
        "reference": {"type": "velocity_p", "v_des": v if v_des is None else v_des},
        "filter": {"type": "c3bf", "backup": backup, "sensing_radius": 5.0, "margin": MARGIN},
        "obstacles": [],
    }
    data["obstacles"] = obstacles(data) if callable(obstacles) else obstacles
    return FamilyScene(family, params, parse_scenario(data, f"family {family} {params}"))


def _barrel(x: float, y: float, name: str = "barrel") -> dict:
    return {"name": name, "shape": {"type": "circle", "radius": BARREL}, "motion": {"type": "static", "position": [x, y]}}


def head_on_scan(robot: str, plant: str, backup: str) -> list[FamilyScene]:
    v, front = _top_speed(robot), _front(robot)
    return [
        _scene("head_on_scan", {"clearance": c, "offset": o}, robot, plant, backup, v, [_barrel(front + c + BARREL, o)])
        for c in (0.55, 0.7, 0.85, 1.0, 1.2, 1.5)
        for o in (0.0, 0.15, 0.35)
    ]


def inside_circle(robot: str, plant: str, backup: str) -> list[FamilyScene]:
    spec, front = load_robot(robot), _front(robot)
    apex = float(spec.reference_offset[0])
    r = CollisionCone(spec.robot_radius, MARGIN, 1.0).radius_of(BARREL)
    clearance = min(0.25, 0.5 * (r - BARREL - (front - apex)))  # |p| < r: inside the circle
    return [
        _scene("inside_circle", {"speed": v, "offset": o}, robot, plant, backup, v,
               [_barrel(front + clearance + BARREL, o)], duration=6.0, v_des=0.5)
        for v in (0.0, 0.2, 0.5)
        for o in (0.0, 0.2)
    ]


def crosser_stops(robot: str, plant: str, backup: str) -> list[FamilyScene]:
    front, out = _front(robot), []
    for v in (0.5, 1.0):
        for gap in (0.3, 0.6, 1.0):
            t_stop = 3.0
            x = front + v * t_stop + gap + BARREL  # ahead of where the front would be at t_stop
            y0 = 0.6 * t_stop  # crosses at 0.6 m/s from the left
            wp = [[0.0, x, y0], [t_stop, x, 0.0], [t_stop + 100.0, x, 0.0]]
            obs = [{"name": "crosser", "shape": {"type": "circle", "radius": BARREL}, "motion": {"type": "waypoints", "points": wp}}]
            out.append(_scene("crosser_stops", {"speed": v, "gap": gap}, robot, plant, backup, v, obs, duration=8.0))
    return out


def lead_stops(robot: str, plant: str, backup: str) -> list[FamilyScene]:
    front, out = _front(robot), []
    v = min(1.0, _top_speed(robot))
    for gap in (1.0, 2.0):
        for t_stop in (1.0, 2.0):
            x0 = front + gap + BARREL
            x1 = x0 + 0.5 * v * t_stop
            wp = [[0.0, x0, 0.0], [t_stop, x1, 0.0], [t_stop + 100.0, x1, 0.0]]
            obs = [{"name": "lead", "shape": {"type": "circle", "radius": BARREL}, "motion": {"type": "waypoints", "points": wp}}]
            out.append(_scene("lead_stops", {"gap": gap, "stop": t_stop}, robot, plant, backup, v, obs, duration=8.0))
    return out


def dead_ahead(robot: str, plant: str, backup: str) -> list[FamilyScene]:
    front = _front(robot)
    speeds = sorted({0.5, 1.0, _top_speed(robot)})
    return [
        _scene("dead_ahead", {"speed": v, "distance": d}, robot, plant, backup, v, [_barrel(front + d + BARREL, 0.0)])
        for v in speeds
        for d in (0.3, 0.6, 1.2, 2.5)
    ]


TRAFFIC = TrafficSpec(pattern="mixed", count=8, radius=[0.1, 0.25], speed=[0.2, 0.6], band=[2.0, 6.0], lateral=1.0,
                      spread=1.5, heading_jitter=0.3, clear=1.0, clear_s=2.0, height=0.15)


def traffic(robot: str, plant: str, backup: str) -> list[FamilyScene]:
    v = min(1.0, _top_speed(robot))
    draw = lambda i: lambda data: generate(TRAFFIC, data, np.random.default_rng([0, i, TRAFFIC_STREAM]))  # noqa: E731
    return [_scene("traffic", {"count": TRAFFIC.count, "draw": i}, robot, plant, backup, v, draw(i), duration=12.0)
            for i in range(4)]


FAMILIES = {f.__name__: f for f in (head_on_scan, inside_circle, crosser_stops, lead_stops, dead_ahead, traffic)}


def all_scenes(robot: str, plant: str, backup: str, families=tuple(FAMILIES)) -> list[FamilyScene]:
    return [s for name in families for s in FAMILIES[name](robot, plant, backup)]
