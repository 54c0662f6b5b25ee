"""Finite differences for the barrier tests (one copy): central differences of a barrier's h
in x and in t, the closed-loop dh/dt along x' = f + g u with the obstacles moving, and the
control models the tests differentiate.

Obstacles move along ``c(t) = c0 + c' t + c'' t^2 / 2`` (``advance``), the motion the barriers'
``dh/dt`` assumes (yaw and shape held).
"""

from __future__ import annotations

import numpy as np

from c3bf_mj.barriers import ObstacleStates
from c3bf_mj.dynamics import Bicycle, ControlModel, PointMass, Unicycle

STEP = 1e-6  #: central-difference step in x (state units) and t (s)
RTOL = ATOL = 1e-5
#: the test models by name: unicycle (l = 0.15 m), bicycle (l_f = l_r = 0.13 m), point mass
_BUILD = {
    "unicycle": lambda: Unicycle(l=0.15, u_min=[-2.0, -3.0], u_max=[2.0, 3.0]),
    "bicycle": lambda: Bicycle(l_f=0.13, l_r=0.13, u_min=[-2.0, -0.5], u_max=[2.0, 0.5]),
    "point_mass": lambda: PointMass(u_min=[-2.0, -2.0], u_max=[2.0, 2.0]),
}
MODELS = tuple(_BUILD)


def make_model(name: str) -> ControlModel:
    """A new test model ``name`` (one of ``MODELS``)."""
    if name not in _BUILD:
        raise AssertionError(f"no test model {name!r}; valid: {MODELS}")
    return _BUILD[name]()


def advance(obs: ObstacleStates, dt: float) -> ObstacleStates:
    """The obstacles dt seconds later along c(t) = c0 + cd t + cdd t^2 / 2 (shape and yaw held)."""
    return ObstacleStates(obs.c + obs.cd * dt + 0.5 * obs.cdd * dt * dt, obs.cd + obs.cdd * dt, obs.cdd,
                          obs.radius, obs.axes, obs.yaw)


def jacobian(fun, x: np.ndarray, step: float = STEP) -> np.ndarray:
    """Central differences of ``fun`` (x (n,) -> (k,) or scalar) at x: (k, n) (or (n,))."""
    cols = [(np.asarray(fun(x + step * e)) - np.asarray(fun(x - step * e))) / (2 * step) for e in np.eye(x.size)]
    return np.stack(cols, axis=-1)


def derivative(fun, step: float = STEP) -> np.ndarray:
    """Central difference at 0 of ``fun`` of a time offset (s)."""
    return (np.asarray(fun(step)) - np.asarray(fun(-step))) / (2 * step)


def barrier_value(barrier, model, x, t, obs) -> np.ndarray:
    """h (k,) of ``barrier.value_and_gradient``."""
    return barrier.value_and_gradient(model, x, t, obs)[0]


def barrier_gradients(barrier, model, x, t, obs, step: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """Finite-difference dh/dx (k, n) at fixed t, and dh/dt (k,) with the obstacles moved along their motion."""
    dh_dx = jacobian(lambda z: barrier_value(barrier, model, z, t, obs), x, step)
    dh_dt = derivative(lambda d: barrier_value(barrier, model, x, t + d, advance(obs, d)), step)
    return dh_dx, dh_dt


def closed_loop_hdot(h_of, model, x, u, t, obs, step: float = STEP) -> np.ndarray:
    """dh/dt (k,) along x' = f(x) + g(x) u with the obstacles moving; ``h_of(x, t, obs)`` -> (k,)
    (obs None for a barrier of the state alone)."""
    xd = model.xdot(x, u)
    return derivative(lambda d: h_of(x + d * xd, t + d, None if obs is None else advance(obs, d)), step)


def close(a, b, rtol: float = RTOL, atol: float = ATOL) -> tuple[bool, float]:
    """Elementwise |a - b| <= atol + rtol |b|; returns (ok, worst error relative to 1 + |b|)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    err = np.abs(a - b)
    ok = bool(np.all(err <= atol + rtol * np.abs(b)))
    return ok, float(np.max(err / (1.0 + np.abs(b)))) if err.size else 0.0


def random_obstacles(model, x, keep_out: np.ndarray | callable, rng, motion: str) -> ObstacleStates:
    """1-3 obstacles (radii 0.1-0.5 m) whose circles of radius ``keep_out(radius)`` (k,) m keep
    the model's reference point at x more than 5 cm outside them; ``motion``: static | moving |
    accelerating."""
    k = int(rng.integers(1, 4))
    p_ref, _ = model.reference_point(x)
    radius = rng.uniform(0.1, 0.5, k)
    R = keep_out(radius)
    c = np.empty((k, 2))
    for i in range(k):
        while True:
            ci = p_ref + rng.uniform(-4.0, 4.0, 2)
            if np.linalg.norm(ci - p_ref) > R[i] + 0.05:
                c[i] = ci
                break
    cd = np.zeros((k, 2)) if motion == "static" else rng.uniform(-1.5, 1.5, (k, 2))
    cdd = rng.uniform(-1.0, 1.0, (k, 2)) if motion == "accelerating" else np.zeros((k, 2))
    return ObstacleStates(c, cd, cdd, radius)
