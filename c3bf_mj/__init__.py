"""c3bf_mj: Collision Cone Control Barrier Functions on MuJoCo ground robots.

The public Python API (docs/api.md), imported on first use so that ``import c3bf_mj`` stays light:
``run_scenario``, ``load_scenario``, ``register_robot``, ``load_robot``, ``register_vehicle``,
``Vehicle``, ``Barrier``, ``Rows``,
``ObstacleStates``, ``Status``, ``C3BFError``, ``ContractError``.
"""

__version__ = "0.1.0"

_API = {
    "run_scenario": "c3bf_mj.api",
    "as_scenario": "c3bf_mj.api",
    "load_scenario": "c3bf_mj.scenario",
    "Scenario": "c3bf_mj.scenario",
    "register_robot": "c3bf_mj.robots",
    "load_robot": "c3bf_mj.robots",
    "register_vehicle": "c3bf_mj.vehicles",
    "Vehicle": "c3bf_mj.vehicles",
    "Barrier": "c3bf_mj.barriers",
    "Rows": "c3bf_mj.barriers",
    "ObstacleStates": "c3bf_mj.barriers",
    "Status": "c3bf_mj.status",
    "C3BFError": "c3bf_mj.errors",
    "ContractError": "c3bf_mj.errors",
}
__all__ = sorted(_API)


def __getattr__(name: str):
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'c3bf_mj' has no attribute {name!r}")
