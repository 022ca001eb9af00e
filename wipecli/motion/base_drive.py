"""The differential-drive move of a planar base to a pose (DESIGN §2.3).

TIAGo's base turns in place and drives straight, forward or in reverse; it never
moves sideways. A drive is one turn–drive–turn when that is free, else a route of
several legs around the scene's floor footprints (:mod:`~wipecli.motion.base_route`),
each leg a turn in place and a straight drive, every point checked against the
full collision model.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from wipecli.motion.base_route import RouteMap
from wipecli.motion.context import MotionContext
from wipecli.motion.transit import Clearance, path_clear, transit
from wipecli.robot.model import RobotModel

Pose = tuple[float, float, float]
"""A base pose (x, y, yaw) [m, m, rad]."""
Drive = list[tuple[str, list[np.ndarray]]]
"""A drive of the base: (segment kind, configurations) pieces (:func:`plan_drive`)."""

ROUTES_TRIED = 8
"""Routes checked in full before a drive is given up (a failed leg is left out of the next)."""
WAYS_TRIED = 4
"""Ways of driving one route (forward or in reverse per leg) checked before the next route."""
MAX_LEGS_ENUMERATED = 8
"""Routes of more legs are driven only the way that turns least."""


def wrap(angle: float) -> float:
    """``angle`` in [−π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def base_q(q: np.ndarray, pose: Pose) -> np.ndarray:
    """``q`` with its base joints set to ``pose``."""
    out = np.array(q, dtype=float)
    out[:3] = pose
    return out


def drive_time(start: Pose, moves: Sequence[Pose], speeds: tuple[float, float]) -> float:
    """Duration estimate [s] of ``moves`` from ``start`` at ``speeds``: the base's
    forward [m/s] and yaw [rad/s] speed limits."""
    total, previous = 0.0, start
    for pose in moves:
        total += abs(pose[2] - previous[2]) / speeds[1]
        total += math.hypot(pose[0] - previous[0], pose[1] - previous[1]) / speeds[0]
        previous = pose
    return total


def base_speeds(robot: RobotModel) -> tuple[float, float]:
    """A planar base's forward [m/s] and yaw [rad/s] speed limits (base_x, base_yaw)."""
    return float(robot.velocity[0]), float(robot.velocity[2])


def route_moves(start: Pose, points: Sequence[Sequence[float]], final_yaw: float) -> list[Pose]:
    """Differential-drive waypoints from ``start`` through ``points`` (x, y), then a
    turn to ``final_yaw``: per leg a turn in place and a straight drive.

    Each leg is driven forward or in reverse, whichever makes the turns of the
    whole route smallest; the yaw is unwrapped. Legs shorter than 1 µm are skipped.
    """
    return route_alternatives(start, points, final_yaw, 1)[0]


def route_alternatives(
    start: Pose, points: Sequence[Sequence[float]], final_yaw: float, count: int = WAYS_TRIED
) -> list[list[Pose]]:
    """Up to ``count`` ways to drive the route of :func:`route_moves`: its own first, then
    the other choices of forward or reverse per leg by how much they turn in all.

    An arm held out to one side may hit a table beside the leg driven one way and
    clear it driven the other.
    """
    legs = _legs(start, points)
    best = _least_turning(start, legs, final_yaw)
    ways = [best]
    if count > 1 and len(legs) <= MAX_LEGS_ENUMERATED:
        others = [w for w in itertools.product((0, 1), repeat=len(legs)) if w != best]
        turning = [_moves(start, legs, w, final_yaw)[1] for w in others]
        ways += [others[k] for k in sorted(range(len(others)), key=lambda k: turning[k])]
    return [_moves(start, legs, w, final_yaw)[0] for w in ways[:count]]


Leg = tuple[tuple[float, float], float]
"""A leg's end (x, y) and its direction [m, rad]."""


def _legs(start: Pose, points: Sequence[Sequence[float]]) -> list[Leg]:
    position = (start[0], start[1])
    legs = []
    for x, y in points:
        if math.hypot(x - position[0], y - position[1]) >= 1e-6:
            legs.append(((float(x), float(y)), math.atan2(y - position[1], x - position[0])))
            position = (float(x), float(y))
    return legs


def _least_turning(start: Pose, legs: Sequence[Leg], final_yaw: float) -> tuple[int, ...]:
    """Per leg 0 (forward) or 1 (reverse), the choices that turn least in all."""
    # per leg and way of driving it: (total turning so far, yaw, the choices that led here)
    states: list[tuple[float, float, tuple[int, ...]]] = [(0.0, start[2], ())]
    for _, angle in legs:
        options = []
        for way in (0, 1):
            reached = []
            for turned, yaw, ways in states:
                heading = yaw + wrap(angle + way * math.pi - yaw)
                reached.append((turned + abs(heading - yaw), heading, (*ways, way)))
            options.append(min(reached, key=lambda state: state[0]))
        states = options
    closing = [(turned + abs(wrap(final_yaw - yaw)), ways) for turned, yaw, ways in states]
    return min(closing)[1]


def _moves(
    start: Pose, legs: Sequence[Leg], ways: Sequence[int], final_yaw: float
) -> tuple[list[Pose], float]:
    """The waypoints of ``legs`` driven the ``ways`` given, and how much they turn [rad]."""
    moves: list[Pose] = []
    yaw, position = start[2], (start[0], start[1])
    turned = 0.0
    for ((x, y), angle), way in zip(legs, ways, strict=True):
        heading = yaw + wrap(angle + way * math.pi - yaw)
        if abs(heading - yaw) > 1e-9:
            moves.append((position[0], position[1], heading))
        turned += abs(heading - yaw)
        moves.append((x, y, heading))
        yaw, position = heading, (x, y)
    end = yaw + wrap(final_yaw - yaw)
    if abs(end - yaw) > 1e-9:
        moves.append((position[0], position[1], end))
    return moves, turned + abs(end - yaw)


def base_moves(start: Pose, goal: Pose) -> list[Pose]:
    """Differential-drive waypoints start → goal: turn in place, drive straight, turn.

    Drives forward or in reverse, whichever turns less; the yaw is unwrapped.
    """
    return route_moves(start, [goal[:2]], goal[2])


def plan_drive(
    ctx: MotionContext,
    q_start: np.ndarray,
    goal: Pose,
    clear: Clearance | None = None,
    stowing: dict[bytes, list[np.ndarray] | None] | None = None,
    routes: RouteMap | None = None,
) -> Drive | None:
    """A collision-free differential-drive move to ``goal``, or None.

    The arm is held as it is; if the robot would collide, the arm is stowed
    first. With either arm, one turn–drive–turn is tried first, then (given
    ``routes``) up to :data:`ROUTES_TRIED` routes around the floor footprints,
    quickest first; each drive forward or in reverse per leg, the way that turns
    least first (:func:`route_alternatives`). Returns (segment kind,
    configurations) pieces: an optional arm ``transit`` to the stowed posture,
    then the ``base`` moves. Every point the path stores passes ``clear`` (if
    given; these segments name no surface, so the tool must be out of contact
    with all of them). ``stowing`` keeps the transit to the stowed posture (or
    None where there is none) per start configuration, for later calls from it
    with the same ``ctx`` and ``clear``: it does not depend on the goal.
    """
    start: Pose = (float(q_start[0]), float(q_start[1]), float(q_start[2]))
    direct = route_alternatives(start, [goal[:2]], goal[2])
    if not direct[0]:  # at the goal already
        return []
    stowing = {} if stowing is None else stowing
    for stow in (False, True):
        pieces: Drive = []
        q_from = np.array(q_start)
        if stow:
            stowed = base_q(ctx.robot.stowed(), start)
            key = np.asarray(q_start, dtype=float).tobytes()
            if key not in stowing:
                stowing[key] = transit(ctx, q_from, stowed, clear)
            to_stowed = stowing[key]
            if to_stowed is None:
                continue
            pieces.append(("transit", to_stowed))
            q_from = stowed
        configurations, _ = _drive_one_way(ctx, q_from, start, direct, clear)
        if configurations is None and routes is not None:
            configurations = _route(ctx, q_from, start, goal, clear, routes)
        if configurations is not None:
            return [*pieces, ("base", configurations)]
    return None


def _drive(
    ctx: MotionContext, q_from: np.ndarray, moves: Sequence[Pose], clear: Clearance | None
) -> tuple[list[np.ndarray] | None, int]:
    """The configurations of ``moves`` with the arm of ``q_from``, or None and the
    index of the first move that collides."""
    configurations = []
    q_prev = q_from
    for i, pose in enumerate(moves):
        q = base_q(q_prev, pose)
        if not (ctx.free(q) and ctx.segment_free(q_prev, q) and path_clear(clear, q_prev, q)):
            return None, i
        configurations.append(q)
        q_prev = q
    return configurations, len(moves)


def _drive_one_way(
    ctx: MotionContext,
    q_from: np.ndarray,
    start: Pose,
    ways: Sequence[list[Pose]],
    clear: Clearance | None,
) -> tuple[list[np.ndarray] | None, int]:
    """The configurations of the first of ``ways`` (:func:`route_alternatives`) from
    ``start`` that is free with the arm of ``q_from``, or None and the furthest leg
    (:func:`leg_of_move`) on which a way failed: the legs before it are free driven
    that way."""
    furthest = 0
    for moves in ways:
        configurations, failed = _drive(ctx, q_from, moves, clear)
        if configurations is not None:
            return configurations, 0
        furthest = max(furthest, leg_of_move(start, moves, failed))
    return None, furthest


def _route(
    ctx: MotionContext,
    q_from: np.ndarray,
    start: Pose,
    goal: Pose,
    clear: Clearance | None,
    routes: RouteMap,
) -> list[np.ndarray] | None:
    """The configurations of the quickest route whose every move is free, or None."""
    blocked: set[tuple[int, int]] = set()
    for _ in range(ROUTES_TRIED):
        route = routes.shortest(np.array(start[:2]), np.array(goal[:2]), blocked)
        if route is None:
            return None
        points = routes.points(np.array(start[:2]), np.array(goal[:2]), route)
        ways = route_alternatives(start, points[1:], goal[2])
        configurations, failed_leg = _drive_one_way(ctx, q_from, start, ways, clear)
        if configurations is not None:
            return configurations
        leg = min(failed_leg, len(route) - 1)
        blocked.add((route[leg - 1], route[leg]))
        blocked.add((route[leg], route[leg - 1]))
    return None


def leg_of_move(start: Pose, moves: Sequence[Pose], index: int) -> int:
    """The leg (1 for the first) that move ``index`` of ``moves`` belongs to: a drive
    to its leg's end, or a turn in place at its leg's start (the final turn at the
    goal counts with the last leg, one past it)."""
    before = [start, *moves][:index]
    drives = sum(a[:2] != b[:2] for a, b in zip(before, moves[:index], strict=True))
    return drives + 1
