"""The yaw an action starts from: the one the arm holds most comfortably (Sec. 5.1).

The default tool yaw on an edge puts TCP +y or −y along the motion, whichever is
closer to the current yaw (DESIGN §3). The footprint is the same either way, but
the arm is not: turned by π, a wrist roll near one end of its range lands near
the middle. So the current yaw an action starts from decides, for the whole
action, which of the two the arm is asked to hold. :func:`reference_yaw` picks
it where the IK solutions over the action's nodes stay farthest from the joint
limits, so Algorithm 1 rarely has to leave the default yaw.
"""

from __future__ import annotations

import math

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.kinematics import active_joints
from wipecli.motion.path_following import nearest_turn, tcp_target
from wipecli.scene.surface import Surface

CANDIDATES = 24
"""Yaws tried, evenly over the full circle."""
SAMPLE_NODES = 5
"""Nodes the margin is measured at: the one nearest the centroid and four corners."""


def sample_nodes(nodes: np.ndarray) -> np.ndarray:
    """Up to :data:`SAMPLE_NODES` nodes spanning ``nodes``: the central one, then the
    ones nearest the corners of their bounding box."""
    points = np.asarray(nodes, dtype=float).reshape(-1, 2)
    if len(points) <= SAMPLE_NODES:
        return points
    low, high = points.min(axis=0), points.max(axis=0)
    anchors = [points.mean(axis=0), low, [high[0], low[1]], [low[0], high[1]], high]
    picked = [int(np.argmin(np.linalg.norm(points - np.asarray(a), axis=1))) for a in anchors]
    return points[list(dict.fromkeys(picked))]


def limit_margin(ctx: MotionContext, q: np.ndarray) -> float:
    """The smallest distance of a movable joint from its limits, as a fraction of its range."""
    setup = active_joints(ctx.robot, ctx.movable)
    bounded = setup.half > 0.0
    if not bounded.any():
        return 1.0
    slack = setup.half - np.abs(np.asarray(q) - setup.middle)
    return float(np.min(slack[bounded] * setup.inv_half[bounded]) / 2.0)


def margin_table(
    ctx: MotionContext, surface: Surface, points: np.ndarray, q: np.ndarray, yaws: np.ndarray
) -> np.ndarray:
    """(Y, N) :func:`limit_margin` of the IK solution per yaw and point; −1 where none exists.

    IK is warm-started at ``q``, then tried with restarts.
    """
    table = np.full((len(yaws), len(points)), -1.0)
    for i, yaw in enumerate(yaws):
        for j, xy in enumerate(points):
            target = tcp_target(surface, xy, float(yaw))
            result = ctx.ik(target, q)
            if not result.success:
                result = ctx.ik_cold(target, q, restarts=2)
            if result.success:
                table[i, j] = limit_margin(ctx, result.q)
    return table


def reference_yaw(
    ctx: MotionContext, surface: Surface, nodes: np.ndarray, q: np.ndarray, current: float
) -> float:
    """The yaw [rad] to start an action from, within π of ``current``.

    From a reference θ the default yaw stays within π/2 of the current yaw, so
    each of :data:`CANDIDATES` yaws θ is scored over the window θ ± π/2: first by
    how many (yaw, sample node) pairs of the window IK reaches, then by the sum of
    their joint-limit margins (:func:`margin_table`). The best θ wins, the one
    nearest ``current`` on ties.
    """
    points = sample_nodes(nodes)
    if len(points) == 0:
        return current
    yaws = np.array(
        [nearest_turn(current, 2.0 * math.pi * k / CANDIDATES) for k in range(CANDIDATES)]
    )
    table = margin_table(ctx, surface, points, q, yaws)
    reached = (table >= 0.0).sum(axis=1)
    margin = np.where(table >= 0.0, table, 0.0).sum(axis=1)
    half = CANDIDATES // 4  # π/2 in candidate steps
    best, best_key = current, (-1, -math.inf, -math.inf)
    for k, yaw in enumerate(yaws):
        around = [(k + o) % CANDIDATES for o in range(-half, half + 1)]
        key = (
            int(reached[around].sum()),
            round(float(margin[around].sum()), 9),
            -abs(yaw - current),
        )
        if key > best_key:
            best, best_key = float(yaw), key
    return best


TWIN_MARGIN = 0.02
"""A branch keeps its yaws when every IK solution along it keeps this fraction of each
joint's range from the limits; below it, the twin yaws (turned by π) are tried."""


def chain(
    ctx: MotionContext, surface: Surface, points: np.ndarray, yaws: list[float], q: np.ndarray
) -> tuple[int, float, np.ndarray | None, np.ndarray]:
    """Along a branch's nodes, warm-started from ``q``: the IK failures, the smallest
    limit margin, the first node's configuration (None if the warm start does not
    reach it) and the last configuration reached (``q`` if none).

    Each node is solved with the yaw the tool arrives with and the one it leaves
    with (a turn in place happens there), each warm-started at the previous one.
    """
    poses = [(points[0], yaws[0])]
    for i in range(1, len(points)):
        poses.append((points[i], yaws[i - 1]))
        if i < len(yaws) and yaws[i] != yaws[i - 1]:
            poses.append((points[i], yaws[i]))
    failures, margin, first = 0, math.inf, None
    for k, (xy, yaw) in enumerate(poses):
        result = ctx.ik(tcp_target(surface, xy, yaw), q)
        if not result.success:
            failures += 1
            continue
        q = result.q
        first = q if k == 0 else first
        margin = min(margin, limit_margin(ctx, q))
    return failures, margin, first, np.asarray(q)


def chain_margin(
    ctx: MotionContext, surface: Surface, points: np.ndarray, yaws: list[float], q: np.ndarray
) -> tuple[int, float]:
    """(IK failures, smallest limit margin) of :func:`chain`."""
    failures, margin, _, _ = chain(ctx, surface, points, yaws, q)
    return failures, margin


def branch_twin(
    ctx: MotionContext, surface: Surface, points: np.ndarray, yaws: list[float], q: np.ndarray
) -> list[float]:
    """The branch's yaws, or their twins turned by π when those suit the arm better.

    The footprint of a yaw and of its twin is the same, and both put TCP ±y along
    the motion (DESIGN §3), so the outcome does not change; only the arm does. The
    yaws are kept while the IK chain along the branch (:func:`chain_margin`)
    succeeds everywhere with at least :data:`TWIN_MARGIN`; otherwise the twins are
    taken if their chain fails less often, or as often with a larger margin.
    """
    if not yaws:
        return yaws
    own = chain_margin(ctx, surface, points, yaws, q)
    if own[0] == 0 and own[1] >= TWIN_MARGIN:
        return yaws
    twins = [y + math.pi for y in yaws]
    other = chain_margin(ctx, surface, points, twins, q)
    return twins if (other[0], -other[1]) < (own[0], -own[1]) else yaws
