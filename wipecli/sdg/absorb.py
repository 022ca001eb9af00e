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
from collections import deque
from collections.abc import Sequence

import numpy as np
from scipy.spatial.distance import cdist

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.surface import Surface
from wipecli.sdg.edges import LENGTH_TOLERANCE_M, free_edges, node_blocking
from wipecli.sdg.graph import Branch, Sdg, make_sdg

logger = logging.getLogger(__name__)

MAX_PASSES = 50
"""2-opt looks at most this many times K nodes (each look is O(K))."""

MAX_ROUNDS = 32
"""Rounds of checking the tour's new moves and repairing blocked ones by 2-opt, at most."""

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
    costs = EdgeCosts(points, sphere)
    start = int(np.argmin(np.linalg.norm(points - np.asarray(start_xy, dtype=float), axis=1)))
    tour = nearest_neighbour_tour(costs.cost, start)
    tour = two_opt(costs.cost, tour)
    for _ in range(MAX_ROUNDS):
        blocked = costs.verify(np.column_stack([tour[:-1], tour[1:]]))
        if not blocked:
            break
        # look again only around the moves found blocked
        tour = two_opt(costs.cost, tour, [v for edge in blocked for v in edge])
    costs.verify(np.column_stack([tour[:-1], tour[1:]]))
    branches, long_edges = _split(tour, costs, sphere.diameter)
    if len(branches) > 1:
        logger.info("absorb tour split into %d branches by obstacles", len(branches))
    return make_sdg("absorb", points, kinds, branches, long_edges=tuple(long_edges))


class EdgeCosts:
    """Tour edge costs: length [m], plus a large penalty once an edge is known to be blocked.

    Only the moves a tour actually makes are checked, in one batch per tour;
    verdicts are cached.
    """

    def __init__(self, points: np.ndarray, sphere: CollisionSphere) -> None:
        self.points = points
        self.sphere = sphere
        self.node_free = ~node_blocking(points, sphere)
        self.dist = cdist(points, points)
        self.cost = self.dist.copy()
        self.penalty = 10.0 * (float(self.dist.max()) + 1.0) * len(points)
        self.free: dict[tuple[int, int], bool] = {}

    def verify(self, pairs: np.ndarray) -> list[tuple[int, int]]:
        """Check the edges (E, 2) not checked yet; return those found blocked."""
        keys = sorted({_key(a, b) for a, b in np.asarray(pairs).reshape(-1, 2).tolist()})
        todo = np.array([k for k in keys if k not in self.free], dtype=int).reshape(-1, 2)
        if len(todo) == 0:
            return []
        verdicts = free_edges(self.points, todo, self.sphere, self.node_free)
        for (a, b), ok in zip(todo.tolist(), verdicts.tolist(), strict=True):
            self.free[(a, b)] = ok
            if not ok:
                self.cost[a, b] = self.cost[b, a] = self.dist[a, b] + self.penalty
        return [
            (a, b) for (a, b), ok in zip(todo.tolist(), verdicts.tolist(), strict=True) if not ok
        ]

    def is_free(self, a: int, b: int) -> bool:
        """The verdict on a checked edge."""
        return self.free[_key(a, b)]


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


def two_opt(cost: np.ndarray, tour: np.ndarray, active: Sequence[int] | None = None) -> np.ndarray:
    """2-opt for an open path with a fixed first node, with don't-look bits.

    A move reverses ``tour[i+1..j]``: it replaces the moves (t_i, t_i+1) and
    (t_j, t_j+1) by (t_i, t_j) and (t_i+1, t_j+1); with j the last index there
    is no second move to replace (the path's free end changes). Nodes wait in
    a queue; for a node's outgoing move the best 2-opt move that removes it,
    as the first or the second move, is found vectorised (O(K)) and applied
    if it shortens the tour, and the ends of the changed moves join the queue.

    Args:
        cost: (K, K) symmetric move costs.
        tour: The node order to improve.
        active: The nodes to start from; all, in tour order, if None.
    """
    t = np.array(tour, dtype=int)
    n = len(t)
    if n < 4:
        return t
    pos = np.empty(n, dtype=int)
    pos[t] = np.arange(n)
    step = cost[t[:-1], t[1:]]  # step[k] = cost of the move t_k -> t_k+1
    queue = deque(t.tolist() if active is None else sorted(set(active), key=lambda v: pos[v]))
    waiting = np.zeros(n, dtype=bool)
    waiting[list(queue)] = True
    budget = MAX_PASSES * n
    while queue and budget > 0:
        budget -= 1
        node = queue.popleft()
        waiting[node] = False
        move = _best_move(cost, t, step, int(pos[node]))
        if move is None:
            continue
        i, j = move
        t[i + 1 : j + 1] = t[i + 1 : j + 1][::-1].copy()
        pos[t[i + 1 : j + 1]] = np.arange(i + 1, j + 1)
        step[i + 1 : j] = step[i + 1 : j][::-1].copy()
        step[i] = cost[t[i], t[i + 1]]
        if j < n - 1:
            step[j] = cost[t[j], t[j + 1]]
        for k in (i, i + 1, j, j + 1):
            if k < n and not waiting[t[k]]:
                waiting[t[k]] = True
                queue.append(int(t[k]))
    return t


def _best_move(cost: np.ndarray, t: np.ndarray, step: np.ndarray, p: int) -> tuple[int, int] | None:
    """The best improving 2-opt move (i, j) that removes the move t_p -> t_p+1, or None."""
    n = len(t)
    best, move = -IMPROVEMENT_M, None
    if p <= n - 3:
        # as the first move: i = p, j = p+2 .. n-1
        a, b = t[p], t[p + 1]
        delta = cost[a, t[p + 2 :]] - step[p]
        delta[:-1] += cost[b, t[p + 3 :]] - step[p + 2 :]
        k = int(np.argmin(delta))
        if delta[k] < best:
            best, move = float(delta[k]), (p, p + 2 + k)
    if p >= 2:
        # as the second move: j = p, i = 0 .. p-2 (for the last node: the free end)
        delta = cost[t[p], t[: p - 1]] - step[: p - 1]
        if p < n - 1:
            delta += cost[t[p + 1], t[1:p]] - step[p]
        k = int(np.argmin(delta))
        if delta[k] < best:
            best, move = float(delta[k]), (k, p)
    return move


def _key(a: int, b: int) -> tuple[int, int]:
    return (int(a), int(b)) if a < b else (int(b), int(a))


def _split(
    tour: np.ndarray, costs: EdgeCosts, l_max: float
) -> tuple[list[Branch], list[tuple[int, int]]]:
    """Cut the tour at blocked moves; list the swept moves longer than l_max."""
    branches: list[Branch] = []
    long_edges: list[tuple[int, int]] = []
    current = [int(tour[0])]
    for a, b in zip(tour[:-1].tolist(), tour[1:].tolist(), strict=True):
        if costs.is_free(a, b):
            current.append(b)
            if costs.dist[a, b] > l_max + LENGTH_TOLERANCE_M:
                long_edges.append((a, b))
        else:
            branches.append(Branch(tuple(current)))
            current = [b]
    branches.append(Branch(tuple(current)))
    return branches, long_edges
