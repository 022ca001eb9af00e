"""The global method of path following: a ladder graph over free DOF and IK solutions.

When Algorithm 1's local method fails on an edge for every yaw alternative
(Sec. 5.1), the edge is solved globally in the spirit of Huaman & Stilman and
Descartes, one discretised yaw offset at a time (in Algorithm 1's order). At the
edge's first waypoint the rungs are the configuration the current one reaches by
turning in place and :data:`SOLUTIONS_PER_YAW` further distinct IK solutions;
from each, IK warm-started along the waypoints gives a chain, so every later
waypoint has one rung per chain. Consecutive rungs of any two chains are linked
when no joint moves more than 0.1 rad, and the shortest joint-space path through
the ladder is found by dynamic programming. The search is complete over these
chains, not over every IK solution at every waypoint. A path whose first rung
the current configuration reaches by turning in place continues in contact (the
first such yaw is kept); otherwise the tool lifts off and approaches the first
rung again (``reconnect``), the cheapest over the yaws.
"""

from __future__ import annotations

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.ik import ik_solutions
from wipecli.motion.kinematics import max_joint_distance
from wipecli.motion.path_following import (
    EdgePoses,
    EdgeSolution,
    edge_poses,
    follow_local,
    nearest_turn,
    sweep_steps,
    tcp_target,
)
from wipecli.scene.surface import Surface

SOLUTIONS_PER_YAW = 2
"""Distinct IK solutions seeded per yaw offset at the edge's first waypoint."""
RECONNECT_COST = 100.0
"""Cost [rad] of lifting the tool off and approaching again, against joint-space length."""


def solve_ladder(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q_start: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    yaw_start: float,
    yaw_default: float,
    offsets: np.ndarray,
) -> EdgeSolution | None:
    """The shortest joint path of the edge a → b over all yaw offsets and IK solutions."""
    steps = sweep_steps(a, b)
    xy = a + (b - a) * (np.arange(steps + 1) / steps)[:, None]
    best: tuple[float, EdgeSolution] | None = None
    for offset in offsets:
        yaw = nearest_turn(yaw_start, yaw_default + offset)
        targets = [tcp_target(surface, p, yaw) for p in xy]
        starts = _first_rungs(ctx, surface, allowed, q_start, a, yaw_start, yaw, targets[0])
        chains = [_chain(ctx, allowed, q0, targets[1:]) for q0, _, _ in starts]
        found = _shortest(starts, chains, steps)
        if found is None:
            continue
        cost, index, configurations = found
        _, turn, connected = starts[index]
        moves = [starts[index][0], *configurations]
        if not all(
            ctx.segment_free(a, b, allowed, filled=False)
            for a, b in zip(moves, moves[1:], strict=False)
        ):
            continue  # a rung-to-rung move sweeps through an obstacle: try the next yaw
        poses = EdgePoses(xy[1:], np.full(steps, yaw))
        if connected:
            if turn:
                turn_poses = edge_poses(a, a, yaw_start, yaw)
                poses = EdgePoses(
                    np.vstack([turn_poses.xy[:-1], poses.xy]),
                    np.concatenate([turn_poses.yaw[:-1], poses.yaw]),
                )
            solution = EdgeSolution(turn[:-1] + configurations, poses, float(offset), "global")
        else:
            poses = EdgePoses(xy, np.full(steps + 1, yaw))
            solution = EdgeSolution(
                [starts[index][0], *configurations], poses, float(offset), "global", True
            )
        if best is None or cost < best[0]:
            best = (cost, solution)
        if connected:
            break  # offsets come in Algorithm 1's order: the first connected one is kept
    return None if best is None else best[1]


def _first_rungs(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q_start: np.ndarray,
    a: np.ndarray,
    yaw_start: float,
    yaw: float,
    target: np.ndarray,
) -> list[tuple[np.ndarray, list[np.ndarray], bool]]:
    """Rungs at node a for one yaw: (configuration, turn path from q_start, connected)."""
    rungs: list[tuple[np.ndarray, list[np.ndarray], bool]] = []
    turn_poses = edge_poses(a, a, yaw_start, yaw)
    turn = follow_local(ctx, surface, allowed, q_start, turn_poses) if len(turn_poses.xy) else []
    if len(turn) == len(turn_poses.xy):
        rungs.append((turn[-1] if turn else q_start, turn, True))
    ctx.stats.ik_calls += SOLUTIONS_PER_YAW
    for result in ik_solutions(
        ctx.robot, target, [q_start], ctx.movable, rng=ctx.rng, count=SOLUTIONS_PER_YAW
    ):
        q = np.array(result.q)
        if all(max_joint_distance(q, r[0]) >= 0.1 for r in rungs) and ctx.free(q, allowed):
            rungs.append((q, [], False))
    return rungs


def _chain(
    ctx: MotionContext, allowed: frozenset[str], q0: np.ndarray, targets: list[np.ndarray]
) -> list[np.ndarray | None]:
    """Warm-started IK along the waypoints from one rung; None where it fails."""
    chain: list[np.ndarray | None] = []
    q = q0
    for target in targets:
        result = ctx.ik(target, q)
        if result.success and ctx.free(result.q, allowed):
            q = np.array(result.q)
            chain.append(q)
        else:
            chain.append(None)
    return chain


def _shortest(
    starts: list[tuple[np.ndarray, list[np.ndarray], bool]],
    chains: list[list[np.ndarray | None]],
    steps: int,
) -> tuple[float, int, list[np.ndarray]] | None:
    """Dynamic programming over the ladder: rungs are (waypoint, chain) configurations.

    Consecutive rungs of any two chains are linked when no joint moves more
    than 0.1 rad; the cost is the joint-space length plus a reconnection
    penalty for a start the current configuration does not reach in contact.
    """
    if not starts:
        return None
    n = len(starts)
    cost = np.array([0.0 if connected else RECONNECT_COST for _, _, connected in starts])
    previous: list[np.ndarray | None] = [s[0] for s in starts]
    back = np.full((steps, n), -1, dtype=int)
    for i in range(steps):
        current = [chains[c][i] for c in range(n)]
        new_cost = np.full(n, np.inf)
        for c, q in enumerate(current):
            if q is None:
                continue
            for p, q_prev in enumerate(previous):
                if q_prev is None or not np.isfinite(cost[p]):
                    continue
                step = max_joint_distance(q_prev, q)
                if step <= 0.1 + 1e-12 and cost[p] + step < new_cost[c]:
                    new_cost[c] = cost[p] + step
                    back[i, c] = p
        cost, previous = new_cost, current
        if not np.isfinite(cost).any():
            return None
    end = int(np.argmin(cost))
    configurations: list[np.ndarray] = []
    c = end
    for i in range(steps - 1, -1, -1):
        configurations.append(chains[c][i])  # type: ignore[arg-type]
        c = back[i, c]
    configurations.reverse()
    return float(cost[end]), c, configurations
