"""Stage 9, validation: a planner-independent verdict on a trajectory (DESIGN §3).

``validate(traj, robot, collides, surfaces) -> ValidationReport``; the report's
``to_json()`` is the ``validation`` part of ``report.json`` (DESIGN §2.5).
"""

from wipecli.validation.dense import CollisionCheck, subdivisions
from wipecli.validation.report import (
    LIMIT_KINDS,
    MAX_LISTED_VIOLATIONS,
    VIOLATION_KINDS,
    ValidationReport,
    Violation,
)
from wipecli.validation.validate import Tolerances, check_robot, validate

__all__ = [
    "LIMIT_KINDS",
    "MAX_LISTED_VIOLATIONS",
    "VIOLATION_KINDS",
    "CollisionCheck",
    "Tolerances",
    "ValidationReport",
    "Violation",
    "check_robot",
    "subdivisions",
    "validate",
]
