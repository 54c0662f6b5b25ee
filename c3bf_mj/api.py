"""The public Python API: run a scenario with your own reference controller, barrier or robot.

    import c3bf_mj
    result = c3bf_mj.run_scenario("scenarios/unicycle_turning.yaml", reference=my_policy)
    print(result.summary["outcome"], result.summary["min_clearance"])

- ``reference``: any callable ``u_ref = reference(x_hat, t)``: x_hat (n,) the robot's state
  estimate (read-only; the layout is the control model's ``state_names``), t (s); returns
  u_ref (m,) in the model's ``input_names``. It replaces ``reference:`` of the scenario (whose
  fields then only set the route the run is judged along). The CBF-QP filters it as usual.
- ``barrier``: a :class:`~c3bf_mj.barriers.Barrier` that replaces the obstacle rows of
  ``filter.type`` (speed-limit rows, the braking backup of ``c3bf`` and the QP stay).
- your own robot: :func:`~c3bf_mj.robots.register_robot` a folder that follows the models/
  conventions, then name it in the scenario (``robot: my_robot``).

Outputs of ``reference`` and ``barrier`` are checked on every call; a wrong type, shape or a
non-finite value is a :class:`~c3bf_mj.errors.ContractError` naming what is wrong. docs/api.md
is the guide.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Union

import numpy as np
from numpy.typing import ArrayLike

from c3bf_mj.barriers import Barrier, ObstacleStates, Rows
from c3bf_mj.dynamics import ControlModel
from c3bf_mj.errors import ContractError
from c3bf_mj.robots import load_robot
from c3bf_mj.runner import RunResult, TraceSink, run
from c3bf_mj.scenario import Scenario, load_scenario, parse_scenario

#: ``u_ref = reference(x_hat, t)``: x_hat (n,) state estimate, t (s) -> u_ref (m,)
Reference = Callable[[np.ndarray, float], ArrayLike]
ScenarioLike = Union[Scenario, str, os.PathLike, Mapping]


def as_scenario(scenario: ScenarioLike) -> Scenario:
    """A Scenario from a Scenario, a YAML file path, or a mapping of fields (validated like a file)."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(Path(scenario))
    if isinstance(scenario, Mapping):
        return parse_scenario(dict(scenario), "<scenario>")
    raise ContractError(f"scenario: expected a Scenario, a path to a YAML file or a mapping of fields, "
                        f"got {type(scenario).__name__}")


def run_scenario(
    scenario: ScenarioLike,
    *,
    reference: Reference | None = None,
    barrier: Barrier | None = None,
    plant: str | None = None,
    filter_type: str | None = None,
    sink: TraceSink | None = None,
) -> RunResult:
    """Simulate ``scenario`` (see :func:`as_scenario`) and return its trace and summary.

    ``plant`` (kinematic | mujoco) and ``filter_type`` (c3bf | ellipse | hocbf | none) override
    the scenario's, as on the command line; ``sink`` receives the trace while it runs (e.g.
    ``c3bf_mj.recording.RecordingSink(path)``). Raises C3BFError for a bad scenario and
    ContractError when ``reference`` or ``barrier`` breaks its contract. Any other exception
    inside the loop (and Ctrl-C) ends the run early, as ``runner.run`` does: ``result.error``
    holds it and ``summary["complete"]`` is False.
    """
    scn = as_scenario(scenario)
    overrides = {k: v for k, v in (("plant", plant), ("filter_type", filter_type)) if v is not None}
    if overrides:
        scn = scn.with_overrides(**overrides)
    model = load_robot(scn.robot).control_model(heading=scn.initial.theta)
    ref = None if reference is None else CheckedReference(reference, model)
    bar = None
    if barrier is not None:
        if scn.filter.type == "none":
            raise ContractError("barrier: filter.type is 'none', so no barrier is enforced; "
                                "use c3bf, ellipse or hocbf (the barrier replaces its obstacle rows)")
        bar = CheckedBarrier(barrier, model)
    result = run(scn, sink, reference=ref, barrier=bar)
    if isinstance(result.error, ContractError):
        raise ContractError(str(result.error)) from None
    return result


def _describe(names: tuple[str, ...]) -> str:
    return f"({', '.join(names)})"


def _name(obj) -> str:
    return getattr(obj, "__name__", None) or type(obj).__name__


class CheckedReference:
    """Calls ``fn(x_hat, t)`` with a read-only x_hat and checks u_ref: m finite floats."""

    def __init__(self, fn: Reference, model: ControlModel):
        if not callable(fn):
            raise ContractError(f"reference: expected a callable u_ref = f(x_hat, t), got {type(fn).__name__}")
        self.fn, self.m, self.inputs = fn, model.m, model.input_names
        self.label = f"reference {_name(fn)}"

    def __call__(self, x_hat: np.ndarray, t: float) -> np.ndarray:
        view = x_hat.view()
        view.setflags(write=False)
        out = self.fn(view, t)
        try:
            u = np.asarray(out)
        except (TypeError, ValueError):  # ragged sequences
            u = np.asarray(None)
        if u.dtype.kind not in "biuf":
            raise ContractError(f"{self.label} returned {type(out).__name__} at t={t:.3f} s; expected "
                                f"{self.m} numbers {_describe(self.inputs)}")
        u = u.astype(float)
        if u.shape != (self.m,):
            raise ContractError(f"{self.label} returned shape {u.shape} at t={t:.3f} s; expected ({self.m},) "
                                f"= {_describe(self.inputs)}")
        if not np.all(np.isfinite(u)):
            raise ContractError(f"{self.label} returned a non-finite u_ref {u.tolist()} at t={t:.3f} s "
                                f"{_describe(self.inputs)}")
        return u


class CheckedBarrier(Barrier):
    """Delegates to ``inner`` and checks what it returns: shapes (k,), (k, n), (k,), (k,) bool and
    finite values from ``value_and_gradient``; k rows of m inputs from ``rows_from``."""

    def __init__(self, inner: Barrier, model: ControlModel):
        if not isinstance(inner, Barrier):
            raise ContractError(f"barrier: expected a c3bf_mj.barriers.Barrier (implement value_and_gradient), "
                                f"got {type(inner).__name__}")
        gamma = getattr(inner, "gamma", None)
        if not isinstance(gamma, (int, float)) or not np.isfinite(gamma) or gamma <= 0:
            raise ContractError(f"barrier {type(inner).__name__}: needs a class-K gain gamma (1/s), a finite "
                                f"number > 0; got {gamma!r}")
        self.inner, self.gamma, self.level = inner, float(gamma), int(getattr(inner, "level", 0))
        self.n, self.m, self.states = model.n, model.m, model.state_names
        self.label = f"barrier {type(inner).__name__}"

    def value_and_gradient(self, model, x, t, obstacles: ObstacleStates):
        view = x.view()
        view.setflags(write=False)
        out = self.inner.value_and_gradient(model, view, t, obstacles)
        what = f"{self.label}.value_and_gradient at t={t:.3f} s"
        if not isinstance(out, tuple) or len(out) != 4:
            raise ContractError(f"{what} returned {type(out).__name__}; expected a tuple (h, dh_dx, dh_dt, inside)")
        k = obstacles.count
        shapes = {"h": (k,), "dh_dx": (k, self.n), "dh_dt": (k,), "inside": (k,)}
        arrays = []
        for (name, shape), value in zip(shapes.items(), out):
            a = np.asarray(value, dtype=bool if name == "inside" else float)
            if a.shape != shape:
                extra = f" (k={k} obstacles, n={self.n} states {_describe(self.states)})"
                raise ContractError(f"{what}: {name} has shape {a.shape}; expected {shape}{extra}")
            if name != "inside" and not np.all(np.isfinite(a)):
                raise ContractError(f"{what}: {name} is not finite: {a.tolist()}")
            arrays.append(a)
        return tuple(arrays)

    def cone_radius(self, obstacles: ObstacleStates):
        return self.inner.cone_radius(obstacles)

    def rows_from(self, model, x, obstacles, h, dh_dx, dh_dt, inside) -> Rows:
        rows = self.inner.rows_from(model, x, obstacles, h, dh_dx, dh_dt, inside)
        what = f"{self.label}.rows_from"
        if not isinstance(rows, Rows):
            raise ContractError(f"{what} returned {type(rows).__name__}; expected c3bf_mj.barriers.Rows")
        k = obstacles.count
        if rows.count != k or rows.lg.shape != (k, self.m):
            raise ContractError(f"{what}: {rows.count} rows with lg of shape {rows.lg.shape}; expected one row per "
                                f"obstacle: lg ({k}, {self.m})")
        if not (np.all(np.isfinite(rows.lg)) and np.all(np.isfinite(rows.offset))):
            raise ContractError(f"{what}: a row is not finite (lg {rows.lg.tolist()}, offset {rows.offset.tolist()})")
        return rows
