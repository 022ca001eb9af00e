"""Trees rooted at goal nodes for collect and skim (Eq. 5–6, Sec. 4; DESIGN §3).

``goal_directed`` (the default) grows a minimum spanning forest from the roots
(multi-root Prim) over goal-directed weights: an edge costs more the less it
brings the tool towards its goal, so root paths run towards the goal;
``shortest_path`` grows a shortest-path forest (multi-source Dijkstra, edge
weight = length); ``mst`` grows the paper's plain minimum spanning forest.
All three run over the same free candidate edges (≤ l_max). A component that no
such edge reaches is joined by its shortest free edge of any length (a long
edge); what no free edge reaches at all is reported, never dropped.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.sdg.edges import free_edges
from wipecli.sdg.sweep_rule import SweepRule

TIE_TOLERANCE_M = 1e-9
"""Path lengths closer than this are equal (sums of equal grid steps differ in the last bits)."""

LONG_EDGE_BATCH = 64
"""Candidate long edges checked per batch, shortest first."""


def _everything(child: np.ndarray, parent: np.ndarray) -> np.ndarray:
    return np.ones(len(child), dtype=bool)


@dataclass(frozen=True)
class Forest:
    """Trees over the nodes of an SDG.

    Attributes:
        parent: (M,) the parent of each node, −1 for roots and unreached nodes.
        roots: The root node ids, in the order given.
        long_edges: (child, parent) edges longer than l_max joining otherwise
            unreachable components.
        unreached: Non-root nodes that no free edge connects to a root.
    """

    parent: np.ndarray
    roots: tuple[int, ...]
    long_edges: tuple[tuple[int, int], ...]
    unreached: tuple[int, ...]


def grow_forest(
    points: np.ndarray,
    pairs: np.ndarray,
    roots: list[int],
    tree: str,
    sphere: CollisionSphere,
    node_free: np.ndarray,
    sweep_ok: SweepRule | None = None,
) -> Forest:
    """Trees rooted at ``roots`` over the free candidate edges ``pairs`` (E, 2).

    Args:
        points: (M, 2) node positions [m].
        pairs: Free candidate edges (i < j) within l_max.
        roots: The goal nodes; every other node joins the tree of one of them.
        tree: ``goal_directed`` (Prim forest over goal-directed weights),
            ``shortest_path`` (shortest-path forest) or ``mst`` (plain Prim forest).
        sphere: The collision sphere, to check long edges.
        node_free: (M,) whether each node's own sphere is free.
        sweep_ok: Which child → parent sweeps are allowed (e.g.
            :func:`~wipecli.sdg.sweep_rule.keeps_medium_on`); default all.
    """
    sweep_ok = sweep_ok or _everything
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    grow = {
        "goal_directed": goal_weighted_forest,
        "shortest_path": shortest_path_forest,
        "mst": prim_forest,
    }[tree]
    is_root = np.zeros(len(points), dtype=bool)
    is_root[roots] = True
    long_pairs: list[tuple[int, int]] = []
    verdicts: dict[tuple[int, int], bool] = {}
    while True:
        parent = grow(points, pairs, roots, sweep_ok)
        reached = is_root | (parent >= 0)
        if reached.all():
            break
        joint = _shortest_free_edge(points, reached, sphere, node_free, verdicts, sweep_ok)
        if joint is None:
            break
        long_pairs.append(joint)
        pairs = np.vstack([pairs, np.array([sorted(joint)], dtype=int)])
    long_edges = []
    for u, v in long_pairs:
        # a joining edge within l_max is an ordinary edge (one the candidate set left out)
        if np.linalg.norm(points[u] - points[v]) > sphere.diameter:
            long_edges.append((u, v) if parent[u] == v else (v, u))
    return Forest(
        parent=parent,
        roots=tuple(roots),
        long_edges=tuple(long_edges),
        unreached=tuple(int(i) for i in np.flatnonzero(~reached)),
    )


def shortest_path_forest(
    points: np.ndarray, pairs: np.ndarray, roots: list[int], sweep_ok: SweepRule = _everything
) -> np.ndarray:
    """Parents of a shortest-path forest from ``roots`` (multi-source Dijkstra).

    Of several parents on a shortest path (within :data:`TIE_TOLERANCE_M`) a
    node takes the one nearest its goal in straight-line distance, then the
    lowest index, so root paths head for the goal and the result is
    deterministic.
    """
    m = len(points)
    parent = np.full(m, -1, dtype=int)
    if len(pairs) == 0 or not roots:
        return parent
    u, v = pairs[:, 0], pairs[:, 1]
    w = np.maximum(np.linalg.norm(points[v] - points[u], axis=1), 1e-12)
    # directed from parent to child: Dijkstra walks away from the roots, the tool towards them
    p = np.concatenate([u, v])
    c = np.concatenate([v, u])
    ww = np.concatenate([w, w])
    allowed = sweep_ok(c, p)
    p, c, ww = p[allowed], c[allowed], ww[allowed]
    graph = csr_matrix((ww, (p, c)), shape=(m, m))
    dist, _, source = dijkstra(
        graph, directed=True, indices=roots, min_only=True, return_predecessors=True
    )
    is_root = np.zeros(m, dtype=bool)
    is_root[roots] = True
    reached = np.isfinite(dist)
    # ranks order nodes by distance, roots first on ties: a parent always ranks lower
    rank = np.empty(m, dtype=int)
    rank[np.lexsort((np.arange(m), ~is_root, np.where(reached, dist, np.inf)))] = np.arange(m)
    goal_dist = np.full(m, np.inf)
    goal_dist[reached] = np.linalg.norm(points[reached] - points[source[reached]], axis=1)
    ok = (
        reached[p]
        & reached[c]
        & ~is_root[c]
        & (rank[p] < rank[c])
        & (dist[p] + ww <= dist[c] + TIE_TOLERANCE_M)
    )
    p, c = p[ok], c[ok]
    order = np.lexsort((p, goal_dist[p], c))
    p, c = p[order], c[order]
    first = np.ones(len(c), dtype=bool)
    first[1:] = c[1:] != c[:-1]
    parent[c[first]] = p[first]
    return parent


GOAL_WEIGHT = 1.0
"""γ of the goal-directed weights: an edge costs L·(1 + γ·(1 − progress / L))."""
REVERSAL_WEIGHT = 1.0
"""β of the goal-directed weights: an edge that turns back at its parent by θ > 90°
costs β·L·(−cos θ) more (see :func:`goal_weighted_forest`)."""


def goal_weighted_forest(
    points: np.ndarray, pairs: np.ndarray, roots: list[int], sweep_ok: SweepRule = _everything
) -> np.ndarray:
    """Parents of a spanning forest over goal-directed weights (DESIGN §3), grown as
    :func:`prim_forest` grows it.

    Sweeping child → parent over an edge of length L that brings the tool
    ``progress`` closer to the nearest goal (along the free edges, so around
    obstacles) costs
    L·(1 + γ·(1 − progress / L)): L straight towards the goal, (1 + γ)·L
    across, (1 + 2γ)·L away. On a regular grid, where a plain MST is decided
    by ties, the trees then run towards the goal with short hops and few overlaps.

    An edge that turns back at its parent — by θ > 90° from the parent's own edge
    towards the goal — costs β·L·(−cos θ) more (β = :data:`REVERSAL_WEIGHT`): the
    tool turns in place there, and the pile on the old leading face ends up behind
    the turned footprint and stays. Near a collect goal in a corner, where the
    sweep rule refuses the direct edges, the tree used to bring the medium past the
    goal and back: a 0.42 × 0.34 m tray with its goal 6 cm from two edges (GRID,
    brush 0.12 × 0.05 m, 250 crumbs) collected 4 % without the term, 94 % with it
    (3 % → 76 % with the goal by the far edge). Benchmarks, seeds 0..4: the
    Cartesian cells move by −0.1 to +0.9 pp; whole-body on the chopping board, the
    collect trees of RRT and KDE change a little: execution +0.4 to +2.4 s, the
    Panda's collect RRT −1.0 pp (also at its Cartesian level: a different branch
    order), TIAGo's +0.3 pp.
    """
    m = len(points)
    if not roots or len(pairs) == 0:
        return np.full(m, -1, dtype=int)
    u, v = pairs[:, 0], pairs[:, 1]
    length = np.maximum(np.linalg.norm(points[v] - points[u], axis=1), 1e-12)
    graph = csr_matrix((length, (u, v)), shape=(m, m))
    to_goal = dijkstra(graph, directed=False, indices=roots, min_only=True)
    to_goal[~np.isfinite(to_goal)] = 0.0

    def weigh(parent: np.ndarray, child: np.ndarray, length: np.ndarray) -> np.ndarray:
        progress = to_goal[child] - to_goal[parent]
        return length * (1.0 + GOAL_WEIGHT) - GOAL_WEIGHT * progress

    return prim_forest(points, pairs, roots, sweep_ok, weigh, reversal=REVERSAL_WEIGHT)


def prim_forest(
    points: np.ndarray,
    pairs: np.ndarray,
    roots: list[int],
    sweep_ok: SweepRule = _everything,
    weigh: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None = None,
    *,
    reversal: float = 0.0,
) -> np.ndarray:
    """Parents of a spanning forest grown from ``roots`` at once (multi-root Prim): the
    minimum one for fixed weights; with ``reversal`` the greedy Prim tree whose
    costs depend on the parent's own edge.

    ``weigh(parent, child, length)`` gives the cost of adding ``child`` under
    ``parent`` (default: the edge length, the paper's plain MST); ``reversal`` adds
    β·L·max(0, −cos θ) for the turn θ at the parent from the child's edge to the
    parent's own (known when the parent enters the tree). Ties go to the lower
    (child, parent) index, so the result is deterministic.
    """
    m = len(points)
    parent = np.full(m, -1, dtype=int)
    if len(pairs) == 0 or not roots:
        return parent
    u, v = pairs[:, 0], pairs[:, 1]
    w = np.linalg.norm(points[v] - points[u], axis=1)
    tail = np.concatenate([u, v])
    head = np.concatenate([v, u])
    ww = np.concatenate([w, w])
    allowed = sweep_ok(head, tail)
    tail, head, ww = tail[allowed], head[allowed], ww[allowed]
    if weigh is not None:
        ww = weigh(tail, head, ww)
    order = np.lexsort((head, tail))
    tail, head, ww = tail[order], head[order], ww[order]
    start = np.searchsorted(tail, np.arange(m + 1))
    heads, weights = head.tolist(), ww.tolist()
    in_tree = [False] * m
    heap: list[tuple[float, int, int]] = []

    def enter(node: int) -> None:
        in_tree[node] = True
        ks = [k for k in range(start[node], start[node + 1]) if not in_tree[heads[k]]]
        extra = np.zeros(len(ks))
        if reversal > 0.0 and parent[node] >= 0 and ks:
            onward = points[parent[node]] - points[node]
            incoming = points[node] - points[[heads[k] for k in ks]]  # (K, 2), child → node
            length = np.maximum(np.linalg.norm(incoming, axis=1), 1e-12)
            cos = incoming @ onward / (length * max(float(np.linalg.norm(onward)), 1e-12))
            extra = reversal * length * np.maximum(0.0, -cos)
        for k, more in zip(ks, extra.tolist(), strict=True):
            heapq.heappush(heap, (weights[k] + more, heads[k], node))

    for root in roots:
        in_tree[root] = True
    for root in roots:
        enter(root)
    while heap:
        _, child, via = heapq.heappop(heap)
        if in_tree[child]:
            continue
        parent[child] = via
        enter(child)
    return parent


def _shortest_free_edge(
    points: np.ndarray,
    reached: np.ndarray,
    sphere: CollisionSphere,
    node_free: np.ndarray,
    verdicts: dict[tuple[int, int], bool],
    sweep_ok: SweepRule,
) -> tuple[int, int] | None:
    """The shortest free, allowed edge (unreached, reached) of any length, or None."""
    out = np.flatnonzero(~reached & node_free)
    inside = np.flatnonzero(reached & node_free)
    if len(out) == 0 or len(inside) == 0:
        return None
    d = np.linalg.norm(points[out][:, None, :] - points[inside][None, :, :], axis=2).ravel()
    order = np.argsort(d, kind="stable")
    pairs = np.column_stack([np.repeat(out, len(inside)), np.tile(inside, len(out))])[order]
    pairs = pairs[sweep_ok(pairs[:, 0], pairs[:, 1])]
    for lo in range(0, len(pairs), LONG_EDGE_BATCH):
        batch = pairs[lo : lo + LONG_EDGE_BATCH]
        todo = [k for k, (a, b) in enumerate(batch) if (int(a), int(b)) not in verdicts]
        if todo:
            free = free_edges(points, batch[todo], sphere, node_free)
            for k, ok in zip(todo, free, strict=True):
                verdicts[(int(batch[k, 0]), int(batch[k, 1]))] = bool(ok)
        for a, b in batch:
            if verdicts[(int(a), int(b))]:
                return int(a), int(b)
    return None
