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
crumbs); with it, the grid has at most one node per grid cell it stands
for, and the nodes next to an obstacle hug its boundary.

A blocked cell with no free point of its own (its cell lies wholly inside an
obstacle's rejection zone) takes the free point nearest its centre within two
cells of it instead (a ``HUG_WINDOW``-cell window, searched on the same
sub-grid), unless a node already lies within half a cell of that point: where
the rejection boundary runs just outside such cells, the nodes of the free
cells beyond can lie up to a cell from it, and the crumbs in between (in the
pockets between close obstacles) were out of every footprint's reach.
Measured when this was introduced (table, GRID, seeds 0..4; today's figures are
in ``benchmarks/results/cartesian.md``): skim 88.9 → 90.6 %, collect 89.2 →
89.3 %, absorb 95.0 → 95.5 %; a window of two cells (one cell each way)
reached only 89.8 % on skim, three and four cells the same 90.6 %.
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
"""Sub-grid points per axis and cell searched for a free node in a cell whose centre is blocked."""

SNAP_BATCH = 64
"""Sub-grid points per cell checked per collision call, nearest the centre first."""

HUG_WINDOW = 4
"""Width [cells] of the window a blocked cell with no free point of its own searches."""

HUG_GAP = 0.5
"""A node from the two-cell window is dropped within this many cells of a node already placed."""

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
    snapped = snap_into_cells(inp.sphere, xy, blocking, cell, size)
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
    sphere: CollisionSphere,
    centres: np.ndarray,
    blocking: list[str | None],
    cell: np.ndarray,
    size: Sequence[float] | None = None,
) -> dict[int, np.ndarray]:
    """For each cell whose centre is blocked, a free node near the centre.

    The free sub-grid point of the cell nearest its centre; for a cell that has
    none, the free point nearest its centre in a window ``HUG_WINDOW`` cells
    wide (kept on the surface ``[0, size]`` when ``size`` is given), unless
    that lies within ``HUG_GAP`` cells of a node already placed. Cells with no
    node within the window's reach (the depths of a rejection zone) are skipped.

    Args:
        sphere: The collision sphere.
        centres: (M, 2) cell centres [m].
        blocking: Per centre, the obstacle that blocks it or None.
        cell: The cell size (x, y) [m].
        size: The surface extent (x, y) [m]; None searches the window unclipped.

    Returns:
        Cell index → free node (2,) [m], for the blocked cells that have one.
    """
    blocked = [i for i, name in enumerate(blocking) if name is not None]
    if not blocked:
        return {}
    found = _nearest_free(sphere, centres, blocked, cell, 1)
    rest = [i for i in blocked if i not in found]
    if not rest:
        return found
    # only cells with a node within the window's reach can hug: skip the depths of a zone
    placed = np.vstack(
        [centres[[i for i, name in enumerate(blocking) if name is None]], *found.values()]
    ).reshape(-1, 2)
    reach = HUG_WINDOW / 2.0 * cell
    rest = [i for i in rest if (np.abs(placed - centres[i]) <= reach).all(axis=1).any()]
    wide = _nearest_free(sphere, centres, rest, cell, HUG_WINDOW, size)
    min_gap = HUG_GAP * float(np.min(cell))
    for i in rest:  # in cell order, so the result is deterministic
        point = wide.get(i)
        if point is None:
            continue
        if len(placed) and np.linalg.norm(placed - point, axis=1).min() < min_gap:
            continue
        found[i] = point
        placed = np.vstack([placed, point])
    return found


def _nearest_free(
    sphere: CollisionSphere,
    centres: np.ndarray,
    cells_to_search: list[int],
    cell: np.ndarray,
    width: int,
    size: Sequence[float] | None = None,
) -> dict[int, np.ndarray]:
    """Per cell, the free sub-grid point nearest its centre in a window ``width`` cells wide.

    The sub-grid points are checked nearest first, ``SNAP_BATCH`` per cell at a
    time, and a cell stops at its first free one.
    """
    n = SNAP_SUBDIVISIONS * width
    fractions = ((np.arange(n) + 0.5) / SNAP_SUBDIVISIONS) - width / 2.0
    fx, fy = np.meshgrid(fractions, fractions, indexing="xy")
    offsets = np.column_stack([fx.ravel(), fy.ravel()]) * cell
    # nearest the centre first; ties by sub-grid order, so the choice is deterministic
    offsets = offsets[np.argsort(np.linalg.norm(offsets, axis=1), kind="stable")]
    found: dict[int, np.ndarray] = {}
    todo = list(cells_to_search)
    for start in range(0, len(offsets), SNAP_BATCH):
        if not todo:
            break
        candidates = centres[todo][:, None, :] + offsets[None, start : start + SNAP_BATCH, :]
        inside = np.ones(candidates.shape[:2], dtype=bool)
        if size is not None:
            inside = np.all((candidates >= 0.0) & (candidates <= np.asarray(size)), axis=2)
        free = np.zeros(candidates.shape[:2], dtype=bool)
        verdicts = sphere.blocking(candidates[inside])
        free[inside] = np.array([name is None for name in verdicts], dtype=bool)
        for k, i in enumerate(todo):
            if free[k].any():
                found[i] = candidates[k, int(np.argmax(free[k]))]
        todo = [i for i in todo if i not in found]
    return found
