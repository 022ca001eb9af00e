"""Moves between contact branches: retract, collision-free transit, approach (DESIGN §1)."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np

from wipecli.medium.contact import CONTACT_DISTANCE_M, in_contact_with_any
from wipecli.motion.context import MotionContext
from wipecli.motion.joint_path import FREE_STEP, straight_fill
from wipecli.motion.kinematics import max_joint_distance
from wipecli.motion.path_following import tcp_target
from wipecli.motion.rrt_connect import rrt_connect
from wipecli.scene.surface import Surface
from wipecli.toolpath.ideal import CONTACT_STEP_M, RETRACT_M

log = logging.getLogger(__name__)

NORMAL_STEP_RAD = 0.35
"""Largest joint step between points of an approach or retract [rad]. Off the surface
Algorithm 1's 0.1 rad does not apply; the straight move between the points is
collision-checked as validation checks it."""


BAND_HEIGHTS_M = np.array([0.5, 1.0]) * CONTACT_DISTANCE_M
"""Heights [m] a move off (onto) the surface passes the contact band at, each solved on the
normal. Between two IK solutions 1 cm apart the straight joint move bends the TCP off the
normal; in the band a sideways step of 0.1 mm is a push (DESIGN §3), which drags what
lies under the footprint to its edge: a Panda touching down with its elbow folded did so
by 0.3–0.6 mm, and its collect on the chopping board (GRID, seed 2) ended at 0 %. Steps
a quarter as long bend it a sixteenth as much."""
NORMAL_SPLITS = 2
"""Times a step of the normal line that IK cannot make is halved before giving up."""
NORMAL_TOLERANCE_M = 0.01
"""How far [m] a straight joint move off the surface may take the TCP from the normal."""


def normal_line(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q_from: np.ndarray,
    xy: np.ndarray,
    yaw: float,
    heights: np.ndarray,
    turn: float = 0.0,
    start: float = 0.0,
    tilt: np.ndarray | None = None,
    checked: bool = True,
) -> list[np.ndarray] | None:
    """Configurations moving the TCP along the surface normal over ``xy`` through ``heights``.

    ``q_from`` is at height ``start`` [m] with footprint yaw ``yaw``. Above the first height the
    yaw turns by ``turn`` [rad] in proportion to the height (clear of the surface the
    tool may turn; the first step is a pure lift). ``tilt`` (3×3, TCP frame) turns the
    tool at every height, the first included (a retract that leans the tool). From the
    surface (``start`` 0) the move first passes the contact band at
    :data:`BAND_HEIGHTS_M`. A step
    IK cannot make within :data:`NORMAL_STEP_RAD` (it stalls at a joint limit, or
    jumps) is halved, up to :data:`NORMAL_SPLITS` times. None if it still fails or
    anything collides; without ``checked``, collisions are left to :func:`line_free`
    (the same checks, for a line that may never be used).
    """
    first = float(heights[0]) if len(heights) else 0.0
    rise = float(heights[-1]) - first if len(heights) else 0.0
    if start <= 0.0 and len(heights):
        # through the contact band in short steps, each solved on the normal
        below = np.less(BAND_HEIGHTS_M, first - 1e-9)
        heights = np.concatenate([BAND_HEIGHTS_M[below], heights])

    def pose(height: float) -> np.ndarray:
        share = 1.0 if rise <= 0.0 else min(max((height - first) / rise, 0.0), 1.0)
        target = tcp_target(surface, xy, yaw + turn * share, height)
        if tilt is not None:
            target[:3, :3] = target[:3, :3] @ tilt
        return target

    path: list[np.ndarray] = []
    q, previous = q_from, float(start)
    for height in heights:
        reached = _normal_step(ctx, allowed, q, pose, previous, float(height), checked)
        if reached is None:
            return None
        path += reached
        q, previous = reached[-1], float(height)
    return path


def line_free(
    ctx: MotionContext, allowed: frozenset[str], q_from: np.ndarray, path: list[np.ndarray]
) -> bool:
    """Whether a line :func:`normal_line` built from ``q_from`` without ``checked`` passes
    the collision checks it would have made: each point, and each move onto it."""
    return all(
        ctx.free(q, allowed) and ctx.segment_free(q_prev, q, allowed)
        for q_prev, q in zip([q_from, *path[:-1]], path, strict=True)
    )


def _normal_step(
    ctx: MotionContext,
    allowed: frozenset[str],
    q: np.ndarray,
    pose: Callable[[float], np.ndarray],
    low: float,
    high: float,
    checked: bool = True,
    splits: int = NORMAL_SPLITS,
) -> list[np.ndarray] | None:
    """The configurations from height ``low`` (at ``q``) to ``high``, halving on failure;
    collision-checked (the tool may touch ``allowed``) when ``checked``."""
    result = ctx.ik(pose(high), q)
    if result.success and max_joint_distance(q, result.q) <= NORMAL_STEP_RAD:
        if not checked or (ctx.free(result.q, allowed) and ctx.segment_free(q, result.q, allowed)):
            return [np.array(result.q)]
        return None  # a collision: halving the step does not move the obstacle
    if splits == 0:
        return None
    middle = 0.5 * (low + high)
    first = _normal_step(ctx, allowed, q, pose, low, middle, checked, splits - 1)
    if first is None:
        return None
    rest = _normal_step(ctx, allowed, first[-1], pose, middle, high, checked, splits - 1)
    return None if rest is None else first + rest


def stays_on_normal(
    ctx: MotionContext, surface: Surface, q_from: np.ndarray, q_to: np.ndarray, xy: np.ndarray
) -> bool:
    """Whether the straight joint move keeps the TCP within :data:`NORMAL_TOLERANCE_M` of
    the normal over ``xy`` and never below the surface (checked at ≤ FREE_STEP).

    Within contact distance of the surface the TCP counts as in contact, and validation
    measures its distance from the node itself: there that distance is held to the
    tolerance too."""
    n = max(1, int(np.ceil(max_joint_distance(q_from, q_to) / FREE_STEP)))
    for t in np.arange(1, n + 1) / n:
        tcp = ctx.robot.tcp_pose(q_from + (q_to - q_from) * t)[:3, 3]
        local = surface.to_surface(tcp[None, :])[0]
        off = float(np.linalg.norm(local[:2] - xy))
        if off > NORMAL_TOLERANCE_M or local[2] < -1e-3:
            return False
        if local[2] <= CONTACT_DISTANCE_M and math.hypot(off, local[2]) > NORMAL_TOLERANCE_M:
            return False
    return True


def retract_heights() -> np.ndarray:
    """Heights [m] of a retract, 1 cm apart up to :data:`RETRACT_M`."""
    n = int(round(RETRACT_M / CONTACT_STEP_M))
    return np.arange(1, n + 1) * (RETRACT_M / n)


Clearance = Callable[[np.ndarray], bool]
"""Whether a configuration off the surface keeps the tool out of contact (:func:`clear_of`)."""


def clear_of(ctx: MotionContext, surfaces: Sequence[Surface]) -> Clearance:
    """Whether a configuration keeps the TCP out of contact with every one of ``surfaces``.

    Contact is geometric (DESIGN §3): the TCP within 5 mm of a surface's plane,
    facing it, within the surface's reach of its bounds. A transit point that passes
    through a plane so (just beside the surface, e.g. under a windshield's lower
    edge) would be a contact point of the trajectory, far from anything it could
    follow, and validation rejects it.
    """

    def clear(q: np.ndarray) -> bool:
        pose = ctx.robot.tcp_pose(q)
        return not in_contact_with_any(pose[None, :3, 3], pose[None, :3, 2], surfaces)[0]

    return clear


def path_clear(clear: Clearance | None, q_from: np.ndarray, q_to: np.ndarray) -> bool:
    """Whether the points the path stores for the straight move q_from → q_to (its fill
    and ``q_to``) all pass ``clear``."""
    if clear is None:
        return True
    return all(clear(q) for q in straight_fill(q_from, q_to)) and clear(np.asarray(q_to))


RRT_FAILURES_PER_START = 3
"""RRT-Connect searches that may fail from one start without its tree growing at all;
then none is tried from it.

Such a start is boxed in: e.g. a tool left on the surface, its arm folded at its joint
limits, where every step out of it collides; every search fails whatever the goal.
Each failed search costs its whole iteration budget (about a second on TIAGo), and an
action tries a transit for every yaw and IK solution of every node after it. A search
whose start tree grew failed for another reason (the goal may be the boxed-in end) and
is not counted."""


def transit(
    ctx: MotionContext, q_from: np.ndarray, q_to: np.ndarray, clear: Clearance | None = None
) -> list[np.ndarray] | None:
    """A collision-free joint-space path from ``q_from`` to ``q_to`` (``q_from`` excluded).

    The straight move when it is free, else a joint-space RRT-Connect over the
    joints IK may move (unless :data:`RRT_FAILURES_PER_START` searches from
    ``q_from``, with the tool now held, have failed without a free step out of it,
    counted in ``ctx.failed_from``); every
    straight piece is checked as validation checks it, and each point the path
    stores passes ``clear`` (if given).
    """
    if clear is not None and not clear(np.asarray(q_to)):
        return None  # the planner's roots are not checked: no path can end there
    if ctx.segment_free(q_from, q_to) and path_clear(clear, q_from, q_to):
        return [np.array(q_to)]
    # the collision model is the held tool's: a start boxed in with one tool may not be
    # with another
    start = (id(ctx.collision), np.asarray(q_from, dtype=float).tobytes())
    if ctx.failed_from.get(start, 0) >= RRT_FAILURES_PER_START:
        return None
    ctx.stats.rrt_transits += 1

    def free(a: np.ndarray, b: np.ndarray) -> bool:
        return ctx.free(b) and ctx.segment_free(a, b) and path_clear(clear, a, b)

    search = rrt_connect(ctx.robot, q_from, q_to, ctx.movable, free, ctx.rng)
    if search.path is None and search.grown == 0:
        ctx.failed_from[start] = ctx.failed_from.get(start, 0) + 1
        if ctx.failed_from[start] == RRT_FAILURES_PER_START:
            log.warning(
                "%d transit searches found no free step out of one configuration: no more "
                "are tried from it",
                RRT_FAILURES_PER_START,
            )
    return None if search.path is None else [np.array(q) for q in search.path[1:]]


BLEND_FRACTION = 1.0 / 3.0
"""Control points of a blend curve lie this fraction of the move's joint-space length
beyond its ends, along the retract and approach directions."""


def blend_curve(
    ctx: MotionContext,
    q_before: np.ndarray | None,
    q_from: np.ndarray,
    q_to: np.ndarray,
    q_after: np.ndarray,
) -> list[np.ndarray] | None:
    """The cubic Bézier curve in joint space from ``q_from`` to ``q_to`` (``q_from`` excluded)
    whose ends carry on the moves ``q_before`` → ``q_from`` and ``q_to`` → ``q_after``:
    a transit that carries the retract's motion on into the approach's.

    The retract (ending ``q_before`` → ``q_from``) and the approach (starting
    ``q_to`` → ``q_after``) are moves along the surface normal. Joined by a straight
    transit, the path has a corner at each end, where the robot must come (nearly) to
    rest; the curve leaves along the one and arrives along the other, so the time law
    may keep moving through both ends. With ``q_before`` None (no retract before it,
    e.g. the first approach) the curve leaves ``q_from`` from rest and only its arrival
    is carried on. Sampled at ≤ :data:`~wipecli.motion.joint_path.FREE_STEP`; None when
    it leaves the joint limits. Nothing is collision-checked here (:func:`curve_free`
    does that).
    """
    q_from, q_to = np.asarray(q_from, dtype=float), np.asarray(q_to, dtype=float)
    # from rest (no retract before it): a zero tangent, so the first control point is q_from
    leave = (
        np.zeros_like(q_from)
        if q_before is None
        else _unit(q_from - np.asarray(q_before, dtype=float))
    )
    arrive = _unit(np.asarray(q_after, dtype=float) - q_to)
    reach = BLEND_FRACTION * float(np.linalg.norm(q_to - q_from))
    if leave is None or arrive is None or reach <= 0.0:
        return None
    c1, c2 = q_from + reach * leave, q_to - reach * arrive
    # |B'(t)| ≤ 3 · the longest leg of the control polygon, so n samples at equal t are
    # at most that / n apart
    longest = max(reach, float(np.linalg.norm(c2 - c1)))
    n = max(2, int(np.ceil(3.0 * longest / FREE_STEP)))
    t = (np.arange(1, n + 1) / n)[:, None]
    curve = (
        (1 - t) ** 3 * q_from + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t**2 * c2 + t**3 * q_to
    )
    curve[-1] = q_to
    if not ctx.robot.within_limits(curve):
        return None
    return [np.array(q) for q in curve]


def curve_free(
    ctx: MotionContext, q_from: np.ndarray, curve: Sequence[np.ndarray], clear: Clearance | None
) -> bool:
    """Whether the path from ``q_from`` through ``curve`` is collision-free as validation
    checks it (each point and each straight step between them) and every point the path
    stores passes ``clear`` (if given)."""
    previous = q_from
    for q in curve:
        if not ctx.free(q) or not ctx.segment_free(previous, q):
            return False
        if not path_clear(clear, previous, q):
            return False
        previous = q
    return True


def _unit(v: np.ndarray) -> np.ndarray | None:
    norm = float(np.linalg.norm(v))
    return None if norm < 1e-9 else v / norm
