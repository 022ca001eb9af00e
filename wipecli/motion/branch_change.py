"""The move between two contact branches: how much the tool turns while it rises and descends.

Between branches the tool retracts along the surface normal, transits and
approaches along the normal (DESIGN §1 stage 7). The next branch mostly starts
in another yaw (the Panda's collect KDE on the chopping board, seed 3: 15–105°
away, 71° at the median), and on the Panda that turn of the wrist is most of the
move. Left to the transit alone, the retract and the approach are extra time spent
lifting with the wrist still. Above its first
centimetre a move along the normal may turn the tool about the normal
(:func:`~wipecli.motion.transit.normal_line`), so the retract may start the turn
and the approach finish it.

:func:`fastest_change` tries each share of the turn in :data:`RETRACT_TURN_SHARES`
for the retract (planned again from where the branch lifted off) and in
:data:`APPROACH_TURN_SHARES` for the approach, joins each pair by the smooth
transit's curve (:func:`~wipecli.motion.transit.blend_curve`; the plain retract
and approach by the straight move too), times each whole move (contact end to the
next contact, stage 8's time law, at rest at both ends) and keeps the fastest that
is free. Collisions are checked only for the candidates in order of their time, so
mostly for one: the turning retracts and approaches are built unchecked and checked
once a candidate uses them (on three chopping-board plans their checks had cost 0.3
of 5.6 s, mostly for lines no chosen move used). Where none is free, the plain
approach is reached by :func:`~wipecli.motion.transit.transit` (straight, else a
joint-space RRT-Connect).

Measured by ``python benchmarks/wholebody.py`` (chopping board, seeds 0..4, mean
execution time against the plain retract and approach; 2-core VM, 2026-12-24):
Panda collect GRID 43.9 → 42.8 s, RRT 42.4 → 40.5 s, KDE 44.7 → 42.7 s (the
paper: 43.3 s), skim RRT 40.5 → 39.5 s, KDE 44.2 → 42.6 s; TIAGo collect RRT
38.2 → 36.7 s, KDE 38.8 → 37.9 s, skim RRT 37.3 → 36.6 s; no cell slower, the
same performance in every cell; median computation time 0.73 → 0.79 s per plan.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.joint_path import FREE_STEP
from wipecli.motion.transit import (
    Clearance,
    blend_curve,
    curve_free,
    line_free,
    normal_line,
    retract_heights,
    transit,
)
from wipecli.scene.surface import Surface
from wipecli.timing import time_parameterize

RETRACT_TURN_SHARES = (0.0, 0.25, 0.5, 0.75)
"""Shares of the turn from the lift-off yaw to the next branch's yaw the retract makes."""
APPROACH_TURN_SHARES = (0.0, 1.0 / 3.0, 2.0 / 3.0)
"""Shares of the same turn the approach makes; the transit turns the rest (a retract's
and an approach's share add up to at most the whole turn)."""
_LEAST_TURN_RAD = 1e-3
"""A turn smaller than this [rad] is no alternative to not turning."""


@dataclass(frozen=True)
class LiftOff:
    """Where a branch left the surface, so that its retract can be planned again.

    Attributes:
        q_contact: The branch's last contact configuration [rad or m].
        xy: The node it lifted off at, surface frame [m].
        yaw: The footprint's yaw there [rad].
        retract: The retract's configurations as the path holds them.
    """

    q_contact: np.ndarray
    xy: np.ndarray
    yaw: float
    retract: list[np.ndarray]


@dataclass(frozen=True)
class BranchChange:
    """The move onto the next branch's first contact configuration.

    Attributes:
        retract: The retract to replace the one the path holds, or None to keep it.
        transit: The transit's configurations (its start excluded).
        approach: The approach, top first, down to the point before the contact.
    """

    retract: list[np.ndarray] | None
    transit: list[np.ndarray]
    approach: list[np.ndarray]

    def path(self, arrival: list[np.ndarray], q_contact: np.ndarray) -> list[np.ndarray]:
        """The whole move's points, from the end of the last contact (``arrival`` as
        :func:`fastest_change` takes it) onto ``q_contact``."""
        moved = arrival if self.retract is None else [arrival[0], *self.retract]
        return [*moved, *self.transit, *self.approach[1:], q_contact]

    def seconds(
        self, ctx: MotionContext, arrival: list[np.ndarray], q_contact: np.ndarray
    ) -> float:
        """The move's duration [s] at rest at both ends (:func:`move_seconds`)."""
        return move_seconds(
            self.path(arrival, q_contact), ctx.robot.velocity, ctx.robot.acceleration
        )


def fastest_change(
    ctx: MotionContext,
    surface: Surface,
    lift_off: LiftOff | None,
    arrival: list[np.ndarray],
    yaw_from: float,
    q_contact: np.ndarray,
    xy: np.ndarray,
    yaw: float,
    clearance: Callable[[np.ndarray], Clearance],
) -> BranchChange | None:
    """The fastest move from ``q_from`` onto ``q_contact`` among the shares of the turn the
    retract and the approach may make (see the module docstring).

    Args:
        ctx: Motion context (IK, collision checks, the robot's limits).
        surface: The surface both branches are on.
        lift_off: Where the retract the path ends with left the surface, if it was a
            move along the normal that may be planned again; None keeps the path as it is.
        arrival: The path's points from the end of the last contact through the top of
            the retract (:meth:`~wipecli.motion.joint_path.JointPathBuilder.arrival`), or
            only the configuration it ends at when it does not arrive by a retract.
        yaw_from: The tool's yaw where the path ends [rad].
        q_contact: The next branch's first contact configuration, at footprint yaw
            ``yaw`` [rad] over ``xy`` (surface frame [m]).
        clearance: What the points of a transit from a given start must pass.

    Returns:
        The move, or None when no approach or transit reaches ``q_contact``.
    """
    plain = normal_line(ctx, surface, frozenset(), q_contact, xy, yaw, retract_heights())
    if plain is None:
        return None
    # the whole turn, from the yaw the tool left the surface in to the next branch's
    turn = yaw - (yaw_from if lift_off is None else lift_off.yaw)
    retracts: list[tuple[float, list[np.ndarray] | None]] = [(0.0, None)]
    # the turning lines, from where each was built, to be collision-checked when used
    unchecked: dict[tuple[str, float], tuple[np.ndarray, list[np.ndarray]]] = {}
    if lift_off is not None:
        for share in RETRACT_TURN_SHARES[1:]:
            up = _along_normal(
                ctx, surface, lift_off.q_contact, lift_off.xy, lift_off.yaw, share * turn
            )
            if up is not None and len(up) > 1:
                retracts.append((share, up))
                unchecked[("retract", share)] = (lift_off.q_contact, up)
    approaches: list[tuple[float, list[np.ndarray]]] = [(0.0, plain[::-1])]
    for share in APPROACH_TURN_SHARES[1:]:
        up = _along_normal(ctx, surface, q_contact, xy, yaw, -share * turn)
        if up is not None:
            approaches.append((share, up[::-1]))
            unchecked[("approach", share)] = (q_contact, up)
    q_from = arrival[-1]
    q_before = arrival[-2] if len(arrival) > 1 else None  # the transit carries it on
    timed: list[tuple[float, int, BranchChange, np.ndarray, float, float]] = []
    for retract_share, retract in retracts:
        top, before = (q_from, q_before) if retract is None else (retract[-1], retract[-2])
        for approach_share, approach in approaches:
            if retract_share + approach_share > 1.0 + 1e-9:
                continue  # the transit would turn back
            curves = [blend_curve(ctx, before, top, approach[0], approach[1])]
            if retract is None and approach_share == 0.0:
                curves.append([approach[0]])  # the straight move (where the curve collides)
            for curve in curves:
                if curve is None:
                    continue
                change = BranchChange(retract, curve, approach)
                seconds = change.seconds(ctx, arrival, q_contact)
                timed.append((seconds, len(timed), change, top, retract_share, approach_share))
    # the turning lines were built unchecked: each is checked once, when a move uses it
    verdicts: dict[tuple[str, float], bool] = {}
    for _, _, change, top, retract_share, approach_share in sorted(timed, key=lambda e: e[:2]):
        lines = (("retract", retract_share), ("approach", approach_share))
        for key in lines:
            if key in unchecked and key not in verdicts:
                verdicts[key] = line_free(ctx, frozenset(), *unchecked[key])
        if all(verdicts.get(key, True) for key in lines) and curve_free(
            ctx, top, change.transit, clearance(top)
        ):
            return change
    approach = plain[::-1]
    path = transit(ctx, q_from, approach[0], clearance(q_from))
    return None if path is None else BranchChange(None, path, approach)


def _along_normal(
    ctx: MotionContext, surface: Surface, q: np.ndarray, xy: np.ndarray, yaw: float, turn: float
) -> list[np.ndarray] | None:
    """The move from contact configuration ``q`` up the normal over ``xy`` to the retract
    height, turning the tool by ``turn`` [rad] above its first centimetre; None for a
    turn too small to be another move, or when the arm cannot make it. Not checked for
    collisions (:func:`~wipecli.motion.transit.line_free` checks it if it is used)."""
    if abs(turn) < _LEAST_TURN_RAD:
        return None
    return normal_line(
        ctx, surface, frozenset(), q, xy, yaw, retract_heights(), turn=turn, checked=False
    )


def move_seconds(points: list[np.ndarray], v_max: np.ndarray, a_max: np.ndarray) -> float:
    """The duration [s] of the path through ``points`` at rest at both ends, timed as
    stage 8 times it, with each straight move stored as the path stores it (in steps
    of at most :data:`~wipecli.motion.joint_path.FREE_STEP`, as
    :func:`~wipecli.motion.joint_path.straight_fill` splits it)."""
    q = np.asarray(points, dtype=float)
    moves = np.diff(q, axis=0)
    steps = np.maximum(np.ceil(np.abs(moves).max(axis=1) / FREE_STEP - 1e-9), 1).astype(int)
    fill = np.repeat(moves / steps[:, None], steps, axis=0)
    stored = np.vstack([q[:1], q[0] + np.cumsum(fill, axis=0)])
    return float(time_parameterize(stored, v_max, a_max).times[-1])
