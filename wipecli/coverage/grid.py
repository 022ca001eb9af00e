"""GRID coverage: a regular grid over the surface bounds (paper Sec. 4, Fig. 6 left).

"A simple grid heuristic within the bounds of the target area"; the collision
sphere radius r_s = d_s / 2 sets the resolution. The grid is cell-centred:
n = ceil(size / spacing) cells per axis, the spacing then shrunk to size / n,
so the nodes are symmetric about the surface centre and the outermost lie
spacing / 2 from the edges — the tool's footprint reaches every edge.
Uninformed (it ignores the particles) and deterministic.

A cell whose centre the collision sphere rejects is kept as a rejected node,
and its node moves to the free point of the cell nearest the centre (searched
on a ``SNAP_SUBDIVISIONS`` x ``SNAP_SUBDIVISIONS`` sub-grid of the cell), if
the cell has one. Without this, the cells that straddle an obstacle's
rejection boundary lose their node and leave a ring of up to one cell around
every obstacle that no footprint reaches (about a tenth of the table's
crumbs); with it, the grid still has at most one node per cell, and the
nodes next to an obstacle hug its boundary.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.coverage.nodes import CoverageNodes, split_by_sphere
from wipecli.coverage.strategy import CoverageInput

NAME = "grid"

SNAP_SUBDIVISIONS = 8
"""Sub-grid points per axis searched for a free node in a cell whose centre is blocked."""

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
        The grid nodes, split into valid and rejected by the collision sphere;
        a rejected cell centre is followed in ``valid`` by its cell's free
        node, if any (see the module docstring), so ``valid`` keeps the cell order.
    """
    spacing = inp.options.grid.spacing or inp.sphere.radius
    size = inp.surface.size
    xy = grid_points(size, spacing)
    blocking = inp.sphere.blocking(xy)
    cell = np.array([s / cells(s, spacing) for s in size])
    snapped = snap_into_cells(inp.sphere, xy, blocking, cell)
    nodes = split_by_sphere(NAME, xy, blocking)
    if not snapped:
        return nodes
    keep = [None if name is not None else xy[i] for i, name in enumerate(blocking)]
    valid = [p if p is not None else snapped.get(i) for i, p in enumerate(keep)]
    return CoverageNodes(
        strategy=NAME,
        valid=np.array([p for p in valid if p is not None], dtype=float).reshape(-1, 2),
        rejected=nodes.rejected,
        rejected_by=nodes.rejected_by,
    )


def snap_into_cells(
    sphere: CollisionSphere, centres: np.ndarray, blocking: list[str | None], cell: np.ndarray
) -> dict[int, np.ndarray]:
    """For each cell whose centre is blocked, the free sub-grid point nearest the centre.

    Args:
        sphere: The collision sphere.
        centres: (M, 2) cell centres [m].
        blocking: Per centre, the obstacle that blocks it or None.
        cell: The cell size (x, y) [m].

    Returns:
        Cell index → free node (2,) [m], for the blocked cells that have one.
    """
    blocked = [i for i, name in enumerate(blocking) if name is not None]
    if not blocked:
        return {}
    n = SNAP_SUBDIVISIONS
    fractions = (np.arange(n) + 0.5) / n - 0.5
    fx, fy = np.meshgrid(fractions, fractions, indexing="xy")
    offsets = np.column_stack([fx.ravel(), fy.ravel()]) * cell
    # nearest the centre first; ties by sub-grid order, so the choice is deterministic
    offsets = offsets[np.argsort(np.linalg.norm(offsets, axis=1), kind="stable")]
    candidates = (centres[blocked][:, None, :] + offsets[None, :, :]).reshape(-1, 2)
    free = np.array([name is None for name in sphere.blocking(candidates)], dtype=bool)
    free = free.reshape(len(blocked), len(offsets))
    found = {
        i: candidates[k * len(offsets) + int(np.argmax(free[k]))]
        for k, i in enumerate(blocked)
        if free[k].any()
    }
    import os

    if os.environ.get("GRID_WIDE") != "1":
        return found
    rest = [i for i in blocked if i not in found]
    if not rest:
        return found
    wide = (np.arange(2 * n) + 0.5) / n - 1.0
    wx, wy = np.meshgrid(wide, wide, indexing="xy")
    woff = np.column_stack([wx.ravel(), wy.ravel()]) * cell
    woff = woff[np.argsort(np.linalg.norm(woff, axis=1), kind="stable")]
    cand = (centres[rest][:, None, :] + woff[None, :, :]).reshape(-1, 2)
    wfree = np.array([name is None for name in sphere.blocking(cand)], dtype=bool)
    wfree = wfree.reshape(len(rest), len(woff))
    existing = [centres[i] for i, name in enumerate(blocking) if name is None] + list(
        found.values()
    )
    min_gap = float(os.environ.get("GRID_GAP", "0.5")) * float(np.min(cell))
    for k, i in enumerate(rest):
        if not wfree[k].any():
            continue
        p = cand[k * len(woff) + int(np.argmax(wfree[k]))]
        if min(float(np.linalg.norm(p - q)) for q in existing) < min_gap:
            continue
        found[i] = p
        existing.append(p)
    return found
