"""The tool's free degree of freedom: yaw offsets around the contact normal (Sec. 5.1, Fig. 8)."""

from __future__ import annotations

import math

import numpy as np

from wipecli.task.schema import ToolSpec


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
