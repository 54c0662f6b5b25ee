"""The vehicle registry: kind -> its ``Vehicle`` (each kind module registers its own)."""

from __future__ import annotations

from c3bf_mj.errors import ModelError
from c3bf_mj.vehicles.base import Vehicle

#: kind -> its vehicle (the modules of c3bf_mj/vehicles/, then those added with register_vehicle)
VEHICLES: dict[str, Vehicle] = {}


def register_vehicle(vehicle: Vehicle) -> Vehicle:
    """Make ``vehicle`` the one for ``vehicle.kind`` (robot.xml files declaring that kind use it).
    Registering another instance of the same class again is a no-op; a different class for a
    kind already taken is a ModelError."""
    if not isinstance(vehicle, Vehicle):
        raise ModelError(f"register_vehicle: expected a c3bf_mj.vehicles.Vehicle instance, got {type(vehicle).__name__}")
    kind = getattr(vehicle, "kind", None)
    if not isinstance(kind, str) or not kind.replace("_", "").isalnum():
        raise ModelError(f"register_vehicle: {type(vehicle).__name__}.kind must be a name of letters, digits and '_', got {kind!r}")
    old = VEHICLES.get(kind)
    if old is not None and type(old) is not type(vehicle):
        raise ModelError(f"vehicle kind {kind!r} is already registered as {type(old).__name__}")
    VEHICLES.setdefault(kind, vehicle)
    return VEHICLES[kind]


def vehicle_of(kind: str) -> Vehicle:
    """The vehicle of ``kind``; ModelError naming the valid kinds."""
    try:
        return VEHICLES[kind]
    except KeyError:
        raise ModelError(f"vehicle kind {kind!r} is not valid; valid: {', '.join(VEHICLES)}") from None
