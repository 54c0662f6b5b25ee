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

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from c3bf_mj.errors import ScenarioError
from c3bf_mj.obstacles import Circle, ConstantVelocity, Ellipse, Obstacle, ObstacleField, Static, Waypoints
from c3bf_mj.robots import ROBOT_KINDS

ROBOTS = tuple(ROBOT_KINDS)
PLANTS = ("kinematic", "mujoco")
FILTERS = ("c3bf", "ellipse", "hocbf", "none")

Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Point = Annotated[list[Finite], Field(min_length=2, max_length=2)]


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Initial(Section):
    x: Finite = 0.0
    y: Finite = 0.0
    theta: Finite = 0.0
    v: Finite = 0.0
    omega: Finite = 0.0


class VelocityPRef(Section):
    type: Literal["velocity_p"]
    v_des: Finite
    k1: Positive = 1.0
    k2: NonNegative = 1.0


class SplinePath(Section):
    type: Literal["spline"]
    points: Annotated[list[Point], Field(min_length=2)]


class StanleyRef(Section):
    type: Literal["stanley"]
    path: SplinePath
    v_des: Finite
    k: Positive = 1.0
    k_soft: Positive = 0.5
    k1: Positive = 1.0


class FilterSpec(Section):
    type: Literal["c3bf", "ellipse", "hocbf", "none"] = "c3bf"
    gamma: Positive = 1.0
    hocbf_kappa: Positive = 1.0  # 1/s, the linear class-K gain inside h2 = h1' + kappa h1
    sensing_radius: Positive = 5.0
    margin: NonNegative = 0.05
    infeasible: Literal["slack", "brake"] = "slack"
    speed_gamma: Positive = 5.0


class CircleShape(Section):
    type: Literal["circle"]
    radius: Positive
    height: Positive = 1.0


class EllipseShape(Section):
    type: Literal["ellipse"]
    semi_axes: Annotated[list[Positive], Field(min_length=2, max_length=2)]
    height: Positive = 1.0
    orientation: Finite | None = None


class StaticMotion(Section):
    type: Literal["static"]
    position: Point


class ConstantVelocityMotion(Section):
    type: Literal["constant_velocity"]
    position: Point
    velocity: Point


class WaypointsMotion(Section):
    type: Literal["waypoints"]
    points: Annotated[list[Annotated[list[Finite], Field(min_length=3, max_length=3)]], Field(min_length=2)]

    @model_validator(mode="after")
    def _increasing(self):
        ts = [p[0] for p in self.points]
        if any(b <= a for a, b in zip(ts, ts[1:])):
            raise ValueError("waypoint times [t, x, y] must be strictly increasing")
        return self


class ObstacleSpec(Section):
    name: Annotated[str, Field(min_length=1)]
    shape: Annotated[Union[CircleShape, EllipseShape], Field(discriminator="type")]
    motion: Annotated[Union[StaticMotion, ConstantVelocityMotion, WaypointsMotion], Field(discriminator="type")]


class Expect(Section):
    behavior: Literal["turning", "braking", "reversing", "overtaking", "passing"]
    #: filter ``none`` makes contact in this scene (the obstacle lies on the path)
    collides_unfiltered: bool = True


class Noise(Section):
    position_std: NonNegative = 0.0  # m
    heading_std: NonNegative = 0.0  # rad
    velocity_std: NonNegative = 0.0  # m/s (and rad/s for omega)


class Scenario(Section):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-]+$")]
    description: str = ""
    robot: Literal["diff_drive_4x4", "ackermann_1_10", "point_mass"]
    plant: Literal["kinematic", "mujoco"] = "mujoco"
    duration: Positive
    control_hz: Positive = 100.0
    physics_dt: Positive = 0.002
    initial: Initial = Initial()
    reference: Annotated[Union[VelocityPRef, StanleyRef], Field(discriminator="type")]
    filter: FilterSpec = FilterSpec()
    obstacles: list[ObstacleSpec] = []
    expect: Expect | None = None  # optional: users write scenes to find out what happens
    noise: Noise = Noise()
    seed: Annotated[int, Field(ge=0)] = 0

    # -- domain objects ------------------------------------------------------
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
        """A copy with top-level fields replaced (``plant``, ``filter_type``)."""
        update = dict(changes)
        if "filter_type" in update:
            update["filter"] = self.filter.model_copy(update={"type": update.pop("filter_type")})
        return self.model_copy(update=update)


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


def cross_field_problems(scn: Scenario) -> list[str]:
    """Checks that span fields, as ``path: message`` strings."""
    out = []
    if scn.reference.type == "stanley" and scn.robot != "ackermann_1_10":
        out.append(f"reference.type: 'stanley' steers a car (robot ackermann_1_10), not {scn.robot}; valid here: 'velocity_p'")
    names = [o.name for o in scn.obstacles]
    for i, n in enumerate(names):
        if n in names[:i]:
            out.append(f"obstacles[{i}].name: {n!r} is used twice; obstacle names must be unique")
    if scn.ticks < 1:
        out.append("duration: duration * control_hz must give at least one control tick")
    if scn.robot != "diff_drive_4x4" and scn.initial.omega != 0.0:
        out.append(f"initial.omega: applies to diff_drive_4x4 only, not {scn.robot}")
    return out


def read_yaml_mapping(path: str | Path, what: str = "scenario") -> dict:
    """The YAML mapping in ``path``; ScenarioError for an unreadable file, bad YAML or a non-mapping."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{path}: not valid YAML{where}: {getattr(exc, 'problem', exc)}") from None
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
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
            node = node[part] if isinstance(node, list) and part < len(node) else None
            continue
        if isinstance(node, dict) and part not in node and node.get("type") == part:
            continue  # the tag pydantic adds for a discriminated union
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
    "reference": _tag_choices(VelocityPRef, StanleyRef),
}


def _message(err: dict, path: str) -> str:
    kind, msg = err["type"], err["msg"]
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required field is missing"
    if kind == "finite_number":
        return f"must be a finite number, got {err.get('input')!r}"
    if kind == "union_tag_invalid":
        return f"unknown type {err['ctx']['tag']!r}; valid: {err['ctx']['expected_tags']}"
    if kind == "union_tag_not_found":
        section = path.rsplit(".", 1)[-1]
        return f"needs a 'type'; valid: {UNION_TAGS.get(section, '(see the README)')}"
    if kind == "literal_error":
        return f"{err.get('input')!r} is not valid; valid: {err['ctx']['expected']}"
    if kind == "value_error":
        return msg.removeprefix("Value error, ")
    got = err.get("input")
    if isinstance(got, float) and math.isnan(got):
        return "must be a number, got NaN"
    return f"{msg[0].lower()}{msg[1:]} (got {got!r})" if not isinstance(got, (dict, list)) else msg
