"""Scenario files: the schema (pydantic), YAML loading and field-path errors.

Every error names the field path the way it is written in the file
(``obstacles[1].motion.velocity``) and, for a choice, the valid values; unknown
keys are errors. ``load_scenario`` raises :class:`ScenarioError` and nothing
else for a bad file.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, Union, get_args

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from c3bf_mj.errors import ScenarioError
from c3bf_mj.input_files import load_yaml
from c3bf_mj.obstacles import Circle, ConstantVelocity, Ellipse, Obstacle, ObstacleField, Static, Waypoints
from c3bf_mj.robots import ROBOT_KINDS, load_robot, robot_names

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
    #: piqp: PIQP + polish on the active set; exact2: the exact 2-input active-set enumeration (PIQP as fallback)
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
    each applies to: ``c3bf_mj.plants.mismatch.APPLIES_TO``."""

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


class Scenario(Section):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-]+$")]
    description: str = ""
    robot: Annotated[str, AfterValidator(_known_robot)]  # shipped (models/) or registered (register_robot)
    plant: Literal["kinematic", "mujoco"] = "mujoco"
    duration: Annotated[Positive, _cap(MAX_DURATION, "s", "durations", symmetric=False)]
    control_hz: Positive = 100.0
    physics_dt: Annotated[float, Field(ge=MIN_PHYSICS_DT, allow_inf_nan=False)] = 0.002
    initial: Initial = Initial()
    reference: Annotated[Union[VelocityPRef, StanleyRef, LaneKeepingRef], Field(discriminator="type")]
    filter: FilterSpec = FilterSpec()
    obstacles: Annotated[list[ObstacleSpec], Field(max_length=MAX_OBSTACLES)] = []
    expect: Expect | None = None  # optional: users write scenes to find out what happens
    noise: Noise = Noise()  # the same as perception.robot's noise (kept for older files)
    perception: Perception = Perception()
    actuation: Actuation = Actuation()
    seed: Annotated[int, Field(ge=0)] = 0
    mismatch: Mismatch = Mismatch()

    # -- domain objects ------------------------------------------------------
    def robot_spec(self):
        """The robot's spec with ``filter.l`` (when set) as the unicycle's reference offset."""
        spec = load_robot(self.robot)
        if self.filter.l is None:
            return spec
        from dataclasses import replace

        offset = spec.reference_offset.copy()
        offset[0] = self.filter.l
        return replace(spec, reference_offset=offset)

    @property
    def cone_robot_radius(self) -> float:
        """m, what the cone's radius adds to an obstacle's bounding radius besides the margin
        (``filter.cone_radius``)."""
        from c3bf_mj.barriers.collision_cone import robot_cone_radius

        return robot_cone_radius(self.robot_spec(), self.filter.cone_radius)

    @property
    def robot_perception(self) -> RobotPerception:
        """``perception.robot``, with the noise of the older ``noise:`` section when that is set."""
        r = self.perception.robot
        if self.noise != Noise():
            return r.model_copy(update=self.noise.model_dump())
        return r

    def delay_ticks(self, seconds: float) -> int:
        """A latency (s) in whole control ticks."""
        return int(round(seconds * self.control_hz))

    def obstacle_field(self) -> ObstacleField:
        return ObstacleField([_obstacle(o) for o in self.obstacles])

    @property
    def expected_behavior(self) -> str | None:
        """The behaviour ``expect`` promises, or None for a scene without ``expect``."""
        return self.expect.behavior if self.expect is not None else None

    @property
    def collides_unfiltered(self) -> bool:
        """Whether filter ``none`` makes contact in this scene (False without ``expect``)."""
        return self.expect is not None and self.expect.collides_unfiltered

    @property
    def ticks(self) -> int:
        return int(round(self.duration * self.control_hz))

    def with_overrides(self, **changes: Any) -> "Scenario":
        """A copy with top-level fields replaced (``plant``, ``filter_type``); the cross-field
        checks run again (ScenarioError, e.g. a mismatch section overridden onto the kinematic plant)."""
        update = dict(changes)
        if "filter_type" in update:
            update["filter"] = self.filter.model_copy(update={"type": update.pop("filter_type")})
        out = self.model_copy(update=update)
        problems = cross_field_problems(out) if update else []
        if problems:
            raise ScenarioError(f"{self.name} with {', '.join(f'{k}={v}' for k, v in changes.items())}: "
                                + "; ".join(problems))
        return out


def _obstacle(spec: ObstacleSpec) -> Obstacle:
    s = spec.shape
    if s.type == "circle":
        shape, orientation = Circle(s.radius, s.height), None
    else:
        shape, orientation = Ellipse(s.semi_axes[0], s.semi_axes[1], s.height), s.orientation
    m = spec.motion
    if m.type == "static":
        motion = Static(tuple(m.position))
    elif m.type == "constant_velocity":
        motion = ConstantVelocity(tuple(m.position), tuple(m.velocity))
    else:
        motion = Waypoints(tuple(tuple(p) for p in m.points))
    return Obstacle(spec.name, shape, motion, orientation)


# -- loading and errors ------------------------------------------------------
def parse_scenario(data: Any, source: str = "<scenario>") -> Scenario:
    """Validate a mapping (as loaded from YAML); raises ScenarioError."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: a scenario is a mapping of fields, got {type(data).__name__}")
    scn = validate(Scenario, data, source)
    problems = cross_field_problems(scn)
    if problems:
        raise ScenarioError(f"{source}: " + "; ".join(problems))
    return scn


def _robots_where(can) -> str:
    """The robots whose vehicle satisfies ``can(vehicle)``, as 'a or b' (for messages)."""
    names = [r for r in robot_names() if can(load_robot(r).vehicle)]
    return " or ".join(names) if names else "no robot"


def cross_field_problems(scn: Scenario) -> list[str]:
    """Checks that span fields, as ``path: message`` strings."""
    out = []
    vehicle = load_robot(scn.robot).vehicle
    if scn.reference.type not in vehicle.references:
        able = _robots_where(lambda v: scn.reference.type in v.references)
        out.append(f"reference.type: {scn.reference.type!r} needs {able}, not {scn.robot}; valid here: "
                   + ", ".join(repr(r) for r in vehicle.references))
    elif scn.reference.type == "lane_keeping":
        gains = vehicle.lane_keeping_gains
        for name in sorted(scn.reference.model_fields_set - {"type", "v_des", "lane_point", "lane_heading", "k1"}):
            if name not in gains:
                out.append(f"reference.{name}: not a lane_keeping gain of {scn.robot}; valid: " + ", ".join(gains))
    if scn.filter.l is not None and not vehicle.apex_offset_settable:
        out.append(f"filter.l: applies to {_robots_where(lambda v: v.apex_offset_settable)} (the unicycle's apex "
                   f"offset) only, not {scn.robot}")
    from c3bf_mj.plants.mismatch import mismatch_problems

    out += mismatch_problems(scn.mismatch, scn.robot, scn.plant)
    names = [o.name for o in scn.obstacles]
    for i, n in enumerate(names):
        if n in names[:i]:
            out.append(f"obstacles[{i}].name: {n!r} is used twice; obstacle names must be unique")
    if scn.ticks < 1:
        out.append("duration: duration * control_hz must give at least one control tick")
    if scn.duration * scn.control_hz > MAX_TICKS:
        out.append(f"control_hz: duration * control_hz = {scn.duration * scn.control_hz:.6g} control ticks is beyond "
                   f"the cap of {MAX_TICKS} ticks (the trace is held in memory)")
    out += physics_dt_problems(scn.physics_dt, scn.control_hz)
    if not vehicle.has_yaw_rate and scn.initial.omega != 0.0:
        out.append(f"initial.omega: applies to {_robots_where(lambda v: v.has_yaw_rate)} only, not {scn.robot}")
    if scn.noise != Noise() and scn.perception.robot.model_dump(exclude={"latency"}) != RobotPerception().model_dump(exclude={"latency"}):
        out.append("noise: set the robot's noise in perception.robot or in noise, not both")
    for path, value in (("perception.robot.latency", scn.perception.robot.latency), ("actuation.delay", scn.actuation.delay)):
        ticks = value * scn.control_hz
        if abs(ticks - round(ticks)) > 1e-6:
            out.append(f"{path}: {value:g} s is not a whole number of control periods (1/control_hz = "
                       f"{1.0 / scn.control_hz:g} s); delays are exact to the tick")
    return out + initial_contacts(scn)


def physics_dt_problems(physics_dt: float, control_hz: float) -> list[str]:
    """``physics_dt: ...`` unless the physics step (s) divides the control period ``1/control_hz``
    into a whole number of steps (the MuJoCo plant runs that many steps per control tick)."""
    period = 1.0 / control_hz
    substeps = round(period / physics_dt)
    if physics_dt > period:
        return [f"physics_dt: {physics_dt:g} s is longer than the control period 1/control_hz = {period:g} s "
                f"(control_hz: {control_hz:g})"]
    if abs(substeps * physics_dt - period) > 1e-9:
        return [f"physics_dt: {physics_dt:g} s does not divide the control period 1/control_hz = {period:g} s "
                f"(control_hz: {control_hz:g}) into whole steps; e.g. {period / max(substeps, 1):.12g} s does"]
    return []


def initial_contacts(scn: Scenario) -> list[str]:
    """``obstacles[i]: ...`` for every obstacle the robot's footprint overlaps at t = 0
    (the kinematic plant's geometry: footprint from the model, obstacle outlines)."""
    field = scn.obstacle_field()
    if not len(field):
        return []
    i = scn.initial
    d = field.clearances(load_robot(scn.robot).footprint, (i.x, i.y, i.theta), 0.0)
    return [f"obstacles[{j}]: the robot starts in contact with {o.name!r} (overlap {-d[j]:.3g} m at t = 0); "
            f"move the obstacle or initial.x, initial.y" for j, o in enumerate(field.obstacles) if d[j] < 0.0]


def read_yaml_mapping(path: str | Path, what: str = "scenario") -> dict:
    """The YAML mapping in ``path``; ScenarioError for an unreadable or binary file, bad YAML or a non-mapping."""
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a {what} is a mapping of fields, got {type(data).__name__}")
    return data


def validate(model: type[BaseModel], data: dict, source: str):
    """``model.model_validate(data)`` with errors as one ScenarioError naming every field path."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(f"{source}: " + "; ".join(format_errors(exc, data))) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate one scenario file; raises ScenarioError naming the field."""
    return parse_scenario(read_yaml_mapping(path), str(path))


def format_errors(exc: ValidationError, data: Any) -> list[str]:
    """One ``path: message`` string per pydantic error, with paths as written in the file."""
    out = []
    for err in exc.errors():
        path = field_path(err["loc"], data)
        out.append(f"{path or '(top level)'}: {_message(err, path)}")
    return out


def field_path(loc: tuple, data: Any) -> str:
    """Render a pydantic location as ``a.b[1].c``, dropping union tags."""
    text, node = "", data
    for j, part in enumerate(loc):
        if isinstance(part, int):
            text += f"[{part}]"
            node = node[part] if isinstance(node, list) and part < len(node) else None
            continue
        if isinstance(node, dict) and part not in node and node.get("type") == part:
            continue  # the tag pydantic adds for a discriminated union
        if isinstance(node, dict) and list(node) == [part] and loc[j + 1: j + 2] == (part,):
            continue  # the tag of a union told apart by its one key (the sweep's distributions)
        if part.startswith("function-") or part in ("list[float]", "float"):
            continue
        text += ("." if text else "") + part
        node = node.get(part) if isinstance(node, dict) else None
    return text


def _tag_choices(*models: type[BaseModel]) -> str:
    return ", ".join(repr(a) for m in models for a in get_args(m.model_fields["type"].annotation))


#: the valid ``type`` values of each discriminated section, from the schema itself
UNION_TAGS = {
    "shape": _tag_choices(CircleShape, EllipseShape),
    "motion": _tag_choices(StaticMotion, ConstantVelocityMotion, WaypointsMotion),
    "reference": _tag_choices(VelocityPRef, StanleyRef, LaneKeepingRef),
}


def _message(err: dict, path: str) -> str:
    error_type, msg = err["type"], err["msg"]
    if error_type == "extra_forbidden":
        return "unknown key"
    if error_type == "missing":
        return "required field is missing"
    if error_type == "finite_number":
        return f"must be a finite number, got {err.get('input')!r}"
    if error_type == "union_tag_invalid":
        return f"unknown type {err['ctx']['tag']!r}; valid: {err['ctx']['expected_tags']}"
    if error_type == "union_tag_not_found":
        section = path.rsplit(".", 1)[-1]
        return f"needs a 'type'; valid: {UNION_TAGS.get(section, '(see the README)')}"
    if error_type == "literal_error":
        return f"{err.get('input')!r} is not valid; valid: {err['ctx']['expected']}"
    if error_type == "value_error":
        return msg.removeprefix("Value error, ")
    if error_type == "too_long":
        return f"has {err['ctx']['actual_length']} items; the cap is {err['ctx']['max_length']}"
    if error_type == "too_short":
        return f"has {err['ctx']['actual_length']} items; needs at least {err['ctx']['min_length']}"
    got = err.get("input")
    if isinstance(got, float) and math.isnan(got):
        return "must be a number, got NaN"
    return f"{msg[0].lower()}{msg[1:]} (got {got!r})" if not isinstance(got, (dict, list)) else msg
