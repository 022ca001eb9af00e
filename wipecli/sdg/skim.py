"""The skim SDG: one tree per virtual goal on the allowed edges (Eq. 6, Sec. 4, Fig. 7 right).

Skimming is collecting towards many goals: virtual goal nodes lie on the
boundary line of each allowed edge, and every coverage node joins the tree of
one goal. With the default goal-directed trees that is, on an open surface, the
goal nearest along free edges (the Prim forest does not guarantee it where
obstacles make another goal's tree cheaper to join); the paper's MSTs
(``tree="mst"``) join whichever tree is cheapest. The goals sit at the feet of
the nodes nearest the edge (their perpendicular projections; feet within half
the footprint's long side share a goal), filled in so that no two are farther
apart than the long side, so root paths can run straight across the edge instead
of converging on a few evenly spaced goals. A branch that ends at a virtual goal
stops with the TCP on the boundary line, so the leading half of the footprint
lies beyond the edge and pushes the medium off (P_g, Eq. 6); on its way it may
pass nodes whose leading face already reaches over the allowed edge.

Measured on the chopping board when this was introduced (seeds 0..4; evenly
spaced goals → goals at the feet and sweeps allowed over the allowed edge;
before KDE covered by the footprint's inscribed circle and the pushing yaw
keep went to 45°): skim GRID 96.4 → 96.4 %, RRT 89.5 → 92.8 %, KDE 94.3 →
94.8 % at the Cartesian level; TIAGo's execution time GRID 51.7 → 26.5 s, RRT
47.4 → 36.7 s, KDE 38.7 → 33.0 s.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.surface import Surface
from wipecli.sdg.branches import forest_branches
from wipecli.sdg.edges import candidate_edges
from wipecli.sdg.graph import Branch, Sdg, check_tree, make_sdg
from wipecli.sdg.sweep_rule import keeps_medium_on
from wipecli.sdg.trees import grow_forest

logger = logging.getLogger(__name__)

OUTWARD: dict[str, tuple[float, float]] = {
    "-y": (0.0, -1.0),
    "+x": (1.0, 0.0),
    "+y": (0.0, 1.0),
    "-x": (-1.0, 0.0),
}
"""The outward normal of each surface edge in the surface frame, counter-clockwise from −y."""


def _edge_point(
    edge: str, along: float, size: tuple[float, float]
) -> tuple[tuple[float, float], float]:
    """The point ``along`` an edge, and its position on the boundary counter-clockwise
    from the corner (0, 0)."""
    sx, sy = size
    return {
        "-y": ((along, 0.0), along),
        "+x": ((sx, along), sx + along),
        "+y": ((along, sy), 2.0 * sx + sy - along),
        "-x": ((0.0, along), 2.0 * (sx + sy) - along),
    }[edge]


def _edge_coordinates(
    edge: str, nodes: np.ndarray, size: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """(position along the edge, distance from its line) of each node [m]."""
    sx, sy = size
    if edge in ("-y", "+y"):
        along, offset = nodes[:, 0], (nodes[:, 1] if edge == "-y" else sy - nodes[:, 1])
    else:
        along, offset = nodes[:, 1], (nodes[:, 0] if edge == "-x" else sx - nodes[:, 0])
    return along, offset


def goal_stations(length: float, feet: np.ndarray, spacing: float, merge: float) -> np.ndarray:
    """Positions of the virtual goals along one edge of length ``length`` [m].

    The feet of the nodes (their perpendicular projections onto the edge, nearest
    node first) become goals unless one already lies within ``merge``, so a node's
    root path can run straight across the edge. The gaps are then filled evenly:
    neighbouring goals are at most ``spacing`` apart and the outermost lie within
    ``spacing / 2`` of the corners. An edge without feet gets
    ``ceil(length / spacing)`` goals, evenly.
    """
    stations: list[float] = []
    for foot in np.clip(np.asarray(feet, dtype=float), 0.0, length):
        if all(abs(foot - s) > merge for s in stations):
            stations.append(float(foot))
    if not stations:
        n = max(1, math.ceil(length / spacing - 1e-9))
        return (np.arange(n) + 0.5) * (length / n)
    stations.sort()
    filled: list[float] = []
    for left, right in zip(stations, stations[1:], strict=False):
        n = max(0, math.ceil((right - left) / spacing - 1e-9) - 1)
        filled += [left + (k + 1) * (right - left) / (n + 1) for k in range(n)]
    # the goal nearest a corner lies within spacing / 2 of it, as the evenly spaced ones do
    for station, sign, gap in (
        (stations[0], -1.0, stations[0]),
        (stations[-1], 1.0, length - stations[-1]),
    ):
        m = max(0, math.ceil(gap / spacing - 0.5 - 1e-9))
        step = gap / (m + 0.5) if m else 0.0
        filled += [station + sign * k * step for k in range(1, m + 1)]
    return np.sort(np.array(stations + filled))


def virtual_goals(
    size: tuple[float, float],
    edges: tuple[str, ...],
    spacing: float,
    nodes: np.ndarray | None = None,
    merge: float = 0.0,
) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Virtual goal nodes along the given edges (Eq. 6, Sec. 4).

    Without ``nodes``: on an edge of length L there are n = ceil(L / spacing)
    goals, L / n apart, the first and last L / 2n from the corners. With them,
    each node nearest to an allowed edge puts a goal at its foot on that edge
    (:func:`goal_stations`), and the gaps are filled to at most ``spacing``.

    Args:
        size: The surface's extent (x, y) [m].
        edges: The allowed edges (``+x``, ``-x``, ``+y``, ``-y``).
        spacing: The largest distance between goals [m].
        nodes: (K, 2) coverage nodes [m], or None.
        merge: Feet closer than this to a goal share it [m].

    Returns:
        Positions (G, 2) [m], the edge of each, and each goal's position along
        the boundary counter-clockwise from the corner (0, 0) [m].
    """
    sx, sy = size
    if not edges:
        return np.zeros((0, 2)), [], np.zeros(0)
    points = np.zeros((0, 2)) if nodes is None else np.asarray(nodes, dtype=float).reshape(-1, 2)
    offsets = np.array([_edge_coordinates(e, points, size)[1] for e in edges]).reshape(
        len(edges), len(points)
    )
    nearest = np.argmin(offsets, axis=0) if len(points) else np.zeros(0, dtype=int)
    xy: list[tuple[float, float]] = []
    names: list[str] = []
    perimeter: list[float] = []
    for k, edge in enumerate(edges):
        length = sx if edge in ("-y", "+y") else sy
        along, offset = _edge_coordinates(edge, points, size)
        mine = np.flatnonzero(nearest == k)
        order = mine[np.lexsort((along[mine], offset[mine]))]
        feet = along[order] if nodes is not None else np.zeros(0)
        for station in goal_stations(length, feet, spacing, merge):
            point, s = _edge_point(edge, float(station), size)
            xy.append(point)
            names.append(edge)
            perimeter.append(s)
    return np.array(xy, dtype=float).reshape(-1, 2), names, np.array(perimeter, dtype=float)


def build_skim(
    nodes: np.ndarray,
    surface: Surface,
    sphere: CollisionSphere,
    start_xy: np.ndarray,
    tree: str = "goal_directed",
    *,
    footprint: tuple[float, float] | None = None,
) -> Sdg:
    """The skim SDG over valid coverage nodes (Eq. 6, Sec. 4).

    Virtual goals lie on ``surface.skim_edges`` at the feet of the nodes nearest
    each edge and at most the footprint's long side apart (:func:`virtual_goals`);
    those whose collision sphere touches an obstacle are dropped
    (``blocked_goals``). Trees are swept one after the other, in the order of
    their goals along the boundary, starting from the end nearer ``start_xy``.

    Args:
        nodes: (K, 2) valid coverage nodes in the surface frame [m].
        surface: The surface; its ``skim_edges`` are the allowed edges.
        sphere: The tool's collision sphere; l_max = d_s.
        start_xy: Where the tool starts (x, y) in the surface frame [m].
        tree: ``goal_directed`` (spanning forest over goal-directed weights),
            ``shortest_path`` or ``mst`` (plain Prim forest).
        footprint: The tool's area of effect (a, b) [m]; goals are at most
            max(a, b) apart. Without it, d_s / √2 (never more than the long side).

    Returns:
        The SDG; each tree's last branch ends at its virtual goal.

    Raises:
        ValueError: If ``tree`` is unknown.
    """
    check_tree(tree)
    spacing = max(footprint) if footprint is not None else sphere.diameter / math.sqrt(2.0)
    coverage = np.array(nodes, dtype=float).reshape(-1, 2)
    goals, edge_of, along = virtual_goals(
        surface.size, surface.skim_edges, spacing, coverage, merge=spacing / 2.0
    )
    # walk the boundary from the widest stretch without goals, so consecutive trees are neighbours
    walk = np.argsort(along, kind="stable")
    if len(walk) > 1:
        gaps = np.diff(np.append(along[walk], along[walk[0]] + 2.0 * sum(surface.size)))
        cut = int(np.argmax(gaps)) + 1
        walk = np.concatenate([walk[cut:], walk[:cut]])
    goals, edge_of = goals[walk], [edge_of[k] for k in walk]
    blocking = sphere.blocking(goals) if len(goals) else []
    keep = [k for k, name in enumerate(blocking) if name is None]
    blocked_goals = tuple(
        ((float(goals[k, 0]), float(goals[k, 1])), name)
        for k, name in enumerate(blocking)
        if name is not None
    )
    if blocked_goals:
        logger.info("skim: %d virtual goals dropped by obstacles", len(blocked_goals))
    goals, edge_of = goals[keep], [edge_of[k] for k in keep]
    points = np.vstack([coverage, goals])
    kinds = ("coverage",) * len(coverage) + ("virtual_goal",) * len(goals)
    node_free = np.array([name is None for name in sphere.blocking(points)], dtype=bool)
    roots = list(range(len(coverage), len(points)))
    is_goal = np.zeros(len(points), dtype=bool)
    is_goal[roots] = True
    pairs = candidate_edges(points, sphere, sphere.diameter, node_free, is_goal)
    rule = (
        None
        if footprint is None
        else keeps_medium_on(points, surface.size, footprint, surface.skim_edges)
    )
    forest = grow_forest(points, pairs, roots, tree, sphere, node_free, rule)
    start = np.asarray(start_xy, dtype=float)
    branches: list[Branch] = []
    directions = [np.array(OUTWARD[edge]) for edge in edge_of]
    per_tree = [b for b in forest_branches(forest.parent, roots, points, directions, start) if b]
    if len(per_tree) > 1:
        first = np.linalg.norm(points[per_tree[0][0].node_ids[0]] - start)
        last = np.linalg.norm(points[per_tree[-1][0].node_ids[0]] - start)
        if last < first:
            per_tree.reverse()
    for tree_of_goal in per_tree:
        branches.extend(tree_of_goal)
    if forest.unreached:
        logger.warning("skim: %d nodes cannot be connected", len(forest.unreached))
    return make_sdg(
        "skim",
        points,
        kinds,
        branches,
        disconnected=forest.unreached,
        long_edges=forest.long_edges,
        tree=tree,
        blocked_goals=blocked_goals,
    )
