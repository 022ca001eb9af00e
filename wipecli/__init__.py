"""wipecli: plan robotic wiping chores from a symbolic goal to a validated trajectory.

The library API (``wipecli.load_task``, ``wipecli.plan``, ``wipecli.simulate``,
``wipecli.validate_file``) is imported lazily,
so ``import wipecli`` and ``wipe --help`` stay instant.
"""

from typing import Any

__version__ = "0.1.0"

_API = {
    "load_task": "wipecli.task",
    "plan": "wipecli.planning",
    "PlanResult": "wipecli.planning",
    "simulate": "wipecli.planning.replay",
    "validate_file": "wipecli.planning.replay",
}


def __getattr__(name: str) -> Any:
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'wipecli' has no attribute {name!r}")


__all__ = ["PlanResult", "__version__", "load_task", "plan", "simulate", "validate_file"]
