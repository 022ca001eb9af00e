"""The collect SDG: a tree rooted at the goal node n_g (Eq. 5, Sec. 4, Fig. 7 middle).

All branches are directed towards the single goal node so the medium ends
within r_s of it (Eq. 5). The paper builds an MST over edges of at most
l_max = d_s; by default a spanning tree over goal-directed weights on the same
edges is used instead, whose root paths approach the goal (DESIGN §3 "Trees for
collect and skim", :func:`~wipecli.sdg.trees.goal_weighted_forest`);
``tree="mst"`` selects the paper's plain MST, ``tree="shortest_path"`` a
shortest-path tree.
"""

from __future__ import annotations

import logging

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.surface import Surface
from wipecli.sdg.branches import forest_branches
from wipecli.sdg.edges import candidate_edges
from wipecli.sdg.graph import Sdg, check_tree, make_sdg
from wipecli.sdg.sweep_rule import keeps_medium_on
from wipecli.sdg.trees import grow_forest

logger = logging.getLogger(__name__)


def build_collect(
    nodes: np.ndarray,
    surface: Surface,
    sphere: CollisionSphere,
    start_xy: np.ndarray,
    tree: str = "goal_directed",
    *,
    footprint: tuple[float, float] | None = None,
) -> Sdg:
    """The collect SDG over valid coverage nodes (Eq. 5, Sec. 4).

    The goal node n_g at ``surface.collect_goal`` is the last node; it is kept
    even if its own collision sphere touches an obstacle (recorded in
    ``blocked_goals``), though then no free edge can reach it. Edges join node
    pairs at most l_max = d_s apart whose swept sphere is free; a component no
    such edge reaches is joined by its shortest free edge of any length
    (``long_edges``), and nodes no free edge reaches are ``disconnected``.

    Args:
        nodes: (K, 2) valid coverage nodes in the surface frame [m].
        surface: The surface; its ``collect_goal`` is n_g.
        sphere: The tool's collision sphere; l_max = d_s.
        start_xy: Where the tool starts (x, y) in the surface frame [m]; the
            subtrees around the goal are swept starting from its side.
        tree: ``goal_directed`` (spanning tree over goal-directed weights),
            ``shortest_path`` or ``mst`` (plain MST).
        footprint: The tool's area of effect (a, b) [m]; the medium is pushed to the
            leading face b/2 ahead of the TCP, which must stay on the surface.

    Returns:
        The SDG; its branches run leaf to root in post-order and the last one
        ends at the goal.

    Raises:
        ValueError: If ``tree`` is unknown or the surface has no collect goal.
    """
    check_tree(tree)
    if surface.collect_goal is None:
        raise ValueError(f"surface '{surface.name}' has no collect_goal to collect at")
    coverage = np.array(nodes, dtype=float).reshape(-1, 2)
    points = np.vstack([coverage, np.asarray(surface.collect_goal, dtype=float)])
    goal = len(coverage)
    kinds = ("coverage",) * goal + ("goal",)
    blocking = sphere.blocking(points)
    node_free = np.array([name is None for name in blocking], dtype=bool)
    blocked_goals: tuple[tuple[tuple[float, float], str], ...] = ()
    if blocking[goal] is not None:
        logger.warning(
            "collect goal %s of surface '%s' touches '%s': no free edge reaches it",
            surface.collect_goal,
            surface.name,
            blocking[goal],
        )
        blocked_goals = (((float(points[goal, 0]), float(points[goal, 1])), blocking[goal]),)
    is_goal = np.zeros(len(points), dtype=bool)
    is_goal[goal] = True
    pairs = candidate_edges(points, sphere, sphere.diameter, node_free, is_goal)
    # nothing may be pushed off on the way to the collect goal
    rule = None if footprint is None else keeps_medium_on(points, surface.size, footprint)
    forest = grow_forest(points, pairs, [goal], tree, sphere, node_free, rule)
    (branches,) = forest_branches(
        forest.parent, [goal], points, [None], np.asarray(start_xy, dtype=float)
    )
    if forest.unreached and blocking[goal] is None and not (forest.parent == goal).any():
        logger.warning(
            "collect: no edge into the goal %s of surface '%s' is both free (its swept "
            "collision sphere touches no obstacle) and keeps the pushed medium on the surface "
            "(the pile on the footprint's leading face, b/2 ahead of the tool, would leave "
            "it): none of the %d nodes can be connected",
            surface.collect_goal,
            surface.name,
            len(forest.unreached),
        )
    elif forest.unreached:
        logger.warning("collect: %d nodes cannot be connected", len(forest.unreached))
    return make_sdg(
        "collect",
        points,
        kinds,
        branches,
        disconnected=forest.unreached,
        long_edges=forest.long_edges,
        tree=tree,
        blocked_goals=blocked_goals,
    )
