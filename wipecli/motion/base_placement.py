"""One base pose per task and the differential-drive move to it (until capability maps).

A simple reachability heuristic: candidate poses on rings around the SDG
nodes, facing them, are ranked by the share of the medium whose whole way to the
goal lies in a reach band around the shoulder
(:mod:`~wipecli.motion.placement_value`), then by the particle-weighted share of
nodes in it; the best few where the robot (held or stowed arm) is free and that
the base can drive to are ranked by the share IK actually reaches, then by how
short the drive is. TIAGo's base is differential-drive: it turns in place,
drives straight (forward or in reverse) and turns again, in several such legs
around the furniture when the straight way is blocked
(:mod:`~wipecli.motion.base_drive`, DESIGN §2.3).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from wipecli.motion.base_drive import (
    Drive,
    base_moves,
    base_q,
    base_speeds,
    drive_time,
    plan_drive,
    wrap,
)
from wipecli.motion.base_route import RouteMap
from wipecli.motion.context import MotionContext
from wipecli.motion.kinematics import movable_joints
from wipecli.motion.path_following import tcp_target
from wipecli.motion.placement_value import FLOOR_TOLERANCE, PlacementTarget, share, share_of
from wipecli.motion.transit import Clearance
from wipecli.robot.model import RobotModel

RING_DISTANCES_M = (0.45, 0.55, 0.65, 0.75, 0.85)
"""Distances of candidate base positions from the nodes' centroid [m]."""
CLEAR_OF_SURFACE_M = 0.10
"""How far beyond the surface on its side the nearest ring must lie, else the rings move
out [m] (around the chopping board they lie 0.2–0.6 m beyond its corners)."""
BEARING_STEP_RAD = math.radians(15.0)
YAW_OFFSETS_RAD = (0.0, 0.35, -0.35)
"""Candidate headings relative to facing the centroid (the arm is not on the axis)."""
REACH_BAND_M = (0.25, 0.80)
"""Distances from the shoulder at which a node counts as reachable for ranking [m]."""
IK_CANDIDATES = 6

logger = logging.getLogger(__name__)


class BasePlacement(NamedTuple):
    """The outcome of :func:`choose_base_pose`.

    Attributes:
        pose: The base pose (x, y, yaw) [m, rad]; the start pose if the base stays.
        drive: The drive there; empty if the base stays.
        share: The share of the targets' medium whose way IK reaches from ``pose``
            (0 when the base stays for want of a candidate).
        problem: Why the base stays at its start pose, or None.
    """

    pose: tuple[float, float, float]
    drive: Drive
    share: float
    problem: str | None


def place_base(
    ctx: MotionContext,
    targets: Sequence[PlacementTarget],
    q_home: np.ndarray,
    clear: Clearance | None = None,
    routes: RouteMap | None = None,
) -> tuple[tuple[float, float, float], Drive]:
    """:func:`choose_base_pose`, warning when the base stays at its start pose.

    Returns:
        The pose and the drive as (segment kind, configurations) pieces.
    """
    placed = choose_base_pose(ctx, targets, q_home, clear, routes)
    warn_if_staying(placed)
    return placed.pose, placed.drive


def warn_if_staying(placed: BasePlacement) -> None:
    """Warn that the base stays at its start pose, and why, if it does."""
    if placed.problem is not None:
        logger.warning(
            "the base stays at its start pose: %s; what the arm cannot reach from there is "
            "abandoned",
            placed.problem,
        )


def choose_base_pose(
    ctx: MotionContext,
    targets: Sequence[PlacementTarget],
    q_home: np.ndarray,
    clear: Clearance | None = None,
    routes: RouteMap | None = None,
) -> BasePlacement:
    """The base pose (x, y, yaw) for wiping ``targets`` and the drive there [m, rad].

    Candidates are ranked by the share of the medium whose way to the goal lies in
    the reach band (:mod:`~wipecli.motion.placement_value`), then by the share of
    particle-weighted nodes in it; the best few whose pose and whose drive from the
    start are collision-free are ranked by the share whose way IK reaches, then by
    the drive's duration. When no candidate can be driven to, or IK reaches nothing
    from any, the base stays where it is (the report then lists the nodes it cannot
    reach).

    Args:
        ctx: The motion context (robot with a planar base).
        targets: Per wiping action what it needs reached (:func:`placement_target`).
        q_home: The configuration at the start pose.
        clear: What every point of the drive must pass (:func:`plan_drive`).
        routes: The waypoints around the floor footprints, for drives that one
            turn–drive–turn cannot make (:func:`plan_drive`); without them only
            those are tried.
    """
    start = (float(q_home[0]), float(q_home[1]), float(q_home[2]))
    # an SDG without a branch sweeps nothing (its own warning says why): no node to reach
    targets = [t for t in targets if len(t.nodes) and float(np.sum(t.weights)) > 0.0]
    if not targets:
        return BasePlacement(start, [], 0.0, None)
    speeds = base_speeds(ctx.robot)
    ranked = ranked_poses(targets, start, _shoulder_offset(ctx, q_home), speeds)
    best = None
    checked = blocked = 0
    stowing: dict[bytes, list[np.ndarray] | None] = {}
    for pose in ranked:
        if checked >= IK_CANDIDATES:
            break
        q = base_q(q_home, pose)
        if not ctx.free(q) or not ctx.free(base_q(ctx.robot.stowed(), pose)):
            continue
        drive = plan_drive(ctx, q_home, pose, clear, stowing, routes)
        if drive is None:
            blocked += 1
            continue
        checked += 1
        moves = [(float(c[0]), float(c[1]), float(c[2])) for c in drive[-1][1]] if drive else []
        seconds = drive_time(start, moves, speeds)
        if best is None:
            share = ik_share(ctx, q, targets)
        else:  # with a drive no shorter, a tie loses
            share = ik_share(ctx, q, targets, best[1].share, beat=seconds >= best[0][1])
        if best is None or _better((share, seconds), best[0]):
            best = ((share, seconds), BasePlacement(pose, drive, share, None))
    if best is not None and best[1].share > 0.0:
        return best[1]
    if best is not None:
        why = (
            f"IK reaches none of the medium's ways to its goal from any of the {checked} "
            "candidate poses checked around the surface (it may lie beyond the arm's reach "
            "from every side)"
        )
    elif not ranked:
        why = "no candidate pose around the surface has a node with medium in reach"
    elif blocked and routes is not None:
        why = (
            f"no collision-free drive, straight or in legs around the obstacles, reaches "
            f"any of the {blocked} free candidate poses around the surface (is the start "
            "closed in?)"
        )
    elif blocked:
        why = (
            f"the drive to each of the {blocked} free candidate poses around the surface "
            "(turn in place, straight drive, turn) collides with the scene"
        )
    else:
        why = f"none of the {len(ranked)} candidate poses around the surface is free"
    return BasePlacement(start, [], 0.0, why)


def _better(candidate: tuple[float, float], best: tuple[float, float]) -> bool:
    """Whether a pose reaching share ``candidate[0]`` with a drive of ``candidate[1]`` [s]
    beats the best so far: a larger share, or the same share (within
    :data:`~wipecli.motion.placement_value.FLOOR_TOLERANCE`, as the floor of
    :func:`ik_share` counts it) and a shorter drive."""
    if abs(candidate[0] - best[0]) <= FLOOR_TOLERANCE:
        return candidate[1] < best[1]
    return candidate[0] > best[0]


def ranked_poses(
    targets: Sequence[PlacementTarget],
    start: tuple[float, float, float],
    shoulder: np.ndarray,
    speeds: tuple[float, float],
) -> list[tuple[float, float, float]]:
    """Candidate base poses (x, y, yaw) best first, by geometry alone.

    On rings around the centroid of the targets' nodes (goal nodes included), moved
    out beyond a surface too large for them (:func:`_ring_distances`), facing
    it give or take :data:`YAW_OFFSETS_RAD`, ranked by the share of the medium whose
    whole way to the goal lies in the reach band of the shoulder (at ``shoulder`` in
    the base frame), then by the particle-weighted share of nodes in it, then by the
    drive's duration from ``start`` at ``speeds`` (:func:`drive_time`); poses with no
    node in the band are left out.
    """
    world = [t.surface.to_world(t.nodes) for t in targets]
    centre = np.vstack(world)[:, :2].mean(axis=0)
    corners = [t.surface.to_world(_corners(t.surface.size))[:, :2] for t in targets]
    extent = np.vstack([*(w[:, :2] for w in world), *corners]) - centre
    ranked = []
    for bearing in np.arange(0.0, 2.0 * math.pi, BEARING_STEP_RAD):
        for distance in _ring_distances(extent, bearing):
            x = centre[0] - distance * math.cos(bearing)
            y = centre[1] - distance * math.sin(bearing)
            for offset in YAW_OFFSETS_RAD:
                pose = (float(x), float(y), float(wrap(bearing + offset)))
                band = [_in_band(pose, shoulder, w) for w in world]
                ways = share_of(targets, band)
                nodes = share_of(targets, band, ways=False)
                if nodes > 0.0:
                    time = drive_time(start, base_moves(start, pose), speeds)
                    ranked.append((-ways, -nodes, time, pose))
    ranked.sort()
    return [pose for *_, pose in ranked]


def _ring_distances(extent: np.ndarray, bearing: float) -> tuple[float, ...]:
    """Distances from the centroid at which candidates are placed on ``bearing``:
    :data:`RING_DISTANCES_M`, moved out as a whole where the nearest would lie less than
    :data:`CLEAR_OF_SURFACE_M` beyond the farthest point of ``extent`` (the nodes and
    the surfaces' corners, from the centroid, (M, 2)) on that side.

    So a surface too large for the rings is ringed beyond its edge (on a 1.3 m square
    table every candidate stood on the table, and the base never left its start), and
    the rings move smoothly with its size.
    """
    side = -np.array([math.cos(bearing), math.sin(bearing)])
    farthest = float(np.max(extent @ side, initial=0.0))
    shift = max(0.0, farthest + CLEAR_OF_SURFACE_M - RING_DISTANCES_M[0])
    return tuple(d + shift for d in RING_DISTANCES_M)


def _corners(size: tuple[float, float]) -> np.ndarray:
    """A surface's corners in its own frame (4, 2) [m]."""
    sx, sy = size
    return np.array([[0.0, 0.0], [sx, 0.0], [sx, sy], [0.0, sy]])


def _shoulder_offset(ctx: MotionContext, q_home: np.ndarray) -> np.ndarray:
    """The shoulder (first arm joint) in the base frame: (x, y, z) [m]."""
    q = base_q(q_home, (0.0, 0.0, 0.0))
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


def ik_share(
    ctx: MotionContext,
    q: np.ndarray,
    targets: Sequence[PlacementTarget],
    floor: float | None = None,
    beat: bool = False,
) -> float:
    """The share of the medium whose way IK reaches from ``q`` (base fixed): a node counts
    as reached when IK solves it at some yaw (the base's heading and three quarter
    turns) and the robot, holding the action's tool, is free there, the tool touching
    only the surface's body. A node beyond the arm's reach
    (:meth:`~wipecli.motion.context.MotionContext.out_of_reach`: its TCP's and its
    wrist's) counts as unreached without an IK search, as path following abandons it.

    The IK's random restarts come from a generator of this call's own, spawned from
    the context's (no number is drawn from that one), so what a pose is found to reach
    does not depend on how far the poses measured before it were measured. With ``floor``
    (the best share so far), a pose that cannot reach it (with ``beat``: exceed it) is
    not measured to the end (:func:`~wipecli.motion.placement_value.share`).
    """
    held = ctx.collision
    rng = ctx.rng.spawn(1)[0]

    def reaches(k: int, i: int) -> bool:
        target = targets[k]
        allowed = frozenset(target.surface.body)
        if target.tool is not None:
            ctx.collision = ctx.collisions.get(target.tool, held)
        try:
            position = target.surface.to_world(target.nodes[i][None, :])[0]
            if ctx.out_of_reach(q, position, target.surface.normal):
                return False  # path following abandons it so too, without an IK
            for yaw in (0.0, math.pi / 2.0, math.pi, -math.pi / 2.0):
                pose = tcp_target(target.surface, target.nodes[i], q[2] + yaw)
                result = ctx.ik_cold(pose, q, restarts=2, rng=rng)
                if result.success and ctx.free(result.q, allowed):
                    return True
            return False
        finally:
            ctx.collision = held

    return share(targets, reaches, floor=floor, beat=beat)


SLOW_JOINT_HEIGHTS_M = (0.25, 0.35, 0.15, 0.30, 0.20, 0.10, 0.05, 0.0)
"""Torso heights tried for wiping, home height first [m] (clipped to the joint's limits)."""


def wiping_joints(robot_model: RobotModel) -> np.ndarray:
    """The joints IK moves while wiping: all but a planar base's (it stands still, DESIGN
    §2.3) and the slow ones (:func:`slow_joints`, held where they were set before)."""
    return movable_joints(robot_model) & ~slow_joints(robot_model)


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
    without them (:func:`ik_share`).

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
        score = ik_share(ctx, candidate, targets, None if best[0] < 0.0 else best[0], beat=True)
        if score > best[0] + FLOOR_TOLERANCE:  # a tie (as the floor counts it) loses
            best = (score, candidate)
        if score >= 1.0:
            break
    return best[1]
