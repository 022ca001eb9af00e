"""Whole-body planning: SDGs → joint path → timed, validated trajectory (stages 6–10).

Until base placement with capability maps lands, a planar base drives from its
start to one pose chosen by a reachability heuristic (:mod:`wipecli.motion.base_placement`;
the drive, around the furniture where needed: :mod:`wipecli.motion.base_drive`) and
stands still while wiping; with actions on several surfaces, to one pose per surface
when that reaches clearly more (:func:`_share_a_pose`).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from itertools import groupby

import numpy as np

from wipecli.medium import in_contact_with_any
from wipecli.motion.action_motion import ActionMotion
from wipecli.motion.base_drive import Drive, base_q, base_speeds
from wipecli.motion.base_placement import (
    choose_base_pose,
    choose_slow_joints,
    ik_share,
    place_base,
    warn_if_staying,
    wiping_joints,
)
from wipecli.motion.base_route import RouteMap, floor_footprints
from wipecli.motion.context import MotionContext
from wipecli.motion.free_dof import yaw_offsets
from wipecli.motion.joint_path import JointPath, JointPathBuilder
from wipecli.motion.placement_value import PlacementTarget, placement_target
from wipecli.motion.resolve import ActionResolver
from wipecli.motion.transit import Clearance, clear_of, transit
from wipecli.motion.yaw_reference import reference_yaw
from wipecli.planning.reasoning import Progress, Reasoned
from wipecli.planning.setup import Setup, check_start, first_tool
from wipecli.robot.model import RobotModel
from wipecli.scene import Surface
from wipecli.symbolic import SymbolicPlan
from wipecli.task.task import Task
from wipecli.timing import TimedPath, time_in_pieces
from wipecli.toolpath.path import Segment, ToolPath
from wipecli.trajectory import Trajectory, forward_tool_path, tcp_poses
from wipecli.validation import ValidationReport, validate
from wipecli.validation.dense import AWAY_KINDS

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class WholeBody:
    """The whole-body result of a plan, before the outcome."""

    trajectory: Trajectory
    motions: tuple[ActionMotion, ...]
    stats: dict[str, int]


def resolve_whole_body(task: Task, reasoned: Reasoned, setup: Setup, say: Progress) -> WholeBody:
    """Resolve every action's SDG into one timed joint trajectory (stages 6–8)."""
    robot = setup.robot
    held = first_tool(task, reasoned.symbolic)
    ctx = MotionContext(
        robot, setup.collision[held], wiping_joints(robot), np.random.default_rng(task.seed),
        collisions=setup.collision, reach=setup.reach,
    )  # fmt: skip
    check_start(task, setup, held)
    builder = JointPathBuilder(robot.home())
    targets = [
        placement_target(
            a.surface,
            a.sdg,
            reasoned.initial[a.grounded.medium.name].xy,
            a.sphere.diameter,
            tool=a.grounded.tool.name,
        )  # fmt: skip
        for a in reasoned.actions
    ]
    # points of segments that name no surface must be out of contact with every one
    everywhere = clear_of(ctx, list(setup.scene.surfaces.values()))
    routes = None
    if robot.robot_file.base_type == "planar":
        routes = RouteMap(
            floor_footprints(setup.scene.objects.values()),
            robot.robot_file.footprint_radius_m,
            base_speeds(robot)[0],
        )
    # a base pose for each run of actions that follow one another on a surface
    runs: dict[int, list[PlacementTarget]] = {}
    surfaces = [a.surface.name for a in reasoned.actions]
    for _, run in groupby(range(len(surfaces)), key=surfaces.__getitem__):
        ids = list(run)
        runs[ids[0]] = [targets[k] for k in ids]
    drives: dict[int, Drive] = {}
    if routes is not None and len(runs) > 1:
        say("base placement")
        runs, drives = _share_a_pose(ctx, builder.last, runs, everywhere, routes)
    motions = []
    yaw = 0.0
    for i, action in enumerate(reasoned.actions):
        g = action.grounded
        ctx.collision = setup.collision[g.tool.name]
        if i in runs:
            _take_position(ctx, builder, runs[i], everywhere, routes, say, drives.get(i))
        say(f"{g.name} {g.medium.name}: whole-body path following")
        labels = {"action": g.name, "medium": g.medium.name, "surface": action.surface.name}
        nodes = action.sdg.nodes[list(action.sdg.coverage_ids)]
        yaw = reference_yaw(ctx, action.surface, nodes, builder.last, yaw)
        resolver = ActionResolver(
            ctx, builder, action.surface, yaw_offsets(g.tool),
            (float(g.tool.area_of_effect[0]), float(g.tool.area_of_effect[1])),
            labels, yaw, keep_short=g.action.effect == "absorb", clear=everywhere,
            exits=action.surface.skim_edges if g.name == "skim" else (),
        )  # fmt: skip
        motion = resolver.resolve(action.sdg)
        yaw = motion.yaw
        motions.append(motion)
    say("timing")
    path = builder.build()
    timed = time_in_pieces(path.positions, _timing_pieces(robot, path))
    trajectory = _trajectory(task, reasoned, robot, path, timed)
    return WholeBody(trajectory, tuple(motions), asdict(ctx.stats))


OWN_POSE_GAIN = 0.05
"""How much more of a run's medium [share] a pose of its own must reach than the pose
shared by all runs for the base to drive between the surfaces."""


def _share_a_pose(
    ctx: MotionContext,
    q_start: np.ndarray,
    runs: dict[int, list[PlacementTarget]],
    clear: Clearance,
    routes: RouteMap,
) -> tuple[dict[int, list[PlacementTarget]], dict[int, Drive]]:
    """Whether the runs of actions on different surfaces share one base pose.

    They do (one run of all targets, with its drive) unless, for some run, the pose
    placed for that run alone reaches a larger share of its medium by IK
    (:func:`~wipecli.motion.base_placement.ik_share`) than the shared pose does, by
    more than :data:`OWN_POSE_GAIN`: then each run gets its own pose, and the first
    run's drive from the start is the one placed here.
    """
    every = [t for run in runs.values() for t in run]
    together = choose_base_pose(ctx, every, q_start, clear, routes)
    shared = base_q(q_start, together.pose)
    first = min(runs)
    for start, run in runs.items():
        reached = ik_share(ctx, shared, run)
        if reached >= 1.0:
            continue
        alone = choose_base_pose(ctx, run, q_start, clear, routes)
        if alone.share > reached + OWN_POSE_GAIN:
            # the first run's drive from the start is this one; the others' start elsewhere
            return runs, ({first: alone.drive} if start == first else {})
    warn_if_staying(together)
    return {first: every}, {first: together.drive}


def _take_position(
    ctx: MotionContext,
    builder: JointPathBuilder,
    targets: list[PlacementTarget],
    clear: Clearance,
    routes: RouteMap | None,
    say: Progress,
    drive: Drive | None = None,
) -> None:
    """Drive a planar base to the pose for ``targets`` (with ``routes``; ``drive`` if it
    is planned already), then set the slow joints (TIAGo's torso) for them: the path's
    next segments."""
    if routes is not None:
        if drive is None:
            say("base placement")
            _, drive = place_base(ctx, targets, builder.last, clear, routes)
        for kind, configurations in drive:
            builder.add(kind, configurations)
    posture = choose_slow_joints(ctx, builder.last, targets)
    if np.array_equal(posture, builder.last):
        return
    lift = transit(ctx, builder.last, posture, clear)
    if lift is None:
        log.warning("no collision-free move of the slow joints to their wiping values: they stay")
    else:
        builder.add("transit", lift)


def _timing_pieces(robot: RobotModel, path: JointPath) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Pieces of the path with their limits (:func:`~wipecli.timing.time_in_pieces`):
    one per heading the base drives straight along, cut where it turns in place
    between two drives.

    Along a drive of heading θ, giving base_x and base_y the forward limits times
    |cos θ| and |sin θ| makes the norm of their velocity and acceleration the forward
    ones (DESIGN §2.3); base_x and base_y move nowhere else, so everything else in
    the piece keeps its limits.
    """
    v_max, a_max = np.array(robot.velocity), np.array(robot.acceleration)
    last = len(path.positions) - 1
    if robot.joint_names[:2] != ("base_x", "base_y"):
        return [(last, v_max, a_max)]
    steps = np.diff(path.positions[:, :2], axis=0)
    length = np.linalg.norm(steps, axis=1)
    pieces: list[tuple[int, np.ndarray, np.ndarray]] = []
    heading: np.ndarray | None = None
    end_of_drive = 0
    for i in np.flatnonzero(length > 1e-9).tolist():
        direction = steps[i] / length[i]
        across = 0.0 if heading is None else heading[0] * direction[1] - heading[1] * direction[0]
        if abs(across) > 1e-6:
            pieces.append((end_of_drive, *_heading_limits(v_max, a_max, heading)))
        heading = direction
        end_of_drive = i + 1
    if heading is None:
        return [(last, v_max, a_max)]
    return [*pieces, (last, *_heading_limits(v_max, a_max, heading))]


def _heading_limits(
    v_max: np.ndarray, a_max: np.ndarray, heading: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    share = np.maximum(np.abs(heading), 1e-6)
    v, a = np.array(v_max), np.array(a_max)
    v[:2] *= share
    a[:2] *= share
    return v, a


def _contact_refs(ref: np.ndarray, contact: np.ndarray, tcp: np.ndarray) -> np.ndarray:
    """The SDG point (P, 3) each point in contact follows, NaN elsewhere.

    Points of a contact run carry their own. A point that the geometry puts in
    contact outside one (the last millimetres of an approach or the first of a
    retract, where the tool is within 5 mm of the surface) follows the nearest
    contact run's end point by index: the node it lands on or lifts off from. So
    validation measures how far such a point strays from that node. Only
    without any contact run does a point follow its own TCP.
    """
    out = np.where(contact[:, None], ref, np.nan)
    known = np.flatnonzero(~np.isnan(ref[:, 0]))
    missing = np.flatnonzero(contact & np.isnan(ref[:, 0]))
    if len(missing) == 0:
        return out
    if len(known) == 0:
        out[missing] = tcp[missing]
        return out
    after = np.clip(np.searchsorted(known, missing), 0, len(known) - 1)
    before = np.clip(after - 1, 0, len(known) - 1)
    nearer = np.where(
        np.abs(known[before] - missing) <= np.abs(known[after] - missing), before, after
    )
    out[missing] = ref[known[nearer]]
    return out


def _trajectory(
    task: Task, reasoned: Reasoned, robot: RobotModel, path: JointPath, timed: TimedPath
) -> Trajectory:
    poses = tcp_poses(robot, path.positions)
    contact = segment_contact(poses, path.segments, reasoned.scene.surfaces)
    ref = _contact_refs(path.ref, contact, poses[:, :3, 3])
    return Trajectory(
        robot=robot.robot_file.name,
        task=task.name,
        goal=reasoned.symbolic.goal,
        seed=task.uniform_seed,
        joint_names=robot.joint_names,
        locked_positions=dict(robot.locked_positions),
        positions=path.positions,
        velocities=timed.velocities,
        accelerations=timed.accelerations,
        times=timed.times,
        segments=path.segments,
        tool_path=forward_tool_path(robot, path.positions, contact, ref),
    )


def segment_contact(
    poses: np.ndarray, segments: tuple[Segment, ...], surfaces: dict[str, Surface]
) -> np.ndarray:
    """Per TCP pose whether it is in contact with its segment's surface (DESIGN §3).

    The geometry decides; a point of a segment that names no surface (a base
    move), or of a transit, is in contact if it touches any surface. This is the
    rule validation checks the flags against.
    """
    everything = list(surfaces.values())
    flags = np.zeros(len(poses), dtype=bool)
    for segment in segments:
        span = slice(segment.start, segment.end + 1)
        named = surfaces.get(segment.surface) if segment.surface else None
        mine = named is not None and segment.kind not in AWAY_KINDS
        touched = [named] if mine else everything
        flags[span] = in_contact_with_any(poses[span, :3, 3], poses[span, :3, 2], touched)
    return flags


def trajectory_tool_path(robot: RobotModel, trajectory: Trajectory) -> ToolPath:
    """The TCP path of a trajectory by forward kinematics of its positions (world frame)."""
    poses = tcp_poses(robot, trajectory.positions)
    ref = np.full((len(poses), 3), np.nan)
    return ToolPath(poses[:, :3, 3].copy(), poses[:, :3, :3].copy(), ref, trajectory.segments)


ActionKey = tuple[str, str, str]
"""A wiping action as its segments label it: (action, medium, surface)."""


def validate_trajectory(
    trajectory: Trajectory, setup: Setup, task: Task, symbolic: SymbolicPlan
) -> tuple[ValidationReport, float]:
    """Stage 9 on ``trajectory``, planned for ``symbolic``: (report, time [s]).

    Each point is checked with the collision model of the tool its action holds
    (each plan step's tool for the segments labelled with it; a segment labelled by
    its action alone, as in a CSV file, takes the first such step's; a point in no
    action's segment belongs to the next action, whose tool the robot carries there,
    or after the last to the last; without any, :func:`first_tool`), and in contact
    the tool may touch only the body of the surface its segment wipes (DESIGN §3) —
    any surface's body where a segment names none.
    """
    started = time.perf_counter()
    tools = {(s.name, s.args[1], s.args[2]): s.args[0] for s in symbolic.wiping_actions}
    tool_at, bodies_at = _per_point(trajectory, setup, tools, first_tool(task, symbolic))

    def collides(q: np.ndarray, index: int, contact: bool) -> list[str]:
        allowed = bodies_at[index] if contact else frozenset()
        found = setup.collision[tool_at[index]].check(q, allowed=allowed)
        return [f"{c.a} / {c.b}" for c in found]

    report = validate(trajectory, setup.robot, collides, setup.scene.surfaces)
    return report, time.perf_counter() - started


def _per_point(
    trajectory: Trajectory, setup: Setup, tools: Mapping[ActionKey, str], default_tool: str
) -> tuple[list[str], list[frozenset[str]]]:
    """Per stored point: the tool held and the bodies the tool may touch in contact."""
    surfaces = setup.scene.surfaces
    every_body = frozenset(b for s in surfaces.values() for b in s.body)
    count = len(trajectory.positions)
    tool_at: list[str | None] = [None] * count
    bodies_at = [every_body] * count
    by_action: dict[str, str] = {}
    for (action, _, _), tool in tools.items():
        by_action.setdefault(action, tool)
    for segment in trajectory.segments:
        key = (segment.action, segment.medium, segment.surface)
        points = range(segment.start, segment.end + 1)
        # a CSV file labels segments by action only: the plan's first such action then
        tool = tools.get(key) or by_action.get(segment.action)  # type: ignore[arg-type]
        if tool is not None:
            for i in points:
                tool_at[i] = tool
        if segment.surface in surfaces:
            for i in points:
                bodies_at[i] = frozenset(surfaces[segment.surface].body)
    following = None
    for i in range(count - 1, -1, -1):  # unlabelled points carry the next action's tool
        following = tool_at[i] or following
        tool_at[i] = following
    last = next((t for t in reversed(tool_at) if t is not None), None)
    held = [t or last or default_tool for t in tool_at]
    return held, bodies_at
