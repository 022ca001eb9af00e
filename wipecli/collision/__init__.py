"""Collision model of the robot, its tool and the scene (DESIGN §1 stages 7 and 9).

``build_collision_model(robot, scene, ToolShape.from_task(task, name))`` gives a
:class:`CollisionModel` with ``in_collision(q, allowed=...)`` (fast path),
``check(q, allowed=...) -> list[Contact]`` and ``clearance(q)``. Self-collision pairs
are filtered by adjacency and an SRDF, or by sampling once per robot and caching the
result (:func:`self_collision_filter`). pinocchio and coal are imported lazily.
"""

from wipecli.collision.geometry import CollisionGeometry, ToolShape, build_geometry
from wipecli.collision.model import CollisionModel, Contact, build_collision_model
from wipecli.collision.self_filter import (
    SelfCollisionFilter,
    sample_configurations,
    self_collision_filter,
)

__all__ = [
    "CollisionGeometry",
    "CollisionModel",
    "Contact",
    "SelfCollisionFilter",
    "ToolShape",
    "build_collision_model",
    "build_geometry",
    "sample_configurations",
    "self_collision_filter",
]
