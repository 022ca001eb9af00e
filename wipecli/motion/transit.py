"""Moves between contact branches: retract, collision-free transit, approach (DESIGN §1)."""

from __future__ import annotations

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.kinematics import max_joint_distance
from wipecli.motion.path_following import tcp_target
from wipecli.motion.rrt_connect import rrt_connect
from wipecli.scene.surface import Surface
from wipecli.toolpath.ideal import CONTACT_STEP_M, RETRACT_M

NORMAL_STEP_RAD = 0.35
"""Largest joint step between points of an approach or retract [rad]. Off the surface
Algorithm 1's 0.1 rad does not apply; the straight move between the points is
collision-checked as validation checks it."""


def normal_line(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q_from: np.ndarray,
    xy: np.ndarray,
    yaw: float,
    heights: np.ndarray,
) -> list[np.ndarray] | None:
    """Configurations moving the TCP along the surface normal over ``xy`` through ``heights``."""
    path: list[np.ndarray] = []
    q = q_from
    for height in heights:
        result = ctx.ik(tcp_target(surface, xy, yaw, float(height)), q)
        jump = max_joint_distance(q, result.q)
        if not result.success or jump > NORMAL_STEP_RAD or not ctx.free(result.q, allowed):
            return None
        if not ctx.segment_free(q, result.q, allowed):
            return None
        q = np.array(result.q)
        path.append(q)
    return path


def retract_heights() -> np.ndarray:
    """Heights [m] of a retract, 1 cm apart up to :data:`RETRACT_M`."""
    n = int(round(RETRACT_M / CONTACT_STEP_M))
    return np.arange(1, n + 1) * (RETRACT_M / n)


def transit(ctx: MotionContext, q_from: np.ndarray, q_to: np.ndarray) -> list[np.ndarray] | None:
    """A collision-free joint-space path from ``q_from`` to ``q_to`` (``q_from`` excluded).

    The straight move when it is free, else a joint-space RRT-Connect over the
    joints IK may move; every straight piece is checked as validation checks it.
    """
    if ctx.segment_free(q_from, q_to):
        return [np.array(q_to)]
    ctx.stats.rrt_transits += 1

    def free(a: np.ndarray, b: np.ndarray) -> bool:
        return ctx.free(b) and ctx.segment_free(a, b)

    path = rrt_connect(ctx.robot, q_from, q_to, ctx.movable, free, ctx.rng)
    return None if path is None else [np.array(q) for q in path[1:]]
