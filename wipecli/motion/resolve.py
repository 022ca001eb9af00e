"""Whole-body resolution of an action's SDG into joint motion (Sec. 5.1, DESIGN §1 stage 7).

Branches are resolved in the SDG's order (collect and skim leaf → root). Each
branch is held in its default yaws or their twins, as
:mod:`~wipecli.motion.yaw_sequence` chooses over the branches ahead. For each
branch the first node is solved by IK from the current configuration (or
in the IK solution a look-ahead along the branch prefers,
:mod:`~wipecli.motion.look_ahead`), the tool approaches it along the surface
normal, every edge is followed with
Algorithm 1 (:func:`~wipecli.motion.path_following.follow_edge`), and the tool
retracts. A node without any IK solution is abandoned; an edge no method can
follow splits the branch (lift off, transit, approach again).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from wipecli.collision.model import Contact
from wipecli.motion.action_motion import ActionMotion
from wipecli.motion.branch_change import BranchChange, LiftOff, fastest_change
from wipecli.motion.context import MotionContext
from wipecli.motion.joint_path import JointPathBuilder
from wipecli.motion.kinematics import max_joint_distance
from wipecli.motion.look_ahead import BranchesAhead, posture_cost_s, touch_down_solution
from wipecli.motion.path_following import EdgePoses, follow_edge, nearest_turn, tcp_target
from wipecli.motion.transit import (
    NORMAL_STEP_RAD,
    Clearance,
    clear_of,
    normal_line,
    retract_heights,
    stays_on_normal,
    transit,
)
from wipecli.motion.yaw_reference import branch_twin
from wipecli.motion.yaw_sequence import twin_choices
from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Sdg
from wipecli.sdg.sweep_rule import sweeps_keep_on
from wipecli.spatial import rpy_to_matrix
from wipecli.toolpath.ideal import RETRACT_M, branch_waypoints, branch_yaws

log = logging.getLogger(__name__)

SLANT_M = 0.008
"""How far [m] the first centimetre of a slanted retract may lean off the normal."""
SLANT_DIRECTIONS = 8
"""Directions tried for a slanted retract."""
LIFT_OFF_M = 0.005
"""How far [m] from where it lifts off a transit that leaves from the surface may touch
it: half the 1 cm that validation allows such points from their node."""
TILT_STEP_RAD = np.radians(5.0)
"""Steps of the tool's tilt in a retract that cannot keep it level."""
MAX_TILT_RAD = np.radians(30.0)
"""Largest tilt of such a retract."""
TILT_DIRECTIONS = 8
"""Axes in the surface plane the tool is tilted about."""
SEARCH_YAWS = 4
"""Yaws, spread over the free DOF, at which a node no warm start reaches is searched
with several distinct IK solutions before it is abandoned."""
SAME_RECTANGLE_RAD = 1e-3
"""An offset within this of a multiple of π turns the footprint into the path's own
rectangle: the offsets are whole steps of the task's ``free_dof`` (12 steps of
0.26179939 make π to 3e-8, of 0.2618 to 7e-6), and a milliradian moves the sponge's
corners by 0.05 mm."""
HORIZON = 3
"""Branches, the next one included, over which :func:`~wipecli.motion.yaw_sequence.twin_choices`
weighs the next branch's twin. Measured on the chopping board (collect and skim, 3
strategies, seeds 0..4, TIAGo and Panda): 2, 3 and 5 give execution times within 0.4 s
of each other per cell; the search grows with it."""


@dataclass
class _Run:
    """The contact run being built: configurations and the SDG points they follow."""

    configurations: list[np.ndarray] = field(default_factory=list)
    refs: list[np.ndarray] = field(default_factory=list)
    yaw: float = 0.0
    xy: np.ndarray | None = None
    marks: list[tuple[int, int, float, np.ndarray]] = field(default_factory=list)
    """Per node the run has reached: its place in the branch, the number of
    configurations up to it, and the yaw and point there (where a lift-off may cut
    the run back to)."""
    first_reached: set[int] = field(default_factory=set)
    """The nodes this run reached first (no earlier run had)."""


class ActionResolver:
    """Resolves the branches of one wiping action into a :class:`JointPathBuilder`."""

    def __init__(
        self,
        ctx: MotionContext,
        builder: JointPathBuilder,
        surface: Surface,
        offsets: np.ndarray,
        footprint: tuple[float, float],
        labels: dict[str, str],
        yaw: float,
        keep_short: bool = False,
        clear: Clearance | None = None,
        exits: tuple[str, ...] = (),
    ) -> None:
        self.ctx = ctx
        self.builder = builder
        self.surface = surface
        self.offsets = offsets
        self.footprint = footprint
        self.labels = labels
        self.keep_short = keep_short
        self.exits = exits
        self.allowed = frozenset(surface.body)
        # transits stay out of contact with every surface the caller names (default: this one)
        self.clear = clear if clear is not None else clear_of(ctx, [surface])
        self.motion = ActionMotion(yaw=yaw)
        # where the retract the path ends with left the surface, while it may be replanned
        self._lifted: LiftOff | None = None
        # the contact of the last node a touch-down gave up although IK reached it
        self._collided: Contact | None = None
        # whether that touch-down found a collision-free IK solution it could not approach
        self._unapproached = False
        # the IK solutions that touch-down found and refused (they collide)
        self._refused: list[np.ndarray] = []
        # the collision-free ones no approach along the normal reached, with their yaws
        self._stranded: list[tuple[np.ndarray, float]] = []
        # the spots (surface frame, whole mm) a short retract was reported at, once each
        self._short_retracts: set[tuple[int, int]] = set()
        # the pushing action's branches from the one being resolved on (0 for a tour)
        self._branches_left = 0

    def resolve(self, sdg: Sdg) -> ActionMotion:
        """Resolve every branch of ``sdg`` in order."""
        every = [branch_waypoints(sdg, branch, self.footprint) for branch in sdg.branches]
        for index, (branch, points) in enumerate(zip(sdg.branches, every, strict=True)):
            self._branches_left = 0 if self.keep_short else len(every) - index
            self._branch(
                index, list(branch.node_ids), points, self._held(every[index:]),
                family=self._family(every) if index == 0 else None,
            )  # fmt: skip
        return self.motion

    def _family(self, every: list[np.ndarray]) -> BranchesAhead | None:
        """For a pushing action's first branch, the branches whose first nodes the posture
        family it touches down in must reach (:func:`touch_down_solution`); None for a tour."""
        if self.keep_short:
            return None
        return BranchesAhead(every, self.footprint[0], float(self.offsets[0]))

    def _held(self, ahead: list[np.ndarray]) -> list[float] | None:
        """The yaws the first of the branches ``ahead`` is held in: its default yaws from
        the current one or their twins, as :func:`~wipecli.motion.yaw_sequence.twin_choices`
        weighs them over :data:`HORIZON` branches; None where it makes no choice."""
        a = self.footprint[0]
        own: list[list[float]] = []
        yaw = self.motion.yaw
        for points in ahead[:HORIZON]:
            # each branch's own yaws as from where the one before ends (a labelling: the
            # twins, turned by π, are the other choice)
            own.append(branch_yaws(points, a, yaw, self.keep_short))
            yaw = own[-1][-1] if own[-1] else yaw
        if not own[0]:
            return None
        twins = twin_choices(
            self.ctx, self.surface, list(zip(ahead[:HORIZON], own, strict=True)), self.builder.last
        )
        if twins is None:
            return None
        return [y + math.pi for y in own[0]] if twins[0] else own[0]

    def _branch(
        self,
        index: int,
        node_ids: list[int],
        points: np.ndarray,
        held: list[float] | None = None,
        family: BranchesAhead | None = None,
    ) -> None:
        """Resolve one branch, held in the yaws ``held`` (one per edge [rad]); with
        ``held`` None, in its default yaws or their twins by
        :func:`~wipecli.motion.yaw_reference.branch_twin`. ``family``: for a pushing
        action's first branch, its branches, whose retracts and approaches the posture it
        touches down in sets and whose first nodes it must reach
        (:func:`touch_down_solution`)."""
        a, b = self.footprint
        if held is None:
            yaws = branch_yaws(points, a, self.motion.yaw, self.keep_short)
            yaws = branch_twin(self.ctx, self.surface, points, yaws, self.builder.last)
        else:
            yaws = list(held)
        i = 0
        while i < len(node_ids):
            run = self._look_ahead(points, yaws, family) if i == 0 else None
            if run is None:
                run = self._touch_down(points[i], yaws[i] if i < len(yaws) else self.motion.yaw)
            if run is None:
                self.motion.abandoned.add(node_ids[i])
                if self._unapproached:
                    self.motion.unapproached.add(node_ids[i])
                elif self._collided is not None:
                    self.motion.collided[node_ids[i]] = self._collided
                i += 1
                continue
            self._reached(run, i, node_ids[i])
            if (
                self.keep_short
                and i < len(yaws)
                and abs(nearest_turn(run.yaw, yaws[i]) - run.yaw) > 1e-9
            ):
                # absorbing came down at an alternative yaw: keep it where the rule allows
                yaws[i:] = branch_yaws(points[i:], a, run.yaw, self.keep_short, first_default=False)
            q = run.configurations[-1]
            while i < len(node_ids) - 1:
                solution = follow_edge(
                    self.ctx, self.surface, self.allowed, q, points[i], points[i + 1],
                    run.yaw, nearest_turn(run.yaw, yaws[i]), self.offsets,
                    self._keeps_on(points[i], points[i + 1], yaws[i]),
                )  # fmt: skip
                if solution is not None and solution.reconnect:
                    # the global method found the edge only from another IK branch:
                    # lift off, and approach its first configuration again
                    self._lift_off(run, index, node_ids)
                    first = solution.configurations[0]
                    run = self._approach(first, points[i], float(solution.poses.yaw[0]))
                    if run is not None:
                        self._reached(run, i, node_ids[i])
                    poses = EdgePoses(solution.poses.xy[1:], solution.poses.yaw[1:])
                    solution = None if run is None else replace(
                        solution, configurations=solution.configurations[1:], poses=poses,
                        reconnect=False,
                    )  # fmt: skip
                if solution is None:
                    break
                run.configurations += solution.configurations
                run.refs += [self._world(p) for p in solution.poses.xy]
                run.yaw = solution.end_yaw
                run.xy = points[i + 1]
                q = run.configurations[-1]
                i += 1
                self._reached(run, i, node_ids[i])
            if run is not None:
                self._lift_off(run, index, node_ids)
            if i < len(node_ids) - 1:
                self.motion.unswept_edges.append((node_ids[i], node_ids[i + 1]))
                self.ctx.stats.split_edges += 1
            i += 1

    def _keeps_on(self, a: np.ndarray, b: np.ndarray, yaw: float) -> Callable[[float], bool] | None:
        """For a push, whether sweeping a → b at a free-DOF offset from ``yaw`` keeps the
        medium on the surface (or lets it out by one of ``exits``): the sweep rule of
        the SDG's trees for the footprint turned by the offset; None when absorbing."""
        if self.keep_short or np.linalg.norm(b - a) < 1e-9:
            return None
        # the footprint's turn from the default yaw at offset 0 (a kept yaw's, or 0)
        along = math.atan2(float(b[1] - a[1]), float(b[0] - a[0]))
        turn = yaw - along - math.pi / 2.0

        def keeps_on(offset: float) -> bool:
            if abs(math.remainder(offset, math.pi)) < SAME_RECTANGLE_RAD:
                return True  # the path's own yaw or its twin: the same rectangle
            verdict = sweeps_keep_on(
                a[None, :], b[None, :], self.surface.size, self.footprint, self.exits,
                turn + offset,
            )  # fmt: skip
            return bool(verdict[0])

        return keeps_on

    def _world(self, xy: np.ndarray) -> np.ndarray:
        return self.surface.to_world(np.asarray(xy)[None, :])[0]

    def _out_of_reach(self, q: np.ndarray, xy: np.ndarray) -> bool:
        """Whether no IK solution from ``q`` touches the surface at ``xy`` at any yaw."""
        return self.ctx.out_of_reach(q, self._world(xy), self.surface.normal)

    def _look_ahead(
        self, points: np.ndarray, yaws: list[float], family: BranchesAhead | None = None
    ) -> _Run | None:
        """Touch the branch down in the IK solution the look-ahead prefers to the warm
        start's (:mod:`~wipecli.motion.look_ahead`; ``family`` as its ``ahead``, and its
        ``branches`` their number); None to leave it to :meth:`_touch_down`."""
        if len(points) < 2 or self._out_of_reach(self.builder.last, points[0]):
            return None
        # the first yaw Algorithm 1 tries: the default, or the free DOF's nearest to it
        first = [y + float(self.offsets[0]) for y in yaws]
        yaw = nearest_turn(self.motion.yaw, first[0])
        q = touch_down_solution(
            self.ctx, self.surface, self.allowed, self.builder.last, points, first, yaw,
            tour=self.keep_short, branches=0 if family is None else len(family.points),
            ahead=family, left=self._branches_left,
            change_s=lambda q_contact: self._change_s(q_contact, points[0], yaw),
        )  # fmt: skip
        return None if q is None else self._approach(q, points[0], yaw)

    def _touch_down(self, xy: np.ndarray, yaw_default: float) -> _Run | None:
        """Solve a node in contact (free-DOF alternatives in ``offsets``' order) and approach it.

        The default yaw is tried warm-started from the current configuration and
        then with several distinct IK solutions; the alternatives are tried
        warm-started; only when none works are distinct solutions searched for
        :data:`SEARCH_YAWS` more yaws spread over the free DOF (a yaw is skipped when
        no yaw had a warm solution and random restarts find none at it either: out
        of reach there), and then, for a node some yaw reached, at every other yaw.
        None when no IK solution can be approached: the node is abandoned (why is left in
        ``_collided`` and ``_unapproached``).
        """
        start = self.builder.last
        self._collided = None
        self._unapproached = False
        self._refused = []
        self._stranded = []
        if self._out_of_reach(start, xy):
            return None
        yaws = [nearest_turn(self.motion.yaw, yaw_default + offset) for offset in self.offsets]
        searched = list(range(0, len(yaws), max(1, len(yaws) // SEARCH_YAWS)))
        warm: list[np.ndarray | None] = []
        for k, yaw in enumerate(yaws):
            result = self.ctx.ik(tcp_target(self.surface, xy, yaw), start)
            warm.append(np.array(result.q) if result.success else None)
            if result.success and self.ctx.free(result.q, self.allowed):
                run = self._approach(np.array(result.q), xy, yaw)
                if run is not None:
                    return run
                self._unapproached = True
            if k == 0 and (run := self._search(xy, yaw, start, warm[0])) is not None:
                return run
        reached = any(q is not None for q in warm)
        for k in searched[1:]:
            target = tcp_target(self.surface, xy, yaws[k])
            if not reached:
                cold = self.ctx.ik_cold(target, start, restarts=2)
                if not cold.success:
                    continue  # neither warm nor from random starts: not at this yaw
                if self.ctx.collision.check(cold.q, allowed=self.allowed):
                    self._refused.append(np.array(cold.q))  # why, if nothing works
            if (run := self._search(xy, yaws[k], start, warm[k])) is not None:
                return run
        if reached:
            # within reach at some yaw: Algorithm 1 abandons a node only when no IK
            # solution exists, so search the yaws left out above before giving up
            for k in range(1, len(yaws)):
                if k in searched:
                    continue
                if (run := self._search(xy, yaws[k], start, warm[k])) is not None:
                    return run
        for q_contact, yaw in self._stranded:
            # no approach along the normal at any yaw: come down the way a retract that
            # cannot go straight up rises (windshield node 30: no normal line rose)
            if (run := self._approach_as_retract(q_contact, xy, yaw)) is not None:
                return run
        for q in (q for q in [*warm, *self._refused] if q is not None):
            contacts = self.ctx.collision.check(q, allowed=self.allowed)
            if contacts:  # what the report says of the node: IK reached it, in collision
                self._collided = contacts[0]
                break
        return None

    def _search(
        self, xy: np.ndarray, yaw: float, start: np.ndarray, tried: np.ndarray | None
    ) -> _Run | None:
        """Approach ``xy`` at ``yaw`` through a collision-free IK solution other than
        ``tried`` (the warm start's, when it had one), or None.

        Such a solution is mostly another posture family, which the branches after this
        one keep through their warm starts. Of the distinct solutions found, the one
        predicted to cost least is approached first (:func:`posture_cost_s`: the move
        there, and the retracts and approaches of the branches left), as the action's
        first branch chooses its family. Taking the first one found instead, the Panda's
        collect and skim on the chopping board (30 plans, the same performance) ran
        1137.9 s in all against 1072.1 s (seeds 0..4), 1101.9 against 1076.5 s under
        another motion seed, 1116.6 against 1065.9 s (seeds 5..9); TIAGo's 30 did not
        change.
        """
        target = tcp_target(self.surface, xy, yaw)
        found = self.ctx.free_solutions(
            target, start, self.allowed, exclude=tried, rejected=self._refused
        )
        found.sort(key=lambda q: posture_cost_s(self.ctx, start, q, self._branches_left))
        for q_contact in found:
            run = self._approach(q_contact, xy, yaw)
            if run is not None:
                return run
            self._unapproached = True
        return None

    def _approach(self, q_contact: np.ndarray, xy: np.ndarray, yaw: float) -> _Run | None:
        """Transit above ``q_contact`` and approach it along the normal, the retract before
        and the approach turning the tool as the fastest move does
        (:func:`~wipecli.motion.branch_change.fastest_change`); None if impossible."""
        change = self._fastest_change(self.builder.arrival(), q_contact, xy, yaw)
        if change is None:
            self._stranded.append((np.array(q_contact), yaw))
            return None
        if change.retract is not None:
            self.builder.replace_last("retract", change.retract, **self.labels)
        self.builder.add("transit", change.transit, **self.labels)
        self.builder.add("approach", change.approach[1:], **self.labels)
        return self._touching(q_contact, xy, yaw)

    def _fastest_change(
        self, arrival: list[np.ndarray], q_contact: np.ndarray, xy: np.ndarray, yaw: float
    ) -> BranchChange | None:
        """The move from where the path ends (``arrival``) onto ``q_contact``, at footprint
        yaw ``yaw`` over ``xy`` (:func:`~wipecli.motion.branch_change.fastest_change`)."""
        lift_off = self._lifted
        if lift_off is not None and not (
            len(arrival) > 1 and np.array_equal(lift_off.retract[-1], arrival[-1])
        ):
            lift_off = None  # not the move the path ends with
        return fastest_change(
            self.ctx, self.surface, lift_off, arrival, self.motion.yaw, q_contact, xy, yaw,
            self._transit_clearance,
        )  # fmt: skip

    def _change_s(self, q_contact: np.ndarray, xy: np.ndarray, yaw: float) -> float | None:
        """The seconds of the move :meth:`_approach` would make onto ``q_contact``; None
        where it has none."""
        arrival = self.builder.arrival()
        change = self._fastest_change(arrival, q_contact, xy, yaw)
        return None if change is None else change.seconds(self.ctx, arrival, q_contact)

    def _approach_as_retract(
        self, q_contact: np.ndarray, xy: np.ndarray, yaw: float
    ) -> _Run | None:
        """Transit to the top of the path a retract from ``q_contact`` would rise by
        (:meth:`_retract`: a fresh top, slanted or tilted) and come down it, for a
        contact configuration no approach along the normal reaches; None if impossible.
        The approach owns its top, so the move from there onto the surface, which
        passes the contact band, is the approach's, not the transit's."""
        up, _ = self._retract(q_contact, xy, yaw)
        if not up:
            return None
        approach = up[::-1]
        start = self.builder.last
        path = transit(self.ctx, start, approach[0], self._transit_clearance(start))
        if path is None:
            return None
        self.builder.add("transit", path[:-1], **self.labels)
        self.builder.add("approach", approach, **self.labels)
        return self._touching(q_contact, xy, yaw)

    def _touching(self, q_contact: np.ndarray, xy: np.ndarray, yaw: float) -> _Run:
        """The contact run that an approach onto ``q_contact`` (over ``xy``, at ``yaw``)
        starts."""
        self._lifted = None
        self.motion.yaw = yaw
        return _Run([q_contact], [self._world(xy)], yaw, np.asarray(xy))

    def _transit_clearance(self, q_from: np.ndarray) -> Clearance:
        """What each stored point of a transit from ``q_from`` must pass.

        Out of contact with every surface — except, for a transit that leaves from the
        surface itself (no retract was possible), the points still within
        :data:`LIFT_OFF_M` of where it lifts off: validation holds those to that node.
        """
        if self.clear(q_from):
            return self.clear
        lift_off = self.ctx.robot.tcp_pose(q_from)[:3, 3]

        def clear(q: np.ndarray) -> bool:
            near = np.linalg.norm(self.ctx.robot.tcp_pose(q)[:3, 3] - lift_off) <= LIFT_OFF_M
            return bool(near) or self.clear(q)

        return clear

    def _reached(self, run: _Run, position: int, node: int) -> None:
        """Record that ``run`` has reached ``node``, the branch's ``position``-th."""
        if node not in self.motion.reached:
            run.first_reached.add(node)
            self.motion.reached.add(node)
        run.marks.append((position, len(run.configurations), run.yaw, np.asarray(run.xy)))

    def _lift_off(self, run: _Run, branch: int, node_ids: list[int]) -> None:
        """Add the contact run and retract from its last pose.

        Where the arm cannot rise from the run's end, the run is cut back to the last
        node it can rise from: left on the surface there, the arm may be boxed in,
        and every transit after it would fail (the windshield, collect KDE, seed 0:
        59 of the 65 nodes of the last 10 branches were abandoned; 41.5 % instead of
        15.0 % with the cut). The edges after that node count as
        unswept, and the nodes only this run reached as not reached.
        """
        keep, yaw, xy = len(run.configurations), run.yaw, np.asarray(run.xy)
        up, turned = self._retract(run.configurations[-1], xy, yaw)
        if up is None:
            for position, count, mark_yaw, mark_xy in reversed(run.marks[:-1]):
                up, turned = self._retract(run.configurations[count - 1], mark_xy, mark_yaw)
                if up is None:
                    continue
                xy = np.asarray(mark_xy)
                log.warning(
                    "branch %d: the arm cannot rise from where it ends; it lifts off %d "
                    "node(s) earlier", branch, run.marks[-1][0] - position,
                )  # fmt: skip
                self._cut(run, position, node_ids)
                keep, yaw = count, mark_yaw
                break
        self.builder.add(
            "contact", run.configurations[:keep], run.refs[:keep], branch=branch, **self.labels
        )
        if up is None:
            log.warning("no retract from branch %d; the transit leaves from the surface", branch)
        else:
            self.builder.add("retract", up, **self.labels)
            if turned is not None:
                self._lifted = LiftOff(run.configurations[keep - 1], xy, yaw, up)
        self.motion.yaw = yaw + (turned or 0.0)

    def _cut(self, run: _Run, position: int, node_ids: list[int]) -> None:
        """Leave unswept the edges of ``run`` after the branch's ``position``-th node."""
        last = run.marks[-1][0]
        for p in range(position, last):
            self.motion.unswept_edges.append((node_ids[p], node_ids[p + 1]))
            self.motion.cut_edges.append((node_ids[p], node_ids[p + 1]))
            self.ctx.stats.split_edges += 1
            if node_ids[p + 1] in run.first_reached:
                self.motion.reached.discard(node_ids[p + 1])

    def _retract(
        self, last: np.ndarray, xy: np.ndarray, yaw: float
    ) -> tuple[list[np.ndarray] | None, float | None]:
        """The retract from ``last`` (TCP on the surface at ``xy``, ``yaw``) and the turn
        it makes on the way up [rad]; None if the arm cannot rise there. The turn is None
        for a retract that is no move along the normal (a fresh top, slanted or tilted):
        none other may replace it."""
        for offset in sorted(self.offsets, key=abs):
            # straight up, else turning the tool on the way (it is off the surface then),
            # the least turn first
            up = normal_line(
                self.ctx, self.surface, frozenset(), last, xy, yaw, retract_heights(),
                turn=float(offset),
            )  # fmt: skip
            if up is not None:
                return up, float(offset)

        # the IK along the normal got stuck: lift straight to a fresh solution on top,
        # one the straight move reaches along the normal (a far IK branch would drag
        # the tool across the surface)
        def lifts(q: np.ndarray) -> bool:
            return stays_on_normal(self.ctx, self.surface, last, q, xy) and self.ctx.segment_free(
                last, q, self.allowed
            )

        target = tcp_target(self.surface, xy, yaw, RETRACT_M)
        top = self.ctx.ik_free(target, last, accept=lifts)
        if top is not None:
            return [top], None
        slanted = self._slanted_retract(last, xy, yaw)
        spot = (round(1e3 * float(xy[0])), round(1e3 * float(xy[1])))
        if slanted is not None and len(slanted) == 1 and spot not in self._short_retracts:
            self._short_retracts.add(spot)  # retracts there are often planned again
            log.warning(
                "the arm cannot rise further than %.0f mm from (%.3f, %.3f) m on '%s' (in its "
                "frame): a short retract",
                1e3 * float(retract_heights()[0]),
                float(xy[0]),
                float(xy[1]),
                self.surface.name,
            )
        return (slanted or self._tilted_retract(last, xy, yaw)), None

    def _tilted_retract(
        self, last: np.ndarray, xy: np.ndarray, yaw: float
    ) -> list[np.ndarray] | None:
        """A retract along the normal that tilts the tool off level as it rises.

        With two joints at their limits an arm may be unable to rise keeping the
        tool level (TIAGo's elbow and wrist folded over the near edge of a low
        table, its torso held still while wiping), yet rise once the tool may lean,
        the more the higher it gets. About each of :data:`TILT_DIRECTIONS` axes in
        the surface plane in turn, every height of the retract is reached at the
        smallest tilt, in steps of :data:`TILT_STEP_RAD` up to :data:`MAX_TILT_RAD`,
        no smaller than the last height's. The tilt is a turn about the TCP and every
        step, the first one too, is collision-checked with no allowance, so the
        sponge's edges stay off the surface. None if no direction reaches the top.
        """
        heights = retract_heights()
        tilts = np.arange(0.0, MAX_TILT_RAD + 1e-9, TILT_STEP_RAD)
        for angle in np.arange(TILT_DIRECTIONS) * (2.0 * np.pi / TILT_DIRECTIONS):
            # turns by each tilt about the TCP-frame axis (cos angle, sin angle, 0)
            about = rpy_to_matrix((0.0, 0.0, float(angle)))
            turns = [about @ rpy_to_matrix((float(t), 0.0, 0.0)) @ about.T for t in tilts]
            path: list[np.ndarray] = []
            q, level, below = last, 0, 0.0
            for height in heights:
                up = None
                for k in range(level, len(turns)):
                    up = normal_line(
                        self.ctx, self.surface, frozenset(), q, xy, yaw, np.array([height]),
                        start=below, tilt=turns[k],
                    )  # fmt: skip
                    if up is not None:
                        break
                if up is None:
                    break
                path += up
                q, level, below = up[-1], k, float(height)
            else:
                return path
        return None

    def _slanted_retract(
        self, last: np.ndarray, xy: np.ndarray, yaw: float
    ) -> list[np.ndarray] | None:
        """A retract whose first centimetre leans up to :data:`SLANT_M` off the normal.

        At a joint limit the arm may be unable to rise straight up (a Panda with its
        elbow folded to the limit over the board's near edge), yet able to rise while
        the TCP shifts a few millimetres sideways; from there the retract continues
        along the normal. The tool stays within 1 cm of the node it lifts off from
        while it is near the surface, the tolerance validation allows in contact.
        Where the arm cannot rise beyond that first centimetre at all, the retract
        ends there, clear of the surface, and the transit goes on from it.
        """
        first = float(retract_heights()[0])
        short: list[np.ndarray] | None = None
        for angle in np.arange(SLANT_DIRECTIONS) * (2.0 * np.pi / SLANT_DIRECTIONS):
            shifted = xy + SLANT_M * np.array([np.cos(angle), np.sin(angle)])
            result = self.ctx.ik(tcp_target(self.surface, shifted, yaw, first), last)
            if not result.success or max_joint_distance(last, result.q) > NORMAL_STEP_RAD:
                continue
            q = np.array(result.q)
            if not (
                self.ctx.free(q)
                and self.ctx.segment_free(last, q, self.allowed)
                and stays_on_normal(self.ctx, self.surface, last, q, xy)
            ):
                continue
            rest = normal_line(
                self.ctx, self.surface, frozenset(), q, shifted, yaw, retract_heights()[1:],
                start=first,
            )  # fmt: skip
            if rest is not None:
                return [q, *rest]
            short = short or [q]
        return short
