"""The avoidability oracle's check in the physics: a backup manoeuvre replayed on the MuJoCo plant.

The oracle (``oracle.py``) asks the control model whether a backup manoeuvre from a state
before the first contact would have kept the filter's margin. On the MuJoCo plant that
is not the last word: the skid-steer UGV slides sideways in a hard swerve, which the
unicycle does not, so a swerve the model clears by 7 cm can touch in the physics (the
head-on scan at 1.5 m/s, 1.0 m, offset 0.35 m). ``PhysicsReplay`` rebuilds the run's
plant, feeds it the recorded inputs (``Trace.u`` through the run's actuation delay, the
drives tracking ``Trace.x_hat``: MuJoCo is deterministic, so the same physics states,
bit for bit) up to a candidate instant, and from there drives the manoeuvre through the
same drives, its input computed from the plant's true state each tick, until the run's
end. The manoeuvre avoids the contact in the physics if no physics step of that rest
of the run penetrates an obstacle (a physics failure under it does not confirm it).
"""

from __future__ import annotations

import copy

import numpy as np

from c3bf_mj.dynamics import ControlModel
from c3bf_mj.errors import C3BFError
from c3bf_mj.manoeuvres import REST, manoeuvre_input
from c3bf_mj.obstacles import ObstacleField
from c3bf_mj.perception import DelayLine
from c3bf_mj.robots import RobotSpec
from c3bf_mj.trace import Trace


class PhysicsReplay:
    """The run's plant replayed from its trace; ``avoids(i, name)`` for instants i that do not decrease."""

    def __init__(self, scn, spec: RobotSpec, model: ControlModel, tr: Trace, field: ObstacleField):
        from c3bf_mj.runner import make_plant  # the runner imports the summary, which imports this

        self.spec, self.model, self.tr, self.field = spec, model, tr, field
        self.plant = make_plant(scn, spec, model, spec.vehicle.initial_state(scn.initial), field)
        self.delay = DelayLine(scn.delay_ticks(scn.actuation.delay), np.zeros(model.m))
        self.dt = 1.0 / scn.control_hz
        self.i = 0  # the plant is at instant i, before its measure

    def advance(self, i: int) -> None:
        """Replay the recorded ticks up to instant i (>= the current one)."""
        if i < self.i:
            raise ValueError(f"the replay is at instant {self.i}, cannot go back to {i}")
        plant, tr, dt = self.plant, self.tr, self.dt
        for j in range(self.i, i):
            plant.measure(j * dt)
            plant.apply(self.delay.push(tr.u[j]), j * dt, dt, tr.x_hat[j])
        self.i = i

    def avoids(self, i: int, name: str) -> bool:
        """Whether manoeuvre ``name`` started at instant i keeps every physics step of the rest of
        the run free of robot-obstacle penetration; the replay stays at instant i."""
        self.advance(i)
        plant, dt, model = self.plant, self.dt, self.model
        snap, delay = plant.snapshot(), copy.deepcopy(self.delay)
        limits, still_after, ticks = self.spec.speed_limits(), self.field.moving_until(), self.tr.u.shape[0]
        try:
            for j in range(i, ticks + 1):
                meas = plant.measure(j * dt)
                if j > i and (meas.contact_steps or (meas.clearance.size and meas.clearance.min() < 0.0)):
                    return False
                x = plant.state()
                if not np.all(np.isfinite(x)):
                    return False
                if j == ticks or (j * dt >= still_after and all(abs(x[k]) < REST for k in limits)):
                    return True
                plant.apply(self.delay.push(manoeuvre_input(model, name, x, dt)), j * dt, dt, x)
            return True
        except (ArithmeticError, C3BFError):  # the physics failed under the manoeuvre: not confirmed
            return False
        finally:
            plant.restore(snap)
            self.delay = delay
