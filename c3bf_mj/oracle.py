"""The avoidability oracle: could the robot still have avoided the contact it made?

For a run with contact, ``judge_contact`` finds the first contact (the first
instant whose physics steps saw a robot-obstacle penetration) and asks, from
the robot's true states before it, whether an open-loop backup manoeuvre on the
control model would have stayed clear of every obstacle along its known
trajectory until the end of the run: braking at the input bound, braking
while turning at the bound to either side, or turning at the bound to either
side without braking (``manoeuvres.NAMES``). Only states at which the contacted
obstacle was already sensed count (the filter cannot react to what it has not
seen). ``avoidable`` is True if any such state and manoeuvre keeps the
footprint's clearance (the real footprint against the real shapes) above
``clear`` for the whole horizon: the filter's margin, and at least ``CLEAR``.
The margin is the clearance the scenario asks the filter to keep against model
error, so a contact counts against the filter when the control model could
have kept that much; one that only a manoeuvre grazing the obstacle by less
would have avoided is called unavoidable.

On the MuJoCo plant the model's answer is checked in the physics (``confirm``,
``plant_replay.PhysicsReplay``): the contact is avoidable only if a state and
manoeuvre that keep the margin on the model also make no contact when the
manoeuvre is driven on the plant from that instant. ``on_model`` keeps the
model's answer alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.manoeuvres import NAMES, stays_clear
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.plants import KinematicPlant
from c3bf_mj.robots import RobotSpec
from c3bf_mj.trace import Trace

#: m: the least clearance a manoeuvre must keep to count as avoiding the contact (the
#: resolution of the verdict, for scenes with a smaller margin)
CLEAR = 0.01
MAX_CANDIDATES = 8  # states tried, evenly spread from first sensing to first contact


@dataclass(frozen=True)
class FirstContact:
    """t (s) of the first instant with contact, the obstacle's name, the robot's
    signed forward speed (m/s) and the closing speed (m/s, > 0 when closing) just before."""

    t: float
    obstacle: str
    robot_speed: float
    closing_speed: float

    def as_dict(self) -> dict:
        return {"t": round(self.t, 6), "obstacle": self.obstacle,
                "robot_speed": round(self.robot_speed, 6), "closing_speed": round(self.closing_speed, 6)}


@dataclass(frozen=True)
class ContactVerdict:
    first: FirstContact
    avoidable: bool
    #: (instant, manoeuvre) that avoids it, or None
    witness: tuple[int, str] | None
    #: some state and manoeuvre keeps the margin on the control model (= avoidable without ``confirm``)
    on_model: bool = False

    @property
    def manoeuvre(self) -> str | None:
        """'brake', 'brake_left' or 'brake_right': the manoeuvre that would have avoided it (None if none)."""
        return None if self.witness is None else self.witness[1]


def judge_contact(spec: RobotSpec, model: ControlModel, tr: Trace, field: ObstacleField, control_hz: float,
                  margin: float = 0.0, confirm: Callable[[int, str], bool] | None = None) -> ContactVerdict | None:
    """The verdict on the run's first contact, or None for a run without contact; ``margin`` (m)
    is the filter's margin; ``confirm(i, name)``, if given, must also hold for a witness (it is
    asked with instants that do not decrease)."""
    hit = tr.first_contact()
    if hit is None:
        return None
    ic, j = hit
    before = max(ic - 1, 0)
    dt = 1.0 / control_hz
    closing = float((tr.clearance[before, j] - tr.clearance[ic, j]) / dt) if ic > 0 else 0.0
    first = FirstContact(float(tr.t[ic]), field.obstacles[j].name, float(model.speed(tr.x[before])), closing)
    seen = np.flatnonzero(tr.sensed[:ic, j]) if ic > 0 else np.zeros(0, dtype=int)
    if seen.size == 0:
        return ContactVerdict(first, False, None)
    picks = np.unique(np.linspace(seen[0], ic - 1, min(MAX_CANDIDATES, ic - seen[0])).round().astype(int))
    exact = KinematicPlant(model, tr.x[0], spec, field).clearance
    t_end = float(tr.t[-1])
    on_model = False
    for i in picks:
        for name in NAMES:
            if stays_clear(spec, model, field, name, tr.x[i], float(tr.t[i]), t_end, dt, max(margin, CLEAR), exact):
                on_model = True
                if confirm is None or confirm(int(i), name):
                    return ContactVerdict(first, True, (int(i), name), True)
    return ContactVerdict(first, False, None, on_model)
