"""The search for a node in contact that the warm start does not touch down (Sec. 5.1, Algorithm 1).

Algorithm 1 abandons a node only when no IK solution exists for it. Where the warm
start's solution at the default yaw cannot be approached, :meth:`NodeSearch.touch_down`
tries the default yaw with several distinct IK solutions, then the free DOF's
alternatives warm-started, then distinct solutions at :data:`SEARCH_YAWS` yaws spread
over the free DOF, and, for a node some yaw reached, at every other yaw. What it
approaches last is a solution no approach along the normal reaches, down the path a
retract from it would rise by. When nothing works it says why: IK reached the node
only in collision, or reached it free of collisions where no approach could follow.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

import numpy as np

from wipecli.collision.model import Contact
from wipecli.motion.context import MotionContext
from wipecli.motion.look_ahead import posture_cost_s
from wipecli.motion.path_following import tcp_target
from wipecli.scene.surface import Surface

SEARCH_YAWS = 4
"""Yaws, spread over the free DOF, at which a node no warm start reaches is searched
with several distinct IK solutions before it is abandoned."""

Run = TypeVar("Run")
Approach = Callable[[np.ndarray, np.ndarray, float], Run | None]
"""``approach(q_contact, xy, yaw)``: the contact run that a move onto ``q_contact`` over
``xy`` at footprint yaw ``yaw`` starts, or None when no move reaches it."""


class NodeSearch(Generic[Run]):
    """The search for a node in contact; :meth:`touch_down` starts each node afresh.

    Args:
        ctx: Motion context (IK, distinct solutions, collision checks).
        surface: The surface the node is on.
        approach: Moves onto a contact configuration along the normal (a transit,
            then the approach).
        come_down: Moves onto a contact configuration no approach along the normal
            reaches, down the path its retract would rise by.
        branches_left: The pushing action's branches from this one on (0 for a tour),
            which the posture touched down in is kept for (:func:`posture_cost_s`).

    Attributes:
        collided: Where nothing works, the contact of an IK solution that reached the
            node in collision, if one did.
        unapproached: Whether a collision-free IK solution was found that no move
            reached.
    """

    def __init__(
        self,
        ctx: MotionContext,
        surface: Surface,
        approach: Approach[Run],
        come_down: Approach[Run],
        branches_left: int,
    ) -> None:
        self.ctx = ctx
        self.surface = surface
        self.allowed = frozenset(surface.body)
        self._approach_by = approach
        self._come_down = come_down
        self.branches_left = branches_left
        self.collided: Contact | None = None
        self.unapproached = False
        # the IK solutions found and refused (they collide)
        self._refused: list[np.ndarray] = []
        # the collision-free ones no approach along the normal reached, with their yaws
        self._stranded: list[tuple[np.ndarray, float]] = []

    def touch_down(self, start: np.ndarray, xy: np.ndarray, yaws: list[float]) -> Run | None:
        """Solve the node at ``xy`` in contact and approach it, trying ``yaws`` (the
        default first, then the free DOF's alternatives in their order).

        The default yaw is tried warm-started from ``start`` and then with several
        distinct IK solutions; the alternatives are tried warm-started; only when none
        works are distinct solutions searched at the other yaws of :data:`SEARCH_YAWS`
        spread evenly over ``yaws`` (the default is the first; a yaw is skipped when no
        yaw had a warm solution and random restarts find none at it either: out of reach
        there), and then, for a node some yaw reached, at every other yaw. None when no
        IK solution can be approached: the node is abandoned (why is left in
        :attr:`collided` and :attr:`unapproached`).
        """
        self.collided, self.unapproached = None, False
        self._refused, self._stranded = [], []
        searched = list(range(0, len(yaws), max(1, len(yaws) // SEARCH_YAWS)))
        warm: list[np.ndarray | None] = []
        for k, yaw in enumerate(yaws):
            result = self.ctx.ik(tcp_target(self.surface, xy, yaw), start)
            warm.append(np.array(result.q) if result.success else None)
            if result.success and self.ctx.free(result.q, self.allowed):
                run = self._approach(np.array(result.q), xy, yaw)
                if run is not None:
                    return run
                self.unapproached = True
            if k == 0 and (run := self.search(start, xy, yaw, warm[0])) is not None:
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
            if (run := self.search(start, xy, yaws[k], warm[k])) is not None:
                return run
        if reached:
            # within reach at some yaw: Algorithm 1 abandons a node only when no IK
            # solution exists, so search the yaws left out above before giving up
            for k in range(1, len(yaws)):
                if k in searched:
                    continue
                if (run := self.search(start, xy, yaws[k], warm[k])) is not None:
                    return run
        for q_contact, yaw in self._stranded:
            # no approach along the normal at any yaw: come down the way a retract that
            # cannot go straight up rises (windshield node 30: no normal line rose)
            if (run := self._come_down(q_contact, xy, yaw)) is not None:
                return run
        for q in (q for q in [*warm, *self._refused] if q is not None):
            contacts = self.ctx.collision.check(q, allowed=self.allowed)
            if contacts:  # what the report says of the node: IK reached it, in collision
                self.collided = contacts[0]
                break
        return None

    def search(
        self, start: np.ndarray, xy: np.ndarray, yaw: float, tried: np.ndarray | None
    ) -> Run | None:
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
        found.sort(key=lambda q: posture_cost_s(self.ctx, start, q, self.branches_left))
        for q_contact in found:
            run = self._approach(q_contact, xy, yaw)
            if run is not None:
                return run
            self.unapproached = True
        return None

    def _approach(self, q_contact: np.ndarray, xy: np.ndarray, yaw: float) -> Run | None:
        run = self._approach_by(q_contact, xy, yaw)
        if run is None:
            self._stranded.append((np.array(q_contact), yaw))
        return run
