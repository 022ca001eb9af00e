"""GRID coverage: a regular grid over the surface bounds (paper Sec. 4, Fig. 6 left).

"A simple grid heuristic within the bounds of the target area"; the collision
sphere radius r_s = d_s / 2 sets the resolution. The grid is cell-centred:
n = ceil(size / spacing) cells per axis, the spacing then shrunk to size / n,
so the nodes are symmetric about the surface centre and the outermost lie
spacing / 2 from the edges — the tool's footprint reaches every edge.
Uninformed (it ignores the particles) and deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from wipecli.coverage.nodes import CoverageNodes, split_by_sphere
from wipecli.coverage.strategy import CoverageInput

NAME = "grid"

_ROUNDING = 1e-9
"""Relative slack so a size that is an exact multiple of the spacing gives no extra cell."""


def cells(size: float, spacing: float) -> int:
    """Number of grid cells n = ceil(size / spacing) along an axis (at least 1)."""
    return max(1, math.ceil(size / spacing * (1.0 - _ROUNDING)))


def grid_points(size: Sequence[float], spacing: float) -> np.ndarray:
    """Cell centres of a grid over ``[0, size_x] x [0, size_y]``.

    Args:
        size: Surface extent (size_x, size_y) [m].
        spacing: The largest allowed node spacing [m]; along each axis the
            actual spacing is size / ceil(size / spacing).

    Returns:
        (nx * ny, 2) surface-frame points [m], x varying fastest.
    """
    axes = [(np.arange(n) + 0.5) * (s / n) for s, n in ((s, cells(s, spacing)) for s in size)]
    x, y = np.meshgrid(axes[0], axes[1], indexing="xy")
    return np.column_stack([x.ravel(), y.ravel()])


def grid_nodes(inp: CoverageInput) -> CoverageNodes:
    """GRID nodes: grid cell centres at spacing ``options.grid.spacing`` (default r_s).

    Args:
        inp: The coverage input; its particles are not used.

    Returns:
        The grid nodes, split into valid and rejected by the collision sphere.
    """
    spacing = inp.options.grid.spacing or inp.sphere.radius
    xy = grid_points(inp.surface.size, spacing)
    return split_by_sphere(NAME, xy, inp.sphere.blocking(xy))
