"""Reading the ``models/`` conventions out of a compiled MJCF: named objects, ``c3bf_*``
custom numerics and the declared vehicle kind (``<text name="c3bf_vehicle" data="..."/>``)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from c3bf_mj.errors import ModelError

#: the custom text naming the vehicle kind a robot.xml is planned with (a key of VEHICLES)
KIND_TEXT = "c3bf_vehicle"


def object_id(model, objtype, obj_name: str, robot: str) -> int:
    """The id of the named object; ModelError naming the robot and the object when absent."""
    import mujoco

    i = mujoco.mj_name2id(model, objtype, obj_name)
    if i < 0:
        raise ModelError(f"robot {robot!r}: model has no {objtype.name[6:].lower()} named {obj_name!r}")
    return i


def numeric(model, key: str, robot: str, size: int, default=None) -> np.ndarray:
    """The custom numeric ``key`` (size,); ``default`` when the model has none (else ModelError)."""
    for i in range(model.nnumeric):
        if model.numeric(i).name == key:
            data = np.asarray(model.numeric(i).data, dtype=float)
            if data.size != size:
                raise ModelError(f"robot {robot!r}: custom numeric {key!r} needs {size} values, has {data.size}")
            return data
    if default is not None:
        return np.asarray(default, dtype=float)
    raise ModelError(f"robot {robot!r}: model lacks the custom numeric {key!r}")


def declared_kind(path: Path) -> str | None:
    """The vehicle kind ``robot.xml`` at ``path`` declares in its custom text ``c3bf_vehicle``,
    or None (read from the XML without compiling it: the shipped robots are listed at import)."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return None
    for text in root.iter("text"):
        if text.get("name") == KIND_TEXT:
            return (text.get("data") or "").strip() or None
    return None
