"""The absorb SDG: an open tour over all nodes (Eq. 4, Sec. 4, Fig. 7 left).

Absorbing does not depend on the direction of motion, only on touching every
node once (P_g = ∅, Eq. 4), so the graph is a travelling-salesman tour
(paper: "a variation of the TSP"): nearest neighbour from the node nearest the
tool's start, improved by 2-opt for an open path. An edge whose swept
collision sphere hits an obstacle is never swept in contact: 2-opt pays a
large penalty for it, and if the tour still needs it the tour is split there
into separate branches (the tool lifts off and transits).
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.spatial.distance import cdist

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.surface import Surface
from wipecli.sdg.edges import LENGTH_TOLERANCE_M, free_edges, node_blocking
from wipecli.sdg.graph import Branch, Sdg, make_sdg

logger = logging.getLogger(__name__)

MAX_PASSES = 50
"""2-opt passes per round at most (each pass is O(K²))."""

MAX_ROUNDS = 8
"""Rounds of 2-opt followed by checking the tour's new edges at most."""

IMPROVEMENT_M = 1e-12
"""A 2-opt move must shorten the tour by more than this [m]."""


def build_absorb(
    nodes: np.ndarray,
    surface: Surface,
    sphere: CollisionSphere,
    start_xy: np.ndarray,
    tree: str = "goal_directed",
    *,
    footprint: tuple[float, float] | None = None,
) -> Sdg:
    """The absorb SDG over valid coverage nodes (Eq. 4, Sec. 4).

    Args:
        nodes: (K, 2) valid coverage nodes in the surface frame [m].
        surface: The surface (unused: absorb has no goal).
        sphere: The tool's collision sphere; l_max = d_s.
        start_xy: Where the tool starts (x, y) in the surface frame [m]; the
            tour starts at the node nearest it.
        tree: Ignored (absorb has no tree).
        footprint: Ignored.

    Returns:
        An SDG with ``tree=None``: usually one branch, one per obstacle-blocked
        move of the tour otherwise; swept moves longer than d_s are listed in
        ``long_edges``.
    """
    del surface, tree, footprint
    points = np.array(nodes, dtype=float).reshape(-1, 2)
    kinds = ("coverage",) * len(points)
    if len(points) == 0:
        return make_sdg("absorb", points, kinds, [])
    node_free = ~node_blocking(points, sphere)
    dist = cdist(points, points)
    start = int(np.argmin(np.linalg.norm(points - np.asarray(start_xy, dtype=float), axis=1)))
    tour = nearest_neighbour_tour(dist, start)
    cost = dist.copy()
    penalty = 10.0 * (float(dist.max()) + 1.0) * len(points)
    free: dict[tuple[int, int], bool] = {}
    for _ in range(MAX_ROUNDS):
        tour = two_opt(cost, tour)
        moves = {_key(a, b) for a, b in zip(tour[:-1], tour[1:], strict=True)}
        unknown = sorted(moves - free.keys())
        if not unknown:
            break
        verdicts = free_edges(points, np.array(unknown, dtype=int), sphere, node_free)
        for (a, b), ok in zip(unknown, verdicts, strict=True):
            free[(a, b)] = bool(ok)
            if not ok:
                cost[a, b] = cost[b, a] = dist[a, b] + penalty
        if verdicts.all():
            break
    branches, long_edges = _split(tour, free, dist, sphere.diameter)
    if len(branches) > 1:
        logger.info("absorb tour split into %d branches by obstacles", len(branches))
    return make_sdg("absorb", points, kinds, branches, long_edges=tuple(long_edges))


def nearest_neighbour_tour(dist: np.ndarray, start: int) -> np.ndarray:
    """An open tour from ``start`` that always moves to the nearest unvisited node."""
    n = len(dist)
    visited = np.zeros(n, dtype=bool)
    tour = np.empty(n, dtype=int)
    current = start
    for k in range(n):
        tour[k] = current
        visited[current] = True
        if k + 1 < n:
            row = np.where(visited, np.inf, dist[current])
            current = int(np.argmin(row))
    return tour


def two_opt(cost: np.ndarray, tour: np.ndarray) -> np.ndarray:
    """2-opt for an open path with a fixed first node (vectorised over the second edge).

    A move reverses ``tour[i+1..j]``: it replaces the moves (t_i, t_i+1) and
    (t_j, t_j+1) by (t_i, t_j) and (t_i+1, t_j+1); with j the last index there
    is no second move to replace (the path's free end changes). For each i the
    best j is applied; passes repeat until none improves (at most
    :data:`MAX_PASSES`).
    """
    t = np.array(tour, dtype=int)
    n = len(t)
    for _ in range(MAX_PASSES):
        improved = False
        for i in range(n - 2):
            a, b = t[i], t[i + 1]
            c = t[i + 2 :]
            delta = cost[a, c] - cost[a, b]
            if n - i - 3 > 0:
                d = t[i + 3 :]
                delta[:-1] += cost[b, d] - cost[c[:-1], d]
            k = int(np.argmin(delta))
            if delta[k] < -IMPROVEMENT_M:
                j = i + 2 + k
                t[i + 1 : j + 1] = t[i + 1 : j + 1][::-1].copy()
                improved = True
        if not improved:
            break
    return t


def _key(a: int, b: int) -> tuple[int, int]:
    return (int(a), int(b)) if a < b else (int(b), int(a))


def _split(
    tour: np.ndarray, free: dict[tuple[int, int], bool], dist: np.ndarray, l_max: float
) -> tuple[list[Branch], list[tuple[int, int]]]:
    """Cut the tour at blocked moves; list the swept moves longer than l_max."""
    branches: list[Branch] = []
    long_edges: list[tuple[int, int]] = []
    current = [int(tour[0])]
    for a, b in zip(tour[:-1], tour[1:], strict=True):
        a, b = int(a), int(b)
        if free[_key(a, b)]:
            current.append(b)
            if dist[a, b] > l_max + LENGTH_TOLERANCE_M:
                long_edges.append((a, b))
        else:
            branches.append(Branch(tuple(current)))
            current = [b]
    branches.append(Branch(tuple(current)))
    return branches, long_edges
