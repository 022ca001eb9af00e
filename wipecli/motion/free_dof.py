"""The tool's free degree of freedom: yaw offsets around the contact normal (Sec. 5.1, Fig. 8).

:func:`yaw_offsets` orders them as Algorithm 1 tries them; :func:`offset_keeps_on` says
which of them a push may take on an edge without pushing the medium off the surface.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from wipecli.scene.surface import Surface
from wipecli.sdg.sweep_rule import sweeps_keep_on
from wipecli.task.schema import ToolSpec

SAME_RECTANGLE_RAD = 1e-3
"""An offset within this of a multiple of π turns the footprint into the path's own
rectangle: the offsets are whole steps of the task's ``free_dof`` (12 steps of
0.26179939 make π to 3e-8, of 0.2618 to 7e-6), and a milliradian moves the sponge's
corners by 0.05 mm."""


def yaw_offsets(tool: ToolSpec) -> np.ndarray:
    """Yaw offsets [rad] from the default tool yaw, in the order Algorithm 1 tries them.

    The task's ``free_dof.yaw`` gives min, max and step; a range spanning 2π
    counts ±π once (DESIGN §3). Offsets are tried by how far they turn the
    footprint from the default's, then by increasing |offset| (positive first on
    ties): the area of effect is a rectangle, the same turned by π, so π — the
    default's twin, the other of TCP ±y along the motion — comes right after 0,
    ±165° with ±15°, and ±90° (the short side leading) last. DESIGN §3 orders by
    |offset| alone, which tries every turned footprint before the twin. A tool
    without a free yaw has only offset 0.
    """
    spec = tool.free_dof.yaw
    if spec is None:
        return np.zeros(1)
    tolerance = 1e-6 * spec.step
    if spec.min - tolerance <= 0.0 <= spec.max + tolerance:
        # the default yaw and whole steps from it either way
        k = np.arange(
            math.ceil((spec.min - tolerance) / spec.step),
            math.floor((spec.max + tolerance) / spec.step) + 1,
        )
        values = k * spec.step
    else:
        count = int(math.floor((spec.max - spec.min + tolerance) / spec.step)) + 1
        values = spec.min + spec.step * np.arange(count)
    if spec.max - spec.min >= 2.0 * math.pi - 1e-6:
        directions = np.round(np.column_stack([np.cos(values), np.sin(values)]), 3) + 0.0
        _, first = np.unique(directions, axis=0, return_index=True)
        values = values[np.sort(first)]
    # the footprint is a rectangle: turned by π it is the same, so the twin of a yaw
    # ranks with it, after it
    turn = np.abs(values) % math.pi
    footprint = np.minimum(turn, math.pi - turn)
    # to a milliradian: a step given to 4 decimals (0.2618) makes 11 steps' turn differ
    # from one step's in the sixth
    order = np.lexsort((-np.sign(values), np.abs(values), np.round(footprint, 3)))
    return values[order]


def offset_keeps_on(
    surface: Surface,
    footprint: tuple[float, float],
    exits: tuple[str, ...],
    a: np.ndarray,
    b: np.ndarray,
    yaw: float,
) -> Callable[[float], bool] | None:
    """The test of a free-DOF offset [rad] from ``yaw`` [rad] for a push from ``a`` to
    ``b`` (surface frame [m]): whether it keeps the medium on the surface, or lets it out
    by one of ``exits``, by the sweep rule of the SDG's trees
    (:func:`~wipecli.sdg.sweep_rule.sweeps_keep_on`) for ``footprint`` (its area of
    effect [m]) turned by the offset. None for an edge of no length."""
    if np.linalg.norm(b - a) < 1e-9:
        return None
    # the footprint's turn from the default yaw at offset 0 (a kept yaw's, or 0)
    along = math.atan2(float(b[1] - a[1]), float(b[0] - a[0]))
    turn = yaw - along - math.pi / 2.0

    def keeps_on(offset: float) -> bool:
        if abs(math.remainder(offset, math.pi)) < SAME_RECTANGLE_RAD:
            return True  # the path's own yaw or its twin: the same rectangle
        verdict = sweeps_keep_on(
            a[None, :], b[None, :], surface.size, footprint, exits, turn + offset
        )
        return bool(verdict[0])

    return keeps_on
