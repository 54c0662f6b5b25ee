"""Robot specifications read from the MJCF models in ``models/<name>/robot.xml``.

Nothing geometric is typed by hand: the footprint is the xy bounding box of the
robot's collision geoms at qpos0 (a disc when the robot is one vertical
cylinder or sphere), the reference point is the site ``reference_point``, and the
filter's limits come from the model's ``c3bf_*`` custom numerics (checked against
the actuators by the model tests). What differs between kinds (the unicycle's
yaw-rate bound, the bicycle's l_f, l_r from its wheel bodies, the root joint) is
read by the robot's vehicle (``c3bf_mj/vehicles/``), the kind ``robot.xml`` declares
in its custom text ``c3bf_vehicle``. The shipped robots are the folders of models/.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.errors import ModelError
from c3bf_mj.geometry import circle_polygon, rectangle
from c3bf_mj.sums import matmul, matvec
from c3bf_mj.vehicles import VEHICLES, Vehicle, vehicle_of
from c3bf_mj.vehicles.mjcf import KIND_TEXT, declared_kind, numeric, object_id

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
#: robot name -> declared vehicle kind (the shipped robots: every models/<name>/robot.xml)
ROBOT_KINDS = {p.parent.name: declared_kind(p) for p in sorted(MODELS_DIR.glob("*/robot.xml"))}
#: the vehicle kinds shipped (``VEHICLES`` also holds those added with ``register_vehicle``)
KINDS = tuple(VEHICLES)
#: robots added with ``register_robot``: name -> (folder, kind)
_REGISTERED: dict[str, tuple[Path, str]] = {}
#: collision bit shared by robot and obstacle geoms, not by the floor
OBSTACLE_BIT = 2


def read_only(a) -> np.ndarray:
    """A float copy of ``a`` that cannot be written to (cached specs are shared by every run)."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Footprint:
    """Rounded convex polygon in the body frame: vertices (P, 2) m (read-only), radius m."""

    vertices: np.ndarray
    radius: float

    def __post_init__(self):
        object.__setattr__(self, "vertices", read_only(self.vertices))

    def polygon(self, n: int = 48) -> np.ndarray:
        """The outline (P, 2) m to draw: the vertices, or an n-gon when the footprint is a disc."""
        if len(self.vertices) == 1:
            return circle_polygon(self.radius, n) + self.vertices[0]
        return self.vertices

    def cover_radius(self, point: np.ndarray) -> float:
        """Radius (m) of the smallest circle about ``point`` (2,) covering the footprint."""
        return float(np.max(np.linalg.norm(self.vertices - point, axis=1)) + self.radius)


@dataclass(frozen=True)
class RobotSpec:
    """What the filter and the kinematic plant need to know about one robot.

    Its arrays are read-only copies: ``load_robot`` caches one spec per robot for the whole
    process, and the control model and the filter alias its bounds.
    """

    name: str
    kind: str
    footprint: Footprint
    reference_offset: np.ndarray  # (2,) m, reference point in the body frame
    u_min: np.ndarray
    u_max: np.ndarray
    speed_range: tuple[float, float]  # m/s (per axis for the point mass)
    yaw_rate_max: float | None = None  # rad/s (unicycle)
    coupled_inputs: bool = False  # the two inputs share one traction budget (``c3bf_coupled_inputs``)
    l_f: float | None = None  # m (bicycle)
    l_r: float | None = None
    delta_max: float | None = None  # rad, virtual bicycle steering angle
    model_path: Path = field(default=Path())
    qpos0: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (nq,) the model's qpos0
    root_qposadr: tuple[int, ...] = ()  # the root joints' qpos addresses (the vehicle's layout)

    def __post_init__(self):
        for name in ("reference_offset", "u_min", "u_max", "qpos0"):
            object.__setattr__(self, name, read_only(getattr(self, name)))

    @property
    def vehicle(self) -> Vehicle:
        """The robot's vehicle: everything that depends on its kind."""
        return vehicle_of(self.kind)

    @property
    def root_qpos_columns(self) -> np.ndarray:
        """qpos indices of the chassis' root (the vehicle's layout: a freejoint's 7 or two slides)."""
        return self.vehicle.root_qpos_columns(self)

    def qpos(self, x: np.ndarray) -> np.ndarray:
        """The model's qpos (nq,) for the body pose in state x; other joints at qpos0."""
        q = self.qpos0.copy()
        self.vehicle.write_pose(q, self, self.vehicle.pose(x))
        return q

    @property
    def robot_radius(self) -> float:
        """Radius (m) about the reference point that covers the whole footprint."""
        return self.footprint.cover_radius(self.reference_offset)

    def control_model(self, heading: float = 0.0) -> ControlModel:
        """The vehicle's control model (``heading`` rad: the point mass's direction of travel)."""
        return self.vehicle.control_model(self, heading)

    def speed_limits(self) -> dict[int, tuple[float, float]]:
        """State index -> (lo, hi) for the speed-limit rows."""
        return self.vehicle.speed_limits(self)


def robot_names() -> tuple[str, ...]:
    """Every robot a scenario may name: the shipped ones, then the registered ones."""
    return (*ROBOT_KINDS, *_REGISTERED)


def register_robot(name: str, folder: str | Path, kind: str | None = None) -> RobotSpec:
    """Make the MJCF robot in ``folder`` (``robot.xml`` + ``scene.xml``, models/ conventions:
    docs/api.md) available to scenarios as ``robot: name``, planned with the vehicle ``kind``
    (a key of ``VEHICLES``; default: the kind robot.xml declares in its custom text
    ``c3bf_vehicle``). Loads and returns its spec, so a model that breaks the conventions is a
    ModelError now. Registering the same name and folder again is a no-op."""
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise ModelError(f"robot name {name!r}: use letters, digits, '_' and '-' only")
    folder = Path(folder).resolve()
    declared = declared_kind(folder / "robot.xml")
    if kind is None:
        kind = declared
    if kind not in VEHICLES:
        got = f"kind {kind!r} is not valid" if kind is not None else \
            f"no kind given and robot.xml declares none (<text name=\"{KIND_TEXT}\" data=\"...\"/> in <custom>)"
        raise ModelError(f"robot {name!r}: {got}; valid: {', '.join(VEHICLES)}")
    if declared is not None and declared != kind:
        raise ModelError(f"robot {name!r}: kind {kind!r} given, but {folder / 'robot.xml'} declares {declared!r}")
    if name in ROBOT_KINDS:
        raise ModelError(f"robot {name!r} is a shipped robot; register yours under another name")
    if name in _REGISTERED and _REGISTERED[name] != (folder, kind):
        raise ModelError(f"robot {name!r} is already registered from {_REGISTERED[name][0]} as {_REGISTERED[name][1]}")
    for f in ("robot.xml", "scene.xml"):
        if not (folder / f).is_file():
            raise ModelError(f"robot {name!r}: {folder} has no {f} (a robot folder holds robot.xml and scene.xml)")
    _REGISTERED[name] = (folder, kind)
    try:
        return load_robot(name)
    except Exception:
        del _REGISTERED[name]
        raise


@functools.lru_cache(maxsize=None)
def load_robot(name: str) -> RobotSpec:
    """The spec of robot ``name``; raises ModelError naming the valid robots."""
    if name in ROBOT_KINDS:
        path, kind = MODELS_DIR / name / "robot.xml", ROBOT_KINDS[name]
    elif name in _REGISTERED:
        path, kind = _REGISTERED[name][0] / "robot.xml", _REGISTERED[name][1]
    else:
        raise ModelError(f"unknown robot {name!r}; valid: {', '.join(robot_names())}")
    import mujoco

    if not path.exists():
        raise ModelError(f"robot {name!r} has no model file at {path}")
    if kind is None:
        raise ModelError(f"robot {name!r}: {path} declares no vehicle kind; add <text name=\"{KIND_TEXT}\" "
                         f"data=\"...\"/> to its <custom> (valid: {', '.join(VEHICLES)})")
    vehicle = vehicle_of(kind)
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # MuJoCo's compiler error, e.g. a bad attribute
        raise ModelError(f"robot {name!r}: {path} does not compile: {exc}") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    chassis = object_id(model, mujoco.mjtObj.mjOBJ_BODY, "chassis", name)
    R, origin = data.xmat[chassis].reshape(3, 3), data.xpos[chassis]

    def to_body(p):
        return matmul(np.asarray(p) - origin, R)

    ref = to_body(data.site_xpos[object_id(model, mujoco.mjtObj.mjOBJ_SITE, "reference_point", name)])[:2]
    footprint = _footprint(model, data, to_body, R)
    input_max = numeric(model, "c3bf_input_max", name, 2)
    speed = numeric(model, "c3bf_speed_range", name, 2)
    u_max, extra = vehicle.read_limits(model, data, to_body, ref, input_max, name)
    return RobotSpec(
        name=name,
        qpos0=model.qpos0.copy(),
        root_qposadr=vehicle.root_qposadr(model, chassis, name),
        kind=kind,
        footprint=footprint,
        reference_offset=ref,
        u_min=-np.asarray(u_max, dtype=float),
        u_max=np.asarray(u_max, dtype=float),
        speed_range=(float(speed[0]), float(speed[1])),
        model_path=path,
        **extra,
    )


def _footprint(model, data, to_body, R) -> Footprint:
    """Bounding box of the collision geoms in the body frame, or a disc for a lone puck."""
    import mujoco

    geoms = [g for g in range(model.ngeom) if model.geom_contype[g] & OBSTACLE_BIT and model.geom_bodyid[g] != 0]
    if not geoms:
        raise ModelError("robot model has no collision geom with the obstacle bit")
    if len(geoms) == 1:
        g = geoms[0]
        axis = matmul(matvec(data.geom_xmat[g].reshape(3, 3), (0.0, 0.0, 1.0)), R)
        vertical = abs(abs(axis[2]) - 1.0) < 1e-9
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE or (
            model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER and vertical
        ):
            centre = to_body(data.geom_xpos[g])[:2]
            return Footprint(centre[None, :], float(model.geom_size[g][0]))
    corners = []
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    for g in geoms:
        centre, half = model.geom_aabb[g][:3], model.geom_aabb[g][3:]
        local = centre + signs * half
        world = data.geom_xpos[g] + matmul(local, data.geom_xmat[g].reshape(3, 3).T)
        corners.append(to_body(world))
    pts = np.vstack(corners)
    lo, hi = pts[:, :2].min(0), pts[:, :2].max(0)
    return Footprint(rectangle(lo[0], hi[0], lo[1], hi[1]), 0.0)
