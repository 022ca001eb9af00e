"""One base pose per task and the differential-drive move to it (until capability maps).

A simple reachability heuristic: candidate poses on rings around the SDG
nodes, facing them, are ranked by the share of the medium whose whole way to the
goal lies in a reach band around the shoulder
(:mod:`~wipecli.motion.placement_value`), then by the particle-weighted share of
nodes in it; the best few where the robot (held or stowed arm) is free and that
the base can drive to are ranked by the share IK actually reaches, then by how
short the drive is. TIAGo's base is differential-drive: it turns in place,
drives straight (forward or in reverse) and turns again (DESIGN §2.3).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.path_following import tcp_target
from wipecli.motion.placement_value import PlacementTarget, share
from wipecli.motion.transit import Clearance, path_clear, transit
from wipecli.robot.model import RobotModel

RING_DISTANCES_M = (0.45, 0.55, 0.65, 0.75, 0.85)
"""Distances of candidate base positions from the nodes' centroid [m]."""
BEARING_STEP_RAD = math.radians(15.0)
YAW_OFFSETS_RAD = (0.0, 0.35, -0.35)
"""Candidate headings relative to facing the centroid (the arm is not on the axis)."""
REACH_BAND_M = (0.25, 0.80)
"""Distances from the shoulder at which a node counts as reachable for ranking [m]."""
IK_CANDIDATES = 6

logger = logging.getLogger(__name__)


def _base_q(q: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    out = np.array(q, dtype=float)
    out[:3] = pose
    return out


def _drive_time(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    """Duration estimate [s] of the drive :func:`base_moves` makes, at 1 rad/s and 0.5 m/s."""
    total, previous = 0.0, a
    for pose in base_moves(a, b):
        total += (
            abs(pose[2] - previous[2])
            + math.hypot(pose[0] - previous[0], pose[1] - previous[1]) / 0.5
        )
        previous = pose
    return total


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def place_base(
    ctx: MotionContext,
    targets: Sequence[PlacementTarget],
    q_home: np.ndarray,
    clear: Clearance | None = None,
) -> tuple[tuple[float, float, float], list[tuple[str, list[np.ndarray]]]]:
    """The base pose (x, y, yaw) for wiping ``targets`` and the drive there [m, rad].

    Candidates are ranked by the share of the medium whose way to the goal lies in
    the reach band (:mod:`~wipecli.motion.placement_value`), then by the share of
    particle-weighted nodes in it; the best few whose pose and whose drive from the
    start are collision-free are ranked by the share whose way IK reaches, then by
    the drive's duration. When no candidate can be driven to, the base stays where
    it is (the report then lists the nodes it cannot reach).

    Args:
        ctx: The motion context (robot with a planar base).
        targets: Per wiping action what it needs reached (:func:`placement_target`).
        q_home: The configuration at the start pose.
        clear: What every point of the drive must pass (:func:`plan_drive`).

    Returns:
        The pose and the drive as (segment kind, configurations) pieces.
    """
    start = (float(q_home[0]), float(q_home[1]), float(q_home[2]))
    # an SDG without a branch sweeps nothing (its own warning says why): no node to reach
    targets = [t for t in targets if len(t.nodes) and float(np.sum(t.weights)) > 0.0]
    if not targets:
        return start, []
    ranked = ranked_poses(targets, start, _shoulder_offset(ctx, q_home))
    best = None
    checked = blocked = 0
    stowing: dict[bytes, list[np.ndarray] | None] = {}
    for pose in ranked:
        if checked >= IK_CANDIDATES:
            break
        q = _base_q(q_home, pose)
        if not ctx.free(q) or not ctx.free(_base_q(ctx.robot.stowed(), pose)):
            continue
        drive = plan_drive(ctx, q_home, pose, clear, stowing)
        if drive is None:
            blocked += 1
            continue
        checked += 1
        key = (-_ik_share(ctx, q, targets), _drive_time(start, pose))
        if best is None or key < best[0]:
            best = (key, pose, drive)
    if best is None:
        if not ranked:
            why = "no candidate pose around the surface has a node with medium in reach"
        elif blocked:
            why = (
                f"the drive to each of the {blocked} free candidate poses around the surface "
                "(turn in place, one straight drive, turn) collides with the scene"
            )
        else:
            why = f"none of the {len(ranked)} candidate poses around the surface is free"
        logger.warning(
            "the base stays at its start pose: %s; what the arm cannot reach from there is "
            "abandoned",
            why,
        )
        return start, []
    return best[1], best[2]


def ranked_poses(
    targets: Sequence[PlacementTarget],
    start: tuple[float, float, float],
    shoulder: np.ndarray,
) -> list[tuple[float, float, float]]:
    """Candidate base poses (x, y, yaw) best first, by geometry alone.

    On rings around the centroid of the targets' nodes (goal nodes included), facing
    it give or take :data:`YAW_OFFSETS_RAD`, ranked by the share of the medium whose
    whole way to the goal lies in the reach band of the shoulder (at ``shoulder`` in
    the base frame), then by the particle-weighted share of nodes in it, then by the
    drive's duration from ``start``; poses with no node in the band are left out.
    """
    world = [t.surface.to_world(t.nodes) for t in targets]
    centre = np.vstack(world)[:, :2].mean(axis=0)
    ranked = []
    for distance in RING_DISTANCES_M:
        for bearing in np.arange(0.0, 2.0 * math.pi, BEARING_STEP_RAD):
            x = centre[0] - distance * math.cos(bearing)
            y = centre[1] - distance * math.sin(bearing)
            for offset in YAW_OFFSETS_RAD:
                pose = (float(x), float(y), float(_wrap(bearing + offset)))
                band = [_in_band(pose, shoulder, w) for w in world]
                ways = share(targets, lambda k, i, band=band: band[k][i])
                nodes = share(targets, lambda k, i, band=band: band[k][i], ways=False)
                if nodes > 0.0:
                    ranked.append((-ways, -nodes, _drive_time(start, pose), pose))
    ranked.sort()
    return [pose for *_, pose in ranked]


def plan_drive(
    ctx: MotionContext,
    q_start: np.ndarray,
    goal: tuple[float, float, float],
    clear: Clearance | None = None,
    stowing: dict[bytes, list[np.ndarray] | None] | None = None,
) -> list[tuple[str, list[np.ndarray]]] | None:
    """A collision-free differential-drive move to ``goal``, or None.

    The arm is held as it is; if the robot would collide, the arm is stowed
    first. Returns (segment kind, configurations) pieces: an optional arm
    ``transit`` to the stowed posture, then the ``base`` moves. Every point the
    path stores passes ``clear`` (if given; these segments name no surface, so
    the tool must be out of contact with all of them). ``stowing`` keeps the
    transit to the stowed posture (or None where there is none) per start
    configuration, for later calls from it with the same ``ctx`` and ``clear``: it
    does not depend on the goal.
    """
    start = (float(q_start[0]), float(q_start[1]), float(q_start[2]))
    moves = base_moves(start, goal)
    if not moves:
        return []
    stowing = {} if stowing is None else stowing
    for stow in (False, True):
        pieces: list[tuple[str, list[np.ndarray]]] = []
        q_prev = np.array(q_start)
        if stow:
            stowed = _base_q(ctx.robot.stowed(), start)
            key = np.asarray(q_start, dtype=float).tobytes()
            if key not in stowing:
                stowing[key] = transit(ctx, q_prev, stowed, clear)
            to_stowed = stowing[key]
            if to_stowed is None:
                continue
            pieces.append(("transit", to_stowed))
            q_prev = stowed
        configurations = []
        for pose in moves:
            q = _base_q(q_prev, pose)
            if not (ctx.free(q) and ctx.segment_free(q_prev, q) and path_clear(clear, q_prev, q)):
                break
            configurations.append(q)
            q_prev = q
        else:
            return [*pieces, ("base", configurations)]
    return None


def _shoulder_offset(ctx: MotionContext, q_home: np.ndarray) -> np.ndarray:
    """The shoulder (first arm joint) in the base frame: (x, y, z) [m]."""
    q = _base_q(q_home, (0.0, 0.0, 0.0))
    names = ctx.robot.joint_names
    first_arm = next((n for n in names[3:] if "arm" in n), names[3])
    frame = ctx.robot.frame_pose(q, first_arm.replace("_joint", "_link"))
    return frame[:3, 3]


def _in_band(
    pose: tuple[float, float, float], shoulder: np.ndarray, points: np.ndarray
) -> np.ndarray:
    """Per point (world frame), whether it lies in :data:`REACH_BAND_M` of the shoulder
    with the base at ``pose``."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    position = np.array([pose[0] + c * shoulder[0] - s * shoulder[1],
                         pose[1] + s * shoulder[0] + c * shoulder[1], shoulder[2]])  # fmt: skip
    d = np.linalg.norm(points - position, axis=1)
    return (d >= REACH_BAND_M[0]) & (d <= REACH_BAND_M[1])


def _ik_share(ctx: MotionContext, q: np.ndarray, targets: Sequence[PlacementTarget]) -> float:
    """The share of the medium whose way IK reaches from ``q`` (base fixed): a node counts
    as reached when IK solves it at some yaw (the base's heading and three quarter
    turns) and the robot, holding the action's tool, is free there, the tool touching
    only the surface's body."""
    held = ctx.collision

    def reaches(k: int, i: int) -> bool:
        target = targets[k]
        allowed = frozenset(target.surface.body)
        if target.tool is not None:
            ctx.collision = ctx.collisions.get(target.tool, held)
        try:
            for yaw in (0.0, math.pi / 2.0, math.pi, -math.pi / 2.0):
                pose = tcp_target(target.surface, target.nodes[i], q[2] + yaw)
                result = ctx.ik_cold(pose, q, restarts=2)
                if result.success and ctx.free(result.q, allowed):
                    return True
            return False
        finally:
            ctx.collision = held

    return share(targets, reaches)


SLOW_JOINT_HEIGHTS_M = (0.25, 0.35, 0.15, 0.30, 0.20, 0.10, 0.05, 0.0)
"""Torso heights tried for wiping, home height first [m] (clipped to the joint's limits)."""


def slow_joints(robot_model: RobotModel) -> np.ndarray:
    """Prismatic joints outside the base (TIAGo's torso: 0.07 m/s, 0.1 m/s²).

    They are held still while wiping: moving them makes every motion crawl.
    """
    model = robot_model.model
    mask = np.zeros(robot_model.nq, dtype=bool)
    for i, name in enumerate(robot_model.joint_names):
        if name in ("base_x", "base_y", "base_yaw"):
            continue
        joint = model.joints[model.getJointId(name)]
        mask[i] = joint.shortname().startswith("JointModelP")
    return mask


def choose_slow_joints(
    ctx: MotionContext, q: np.ndarray, targets: Sequence[PlacementTarget]
) -> np.ndarray:
    """``q`` with its slow joints set where IK reaches the most of the medium's ways
    without them (:func:`_ik_share`).

    Heights are tried from the home height outwards; the first that reaches all of
    it wins, else the best. ``ctx.movable`` must already exclude them.
    """
    slow = np.flatnonzero(slow_joints(ctx.robot))
    if len(slow) == 0:
        return q
    best = (-1.0, q)
    for height in (float(q[slow[0]]), *SLOW_JOINT_HEIGHTS_M):
        candidate = np.array(q)
        candidate[slow] = np.clip(height, ctx.robot.lower[slow], ctx.robot.upper[slow])
        if not ctx.free(candidate):
            continue
        score = _ik_share(ctx, candidate, targets)
        if score > best[0]:
            best = (score, candidate)
        if score >= 1.0:
            break
    return best[1]


def base_moves(
    start: tuple[float, float, float], goal: tuple[float, float, float]
) -> list[tuple[float, float, float]]:
    """Differential-drive waypoints start → goal: turn in place, drive straight, turn.

    Drives forward or in reverse, whichever turns less; the yaw is unwrapped.
    """
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    distance = math.hypot(dx, dy)
    final_yaw = start[2] + _wrap(goal[2] - start[2])
    if distance < 1e-6:
        return [] if abs(final_yaw - start[2]) < 1e-9 else [(start[0], start[1], final_yaw)]
    heading = math.atan2(dy, dx)
    options = []
    for h in (heading, heading + math.pi):
        h_unwrapped = start[2] + _wrap(h - start[2])
        end = h_unwrapped + _wrap(goal[2] - h_unwrapped)
        options.append((abs(h_unwrapped - start[2]) + abs(end - h_unwrapped), h_unwrapped, end))
    _, h, end = min(options)
    moves = []
    if abs(h - start[2]) > 1e-9:
        moves.append((start[0], start[1], h))
    moves.append((goal[0], goal[1], h))
    if abs(end - h) > 1e-9:
        moves.append((goal[0], goal[1], end))
    return moves
