"""Whole-body resolution of an action's SDG into joint motion (Sec. 5.1, DESIGN §1 stage 7).

Branches are resolved in the SDG's order (collect and skim leaf → root). Each
branch is held in its default yaws or their twins, as
:mod:`~wipecli.motion.yaw_sequence` chooses over the branches ahead. For each
branch the first node is solved by IK from the current configuration (or
in the IK solution a look-ahead along the branch prefers,
:mod:`~wipecli.motion.look_ahead`), the tool approaches it along the surface
normal, every edge is followed with
Algorithm 1 (:func:`~wipecli.motion.path_following.follow_edge`), and the tool
retracts (:mod:`~wipecli.motion.retract`). A node the warm start does not touch
down is searched for (:mod:`~wipecli.motion.node_search`) and abandoned only without
any IK solution; an edge no method can follow splits the branch (lift off, transit,
approach again).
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
from wipecli.motion.free_dof import offset_keeps_on
from wipecli.motion.joint_path import JointPathBuilder
from wipecli.motion.look_ahead import BranchesAhead, touch_down_solution
from wipecli.motion.node_search import NodeSearch
from wipecli.motion.path_following import EdgePoses, follow_edge, nearest_turn
from wipecli.motion.retract import Retracts
from wipecli.motion.transit import (
    Clearance,
    clear_of,
    transit,
)
from wipecli.motion.yaw_reference import branch_twin
from wipecli.motion.yaw_sequence import twin_choices
from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Sdg
from wipecli.toolpath.ideal import branch_waypoints, branch_yaws

log = logging.getLogger(__name__)

LIFT_OFF_M = 0.005
"""How far [m] from where it lifts off a transit that leaves from the surface may touch
it: half the 1 cm that validation allows such points from their node."""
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
        self._retracts = Retracts(ctx, surface, offsets)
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
        medium on the surface (:func:`~wipecli.motion.free_dof.offset_keeps_on`); None
        when absorbing."""
        if self.keep_short:
            return None
        return offset_keeps_on(self.surface, self.footprint, self.exits, a, b, yaw)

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
        """Solve a node in contact (free-DOF alternatives in ``offsets``' order) and approach
        it (:meth:`~wipecli.motion.node_search.NodeSearch.touch_down`). None when no IK
        solution can be approached: the node is abandoned (why is left in ``_collided``
        and ``_unapproached``)."""
        self._collided = None
        self._unapproached = False
        start = self.builder.last
        if self._out_of_reach(start, xy):
            return None
        yaws = [nearest_turn(self.motion.yaw, yaw_default + offset) for offset in self.offsets]
        search = NodeSearch(
            self.ctx, self.surface, self._approach, self._approach_as_retract, self._branches_left
        )
        run = search.touch_down(start, xy, yaws)
        self._collided, self._unapproached = search.collided, search.unapproached
        return run

    def _approach(self, q_contact: np.ndarray, xy: np.ndarray, yaw: float) -> _Run | None:
        """Transit above ``q_contact`` and approach it along the normal, the retract before
        and the approach turning the tool as the fastest move does
        (:func:`~wipecli.motion.branch_change.fastest_change`); None if impossible."""
        change = self._fastest_change(self.builder.arrival(), q_contact, xy, yaw)
        if change is None:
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
        (:meth:`~wipecli.motion.retract.Retracts.rise`: a fresh top, slanted or tilted)
        and come down it, for a contact configuration no approach along the normal
        reaches; None if impossible. The approach owns its top, so the move from there
        onto the surface, which passes the contact band, is the approach's, not the
        transit's."""
        up, _ = self._retracts.rise(q_contact, xy, yaw)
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
        up, turned = self._retracts.rise(run.configurations[-1], xy, yaw)
        if up is None:
            for position, count, mark_yaw, mark_xy in reversed(run.marks[:-1]):
                up, turned = self._retracts.rise(run.configurations[count - 1], mark_xy, mark_yaw)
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
