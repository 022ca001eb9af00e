"""Retracts: how the tool rises off the surface at the end of a contact run (DESIGN §1 stage 7).

The tool retracts 5 cm along the surface normal (:func:`~wipecli.motion.transit.retract_heights`),
level, turning about the normal above the first centimetre where it must. Where IK
along the normal gets stuck, :meth:`Retracts.rise` tries, in turn: a fresh IK solution
at the top that the straight move reaches along the normal, a first centimetre that
leans a few millimetres off the normal (:func:`slanted_retract`), and a rise that tilts
the tool off level (:func:`tilted_retract`).
"""

from __future__ import annotations

import logging

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.kinematics import max_joint_distance
from wipecli.motion.path_following import tcp_target
from wipecli.motion.transit import NORMAL_STEP_RAD, normal_line, retract_heights, stays_on_normal
from wipecli.scene.surface import Surface
from wipecli.spatial import rpy_to_matrix
from wipecli.toolpath.ideal import RETRACT_M

log = logging.getLogger(__name__)

SLANT_M = 0.008
"""How far [m] the first centimetre of a slanted retract may lean off the normal."""
SLANT_DIRECTIONS = 8
"""Directions tried for a slanted retract."""
TILT_STEP_RAD = np.radians(5.0)
"""Steps of the tool's tilt in a retract that cannot keep it level."""
MAX_TILT_RAD = np.radians(30.0)
"""Largest tilt of such a retract."""
TILT_DIRECTIONS = 8
"""Axes in the surface plane the tool is tilted about."""


class Retracts:
    """The retracts of one action's contact runs on ``surface``.

    Args:
        ctx: Motion context (IK, collision checks).
        surface: The surface the runs are on.
        offsets: The free DOF's yaw offsets [rad]; a retract along the normal may turn
            the tool by one of them on the way up, the least turn first.
    """

    def __init__(self, ctx: MotionContext, surface: Surface, offsets: np.ndarray) -> None:
        self.ctx = ctx
        self.surface = surface
        self.offsets = offsets
        # the spots (surface frame, whole mm) a short retract was reported at, once each
        self._short: set[tuple[int, int]] = set()

    def rise(
        self, last: np.ndarray, xy: np.ndarray, yaw: float
    ) -> tuple[list[np.ndarray] | None, float | None]:
        """The retract from ``last`` (TCP on the surface at ``xy``, ``yaw``) and the turn
        it makes on the way up [rad]; None if the arm cannot rise there. The turn is None
        for a retract that is no move along the normal (a fresh top, slanted or tilted):
        none other may replace it."""
        ctx, surface = self.ctx, self.surface
        for offset in sorted(self.offsets, key=abs):
            # straight up, else turning the tool on the way (it is off the surface then),
            # the least turn first
            up = normal_line(
                ctx, surface, frozenset(), last, xy, yaw, retract_heights(), turn=float(offset)
            )
            if up is not None:
                return up, float(offset)
        allowed = frozenset(surface.body)

        # the IK along the normal got stuck: lift straight to a fresh solution on top,
        # one the straight move reaches along the normal (a far IK branch would drag
        # the tool across the surface)
        def lifts(q: np.ndarray) -> bool:
            return stays_on_normal(ctx, surface, last, q, xy) and ctx.segment_free(last, q, allowed)

        top = ctx.ik_free(tcp_target(surface, xy, yaw, RETRACT_M), last, accept=lifts)
        if top is not None:
            return [top], None
        slanted = slanted_retract(ctx, surface, last, xy, yaw)
        spot = (round(1e3 * float(xy[0])), round(1e3 * float(xy[1])))
        if slanted is not None and len(slanted) == 1 and spot not in self._short:
            self._short.add(spot)  # retracts there are often planned again
            log.warning(
                "the arm cannot rise further than %.0f mm from (%.3f, %.3f) m on '%s' (in its "
                "frame): a short retract",
                1e3 * float(retract_heights()[0]),
                float(xy[0]),
                float(xy[1]),
                surface.name,
            )
        return (slanted or tilted_retract(ctx, surface, last, xy, yaw)), None


def tilted_retract(
    ctx: MotionContext, surface: Surface, last: np.ndarray, xy: np.ndarray, yaw: float
) -> list[np.ndarray] | None:
    """A retract along the normal from ``last`` (over ``xy``, at ``yaw``) that tilts the
    tool off level as it rises.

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
                    ctx, surface, frozenset(), q, xy, yaw, np.array([height]),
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


def slanted_retract(
    ctx: MotionContext, surface: Surface, last: np.ndarray, xy: np.ndarray, yaw: float
) -> list[np.ndarray] | None:
    """A retract from ``last`` (over ``xy``, at ``yaw``) whose first centimetre leans up
    to :data:`SLANT_M` off the normal.

    At a joint limit the arm may be unable to rise straight up (a Panda with its
    elbow folded to the limit over the board's near edge), yet able to rise while
    the TCP shifts a few millimetres sideways; from there the retract continues
    along the normal. The tool stays within 1 cm of the node it lifts off from
    while it is near the surface, the tolerance validation allows in contact.
    Where the arm cannot rise beyond that first centimetre at all, the retract
    ends there, clear of the surface, and the transit goes on from it.
    """
    first = float(retract_heights()[0])
    allowed = frozenset(surface.body)
    short: list[np.ndarray] | None = None
    for angle in np.arange(SLANT_DIRECTIONS) * (2.0 * np.pi / SLANT_DIRECTIONS):
        shifted = xy + SLANT_M * np.array([np.cos(angle), np.sin(angle)])
        result = ctx.ik(tcp_target(surface, shifted, yaw, first), last)
        if not result.success or max_joint_distance(last, result.q) > NORMAL_STEP_RAD:
            continue
        q = np.array(result.q)
        if not (
            ctx.free(q)
            and ctx.segment_free(last, q, allowed)
            and stays_on_normal(ctx, surface, last, q, xy)
        ):
            continue
        rest = normal_line(
            ctx, surface, frozenset(), q, shifted, yaw, retract_heights()[1:], start=first
        )
        if rest is not None:
            return [q, *rest]
        short = short or [q]
    return short
