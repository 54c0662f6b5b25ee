"""Open-loop backup manoeuvres on the control model, and whether they stay clear.

The manoeuvres are braking at the input bound, and braking while turning at the
bound to the left or to the right (``ControlModel.brake_input`` / ``turn_input``),
with the robot's speed limits applied to the state. ``stays_clear`` rolls one
out from (x, t) with RK4 at the control period and checks the clearance of the
real footprint against the real obstacle shapes (``KinematicPlant.clearance``)
at every step. Used by the avoidability oracle (against the obstacles' known
trajectories) and by the filter's evasion (against their estimates extrapolated
at constant velocity).
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.dynamics import ControlModel

NAMES = ("brake", "brake_left", "brake_right")
REST = 1e-3  # m/s (and rad/s): at rest


def manoeuvre_input(model: ControlModel, name: str, x: np.ndarray, dt: float) -> np.ndarray:
    """The input (m,) of manoeuvre ``name`` at state x."""
    if name == "brake":
        return model.brake_input(x, dt)
    return model.turn_input(x, dt, +1.0 if name == "brake_left" else -1.0)


def stays_clear(clearance, model: ControlModel, limits: dict, name: str, x: np.ndarray, t: float,
                t_end: float, dt: float, still_after: float, clear: float = 0.0) -> bool:
    """Whether manoeuvre ``name`` from state x (n,) at t (s) keeps ``clearance(x, t)`` (k,) above
    ``clear`` (m) until t_end (s), or until the robot is at rest and no obstacle moves (after
    ``still_after`` s). ``limits``: state index -> (lo, hi) speed limits."""
    x = np.array(x, dtype=float)
    while t < t_end - 1e-9:
        x = model.step(x, manoeuvre_input(model, name, x, dt), dt)
        for idx, (lo, hi) in limits.items():
            x[idx] = min(max(x[idx], lo), hi)
        t += dt
        d = clearance(x, t)
        if d.size and d.min() <= clear:
            return False
        if t >= still_after and all(abs(x[idx]) < REST for idx in limits):
            return True
    return True
