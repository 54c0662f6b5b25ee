"""The vehicle registry: one ``Vehicle`` per robot kind, keyed by the kind a robot.xml declares
(``<custom><text name="c3bf_vehicle" data="unicycle"/></custom>``).

Adding a kind is one module with a ``Vehicle`` subclass and ``register_vehicle(MyVehicle())``
(README, "Adding a vehicle"); nothing else dispatches on the kind.
"""

from __future__ import annotations

from c3bf_mj.errors import ModelError
from c3bf_mj.vehicles.base import Vehicle
from c3bf_mj.vehicles.bicycle import BicycleVehicle
from c3bf_mj.vehicles.point_mass import PointMassVehicle
from c3bf_mj.vehicles.unicycle import UnicycleVehicle

#: kind -> its vehicle (the shipped kinds, then the registered ones)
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


for _v in (UnicycleVehicle(), BicycleVehicle(), PointMassVehicle()):
    register_vehicle(_v)

__all__ = ["VEHICLES", "Vehicle", "register_vehicle", "vehicle_of"]
