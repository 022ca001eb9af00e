"""The skim SDG: one tree per virtual goal on the allowed edges (Eq. 6, Sec. 4, Fig. 7 right).

Skimming is collecting towards many goals: virtual goal nodes are spread
evenly along each allowed edge, on the boundary line itself, and every
coverage node joins the tree of its nearest goal (a multi-source shortest-path
forest by default, the paper's MSTs with ``tree="mst"``). A branch that ends
at a virtual goal stops with the TCP on the boundary line, so the leading half
of the footprint lies beyond the edge and pushes the medium off (P_g, Eq. 6).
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
from wipecli.sdg.trees import grow_forest, keeps_medium_on

logger = logging.getLogger(__name__)

OUTWARD: dict[str, tuple[float, float]] = {
    "-y": (0.0, -1.0),
    "+x": (1.0, 0.0),
    "+y": (0.0, 1.0),
    "-x": (-1.0, 0.0),
}
"""The outward normal of each surface edge in the surface frame, counter-clockwise from −y."""


def virtual_goals(
    size: tuple[float, float], edges: tuple[str, ...], spacing: float
) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Virtual goal nodes evenly spaced along the given edges (Eq. 6, Sec. 4).

    On an edge of length L there are n = ceil(L / spacing) goals, L / n apart,
    the first and last L / 2n from the corners.

    Args:
        size: The surface's extent (x, y) [m].
        edges: The allowed edges (``+x``, ``-x``, ``+y``, ``-y``).
        spacing: The largest distance between goals [m].

    Returns:
        Positions (G, 2) [m], the edge of each, and each goal's position along
        the boundary counter-clockwise from the corner (0, 0) [m].
    """
    sx, sy = size
    xy: list[tuple[float, float]] = []
    names: list[str] = []
    perimeter: list[float] = []
    for edge in edges:
        length = sx if edge in ("-y", "+y") else sy
        n = max(1, math.ceil(length / spacing - 1e-9))
        for i in range(n):
            along = (i + 0.5) * length / n
            point, s = {
                "-y": ((along, 0.0), along),
                "+x": ((sx, along), sx + along),
                "+y": ((along, sy), 2.0 * sx + sy - along),
                "-x": ((0.0, along), 2.0 * (sx + sy) - along),
            }[edge]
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

    Virtual goals lie on ``surface.skim_edges`` at most the footprint's long
    side apart; those whose collision sphere touches an obstacle are dropped
    (``blocked_goals``). Trees are swept one after the other, in the order of
    their goals along the boundary, starting from the end nearer ``start_xy``.

    Args:
        nodes: (K, 2) valid coverage nodes in the surface frame [m].
        surface: The surface; its ``skim_edges`` are the allowed edges.
        sphere: The tool's collision sphere; l_max = d_s.
        start_xy: Where the tool starts (x, y) in the surface frame [m].
        tree: ``goal_directed`` (shortest-path forest) or ``mst`` (Prim forest).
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
    goals, edge_of, along = virtual_goals(surface.size, surface.skim_edges, spacing)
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
    rule = None if footprint is None else keeps_medium_on(points, surface.size, footprint, is_goal)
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
