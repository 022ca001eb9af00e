"""The tool's free degree of freedom: yaw offsets around the contact normal (Sec. 5.1, Fig. 8)."""

from __future__ import annotations

import math

import numpy as np

from wipecli.task.schema import ToolSpec


def yaw_offsets(tool: ToolSpec) -> np.ndarray:
    """Yaw offsets [rad] from the default tool yaw, in the order Algorithm 1 tries them.

    The task's ``free_dof.yaw`` gives min, max and step; offsets are tried by
    increasing |offset| (positive first on ties), and a range spanning 2π
    counts ±π once (DESIGN §3). A tool without a free yaw has only offset 0.
    """
    spec = tool.free_dof.yaw
    if spec is None:
        return np.zeros(1)
    count = int(math.floor((spec.max - spec.min) / spec.step + 1e-9)) + 1
    values = spec.min + spec.step * np.arange(count)
    values = np.round(values, 12)
    if spec.max - spec.min >= 2.0 * math.pi - 1e-9:
        wrapped = np.round((values + math.pi) % (2.0 * math.pi) - math.pi, 9)
        _, first = np.unique(wrapped, return_index=True)
        values = values[np.sort(first)]
    order = np.lexsort((-np.sign(values), np.abs(values)))
    return values[order]
