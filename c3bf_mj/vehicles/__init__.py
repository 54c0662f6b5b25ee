"""The vehicle registry: one ``Vehicle`` per robot kind, keyed by the kind a robot.xml declares
(``<custom><text name="c3bf_vehicle" data="unicycle"/></custom>``).

Every module of this package but ``base``, ``mjcf`` and ``registry`` is a kind: it defines a
``Vehicle`` subclass and registers it (``register_vehicle(MyVehicle())``). Adding a kind is one
such module (README, "Adding a vehicle"); nothing else dispatches on the kind.
"""

from __future__ import annotations

import importlib
import pkgutil

from c3bf_mj.vehicles.base import Vehicle
from c3bf_mj.vehicles.registry import VEHICLES, register_vehicle, vehicle_of

#: the modules of this package that are not a kind
_NOT_KINDS = ("base", "mjcf", "registry")

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module not in _NOT_KINDS:
        importlib.import_module(f"{__name__}.{_module}")

__all__ = ["VEHICLES", "Vehicle", "register_vehicle", "vehicle_of"]
