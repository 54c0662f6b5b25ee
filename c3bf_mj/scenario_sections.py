"""The scenario file's sections (pydantic models) and the caps on their values.

``c3bf_mj.scenario`` assembles them into :class:`~c3bf_mj.scenario.Scenario` (and re-exports
every name here). Caps keep a typo from allocating gigabytes or hanging a run; each error
names the cap and the unit.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from c3bf_mj.robots import ROBOT_KINDS, robot_names

ROBOTS = tuple(ROBOT_KINDS)  # the shipped robots; robot_names() adds the registered ones
PLANTS = ("kinematic", "mujoco")
FILTERS = ("c3bf", "dpcbf", "ellipse", "hocbf", "none")

# -- caps: beyond them the physics, the solver or the memory give out (README "Scenario format") --
MAX_DURATION = 3600.0  #: s
MAX_TICKS = 1_000_000  #: duration * control_hz; the trace is allocated up front
MIN_PHYSICS_DT = 1e-4  #: s
MAX_OBSTACLES = 200
MAX_POSITION = 1e4  #: m, |x| and |y| of every position and point
MAX_SIZE = 100.0  #: m, radii, semi-axes, heights and the margin
MAX_SPEED = 50.0  #: m/s, the robot's v and v_des, an obstacle's speed, a waypoint segment's speed
MAX_YAW_RATE = 50.0  #: rad/s, the initial omega
MAX_NOISE_STD = 10.0  #: m, rad or m/s, every noise standard deviation
MAX_POINTS = 1000  #: points of a waypoints motion or a spline path
MAX_PATH_LENGTH = 1e4  #: m, a spline path (sampled every 1 cm)


def _cap(limit: float, unit: str, what: str, symmetric: bool = True):
    """A validator: |value| (or value) at most ``limit``; the message names the cap."""
    unit = f" {unit}" if unit else ""

    def check(v: float) -> float:
        if (abs(v) if symmetric else v) > limit:
            bound = f"|value| <= {limit:g}" if symmetric else f"at most {limit:g}"
            raise ValueError(f"{v:g}{unit} is beyond the cap on {what} ({bound}{unit})")
        return v

    return AfterValidator(check)


Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Coordinate = Annotated[Finite, _cap(MAX_POSITION, "m", "positions")]
Size = Annotated[Positive, _cap(MAX_SIZE, "m", "sizes", symmetric=False)]
Speed = Annotated[Finite, _cap(MAX_SPEED, "m/s", "speeds")]
Point = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]


def _noise(unit: str):
    return Annotated[NonNegative, _cap(MAX_NOISE_STD, unit, "noise", symmetric=False)]


def _velocity_cap(v: list[float]) -> list[float]:
    speed = math.hypot(*v)
    if speed > MAX_SPEED:
        raise ValueError(f"speed {speed:.6g} m/s is beyond the cap on speeds ({MAX_SPEED:g} m/s)")
    return v


def _distinct_path(points: list[list[float]]) -> list[list[float]]:
    steps = [math.dist(a, b) for a, b in zip(points, points[1:])]
    for j, d in enumerate(steps):
        if d == 0.0:
            raise ValueError(f"[{j + 1}] repeats [{j}]; a spline needs distinct consecutive points")
    if sum(steps) > MAX_PATH_LENGTH:
        raise ValueError(f"the path is {sum(steps):.6g} m long; the cap on path length is {MAX_PATH_LENGTH:g} m")
    return points


def _waypoint_times(points: list[list[float]]) -> list[list[float]]:
    for j, ((t0, x0, y0), (t1, x1, y1)) in enumerate(zip(points, points[1:])):
        if t1 <= t0:
            raise ValueError("waypoint times [t, x, y] must be strictly increasing")
        speed = math.hypot(x1 - x0, y1 - y0) / (t1 - t0)
        if speed > MAX_SPEED:
            raise ValueError(f"[{j}] -> [{j + 1}] moves at {speed:.6g} m/s; the cap on speeds is {MAX_SPEED:g} m/s")
    return points


def _known_robot(name: str) -> str:
    names = robot_names()
    if name not in names:
        listed = ", ".join(repr(n) for n in names[:-1]) + f" or {names[-1]!r}"
        raise ValueError(f"{name!r} is not valid; valid: {listed}")
    return name


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Initial(Section):
    x: Coordinate = 0.0
    y: Coordinate = 0.0
    theta: Finite = 0.0
    v: Speed = 0.0
    omega: Annotated[Finite, _cap(MAX_YAW_RATE, "rad/s", "yaw rates")] = 0.0


class VelocityPRef(Section):
    type: Literal["velocity_p"]
    v_des: Speed
    k1: Positive = 1.0
    k2: NonNegative = 1.0


class SplinePath(Section):
    type: Literal["spline"]
    points: Annotated[list[Point], Field(min_length=2, max_length=MAX_POINTS), AfterValidator(_distinct_path)]


class StanleyRef(Section):
    type: Literal["stanley"]
    path: SplinePath
    v_des: Speed
    k: Positive = 1.0
    k_soft: Positive = 0.5
    k1: Positive = 1.0


class LaneKeepingRef(Section):
    """Track a straight lane through ``lane_point`` along ``lane_heading`` and return to it
    (c3bf_mj/controllers/lane_keeping.py): the unicycle by PD on lateral and heading error,
    the car by Stanley's law on the lane line."""

    type: Literal["lane_keeping"]
    v_des: Speed
    lane_point: Point = [0.0, 0.0]
    lane_heading: Finite = 0.0  # rad
    k1: Positive = 1.0  # 1/s, speed gain
    k_lat: NonNegative = 1.0  # rad/s per m (unicycle: omega_des = -k_lat e - k_head psi)
    k_head: NonNegative = 1.0  # 1/s (unicycle)
    k2: NonNegative = 2.0  # 1/s, alpha = k2 (omega_des - omega) (unicycle)
    k: Positive = 1.0  # Stanley gain (car)
    k_soft: Positive = 0.5  # m/s, Stanley softening (car)


#: filter.cone_radius: what the cone's radius adds to the obstacle's bounding radius (+ margin)
CONE_RADII = ("covering", "paper")
MAX_APEX_OFFSET = 1.0  #: m, filter.l


class FilterSpec(Section):
    type: Literal["c3bf", "dpcbf", "ellipse", "hocbf", "none"] = "c3bf"
    gamma: Positive = 1.0
    hocbf_kappa: Positive = 1.0  # 1/s, the linear class-K gain inside h2 = h1' + kappa h1
    #: DPCBF (dpcbf only; c3bf_mj/barriers/dpcbf.py): h = v_x + lambda v_y^2 + mu in the line-of-sight frame,
    #: lambda = k_lambda kappa sqrt(|p|^2 - R^2)/|v|, mu = k_mu kappa sqrt(|p|^2 - R^2), R = scale r; the paper's defaults
    dpcbf_k_lambda: Annotated[Positive, _cap(100.0, "", "dpcbf_k_lambda", symmetric=False)] = 0.1
    dpcbf_k_mu: Annotated[Positive, _cap(100.0, "", "dpcbf_k_mu", symmetric=False)] = 0.5
    dpcbf_scale: Annotated[Finite, Field(gt=1.0), _cap(10.0, "", "dpcbf_scale", symmetric=False)] = 1.05
    sensing_radius: Positive = 5.0
    margin: Annotated[NonNegative, _cap(MAX_SIZE, "m", "sizes", symmetric=False)] = 0.05
    #: fixed: r = obstacle + robot radius + margin; uncertainty: also + margin_k * sigma (the tracker's
    #: position standard deviation) + closing speed * total latency (README "Perception")
    margin_policy: Literal["fixed", "uncertainty"] = "fixed"
    margin_k: Annotated[NonNegative, _cap(10.0, "", "margin_k", symmetric=False)] = 2.0
    infeasible: Literal["slack", "brake"] = "slack"
    speed_gamma: Positive = 5.0
    #: braking: braking-distance rows (relaxed last) + the closing-speed row inside the cone's circle;
    #: none: the paper's pure CBF (the cone row with the square root held inside the circle)
    backup: Literal["braking", "none"] = "braking"
    backup_gamma: Positive = 5.0  # 1/s, gain of the braking-distance rows
    #: covering: the radius about the cone's apex that covers the robot's footprint (default);
    #: paper: w/2, w the footprint's largest dimension (r = max(c1, c2) + w/2, `Fig:Construction of Collision Cone`)
    cone_radius: Literal["covering", "paper"] = "covering"
    #: m, the unicycle's l: the cone's apex (the paper's body centre) ahead of the drive axle
    #: (`eq:positionvectorunicycle`); default: the model's ``reference_point`` site
    l: Annotated[Positive, _cap(MAX_APEX_OFFSET, "m", "l", symmetric=False)] | None = None
    #: piqp: PIQP + polish on the active set; exact2: exact 2-input solvers for the hard QP and, past 16 rows, the slack stages (qp2.py; PIQP as fallback)
    solver: Literal["piqp", "exact2"] = "exact2"


class CircleShape(Section):
    type: Literal["circle"]
    radius: Size
    height: Size = 1.0


class EllipseShape(Section):
    type: Literal["ellipse"]
    semi_axes: Annotated[list[Size], Field(min_length=2, max_length=2)]
    height: Size = 1.0
    orientation: Finite | None = None


class StaticMotion(Section):
    type: Literal["static"]
    position: Point


class ConstantVelocityMotion(Section):
    type: Literal["constant_velocity"]
    position: Point
    velocity: Annotated[list[Finite], Field(min_length=2, max_length=2), AfterValidator(_velocity_cap)]


class WaypointsMotion(Section):
    type: Literal["waypoints"]
    points: Annotated[
        list[Annotated[list[Annotated[Finite, _cap(MAX_POSITION, "", "times and positions")]],
                       Field(min_length=3, max_length=3)]],
        Field(min_length=2, max_length=MAX_POINTS),
        AfterValidator(_waypoint_times),
    ]


class ObstacleSpec(Section):
    name: Annotated[str, Field(min_length=1)]
    shape: Annotated[Union[CircleShape, EllipseShape], Field(discriminator="type")]
    motion: Annotated[Union[StaticMotion, ConstantVelocityMotion, WaypointsMotion], Field(discriminator="type")]


class Expect(Section):
    behavior: Literal["turning", "braking", "reversing", "overtaking", "passing"]
    #: filter ``none`` makes contact in this scene (the obstacle lies on the path)
    collides_unfiltered: bool = True
    #: s, the outcome is ``deadlock`` when the robot stood held by the filter for the last this long
    deadlock_s: Annotated[Positive, _cap(MAX_DURATION, "s", "durations", symmetric=False)] = 5.0


class Mismatch(Section):
    """MuJoCo plant only: the robot model differs from the nominal one; the filter's
    control model and the drives stay nominal. Exactly what each scale changes in
    the compiled MjModel: ``c3bf_mj.plants.mismatch.apply_mismatch``. Which robots
    each applies to: their vehicle's ``mismatch_fields`` (``c3bf_mj/vehicles/``)."""

    mass_scale: Annotated[Positive, Field(ge=0.1, le=10.0)] = 1.0  # every robot body's mass and inertia
    friction_scale: Annotated[Positive, Field(ge=0.1, le=10.0)] = 1.0  # sliding friction, wheels and floor
    #: wheel radius; 0.6..1.5: below 0.6 the car's chassis plate reaches the floor, beyond 1.87 the UGV's wheels overlap
    wheel_radius_scale: Annotated[Positive, Field(ge=0.6, le=1.5)] = 1.0
    #: the car's steering servo runs this many times slower; 0.5..10: below 0.5 the servo (time constant
    #: 32 ms at 1.0) is too fast for the 2 ms physics step and overshoots on the floor
    steering_lag_scale: Annotated[Positive, Field(ge=0.5, le=10.0)] = 1.0

    @property
    def is_nominal(self) -> bool:
        """Every scale 1.0: the plant leaves the compiled model untouched."""
        return all(v == 1.0 for v in self.model_dump().values())


class Noise(Section):
    position_std: _noise("m") = 0.0
    heading_std: _noise("rad") = 0.0
    velocity_std: _noise("m/s") = 0.0  # (and rad/s for omega)


MAX_LATENCY = 5.0  #: s, every latency and delay
MAX_RATE = 1000.0  #: Hz, the obstacle tracker's measurement rate


def _latency():
    return Annotated[NonNegative, _cap(MAX_LATENCY, "s", "latencies", symmetric=False)]


class ObstaclePerception(Section):
    """How the filter learns the obstacles: exact (``ground_truth``) or a Kalman tracker."""

    type: Literal["ground_truth", "tracker"] = "ground_truth"
    rate_hz: Annotated[Positive, _cap(MAX_RATE, "Hz", "measurement rates", symmetric=False)] = 20.0
    position_std: _noise("m") = 0.03
    dropout: Annotated[float, Field(ge=0.0, lt=1.0, allow_inf_nan=False)] = 0.0
    latency: _latency() = 0.05
    accel_std: _noise("m/s^2") = 0.5  # the tracker's process noise (constant-velocity model)


class RobotPerception(Section):
    """The robot's state estimate: Gaussian noise on the true state ``latency`` s old."""

    position_std: _noise("m") = 0.0
    heading_std: _noise("rad") = 0.0
    velocity_std: _noise("m/s") = 0.0  # (and rad/s for omega)
    latency: _latency() = 0.0


class Perception(Section):
    obstacles: ObstaclePerception = ObstaclePerception()
    robot: RobotPerception = RobotPerception()


class Actuation(Section):
    delay: _latency() = 0.0  # s from the filter's output to the actuators (zero-order hold)
