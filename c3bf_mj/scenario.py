"""Scenario files: the schema (pydantic; its sections in c3bf_mj/scenario_sections.py), YAML loading
and field-path errors.

Every error names the field path the way it is written in the file
(``obstacles[1].motion.velocity``) and, for a choice, the valid values; unknown
keys are errors. ``load_scenario`` raises :class:`ScenarioError` and nothing
else for a bad file.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, Union, get_args

from pydantic import AfterValidator, BaseModel, Field, ValidationError

from c3bf_mj.errors import ScenarioError
from c3bf_mj.input_files import load_yaml
from c3bf_mj.obstacles import Circle, ConstantVelocity, Ellipse, Obstacle, ObstacleField, Static, Waypoints
from c3bf_mj.robots import load_robot, robot_names
from c3bf_mj.scenario_sections import (  # noqa: F401  (re-exported: the schema's sections)
    ROBOTS, PLANTS, FILTERS, MAX_DURATION, MAX_TICKS, MIN_PHYSICS_DT, MAX_OBSTACLES, MAX_POSITION, MAX_SIZE,
    MAX_SPEED, MAX_YAW_RATE, MAX_NOISE_STD, MAX_POINTS, MAX_PATH_LENGTH, _cap, Finite, Positive, NonNegative, Coordinate,
    Size, Speed, Point, _known_robot, Section, Initial, VelocityPRef, SplinePath, StanleyRef, LaneKeepingRef,
    CONE_RADII, MAX_APEX_OFFSET, FilterSpec, CircleShape, EllipseShape, StaticMotion,
    ConstantVelocityMotion, WaypointsMotion, ObstacleSpec, Expect, Mismatch, Noise, MAX_LATENCY, MAX_RATE,
    _latency, ObstaclePerception, RobotPerception, Perception, Actuation,
)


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
