"""Edges an SDG may sweep: the collision sphere swept along them touches nothing (Sec. 4, Fig. 5).

Checks are batched: the sample points of many edges go to the collision
sphere in one call, so its bounding-box prefilter runs vectorised and fcl is
asked only about samples near an obstacle.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from wipecli.coverage.collision_sphere import CollisionSphere

LENGTH_TOLERANCE_M = 1e-9
"""Pairs this much longer than l_max still count as within it (a grid's 2·r_s step is d_s)."""

COLLINEAR_TOLERANCE_M = 1e-6
"""A node whose detour |uw| + |wv| − |uv| is below this lies on the edge u–v."""

CHUNK_EDGES = 100_000
"""Edges whose swept sphere is checked at a time, so that memory stays bounded on fine
node spacings: at the finest spacing a task may ask for (1 cm on the 1.6 × 0.9 m table,
14 400 nodes, 3.2 million pairs within l_max) the sphere samples and the nodes near
each edge took 16 GB all at once."""
SPANNING_CHUNK = 20_000
"""Edges :func:`drop_spanning_edges` asks for the nodes near them at a time (there, up to
a hundred each)."""


def node_blocking(points: np.ndarray, sphere: CollisionSphere) -> np.ndarray:
    """Per node (M, 2), whether its collision sphere touches an obstacle."""
    return np.array([name is not None for name in sphere.blocking(points)], dtype=bool)


def free_edges(
    points: np.ndarray, pairs: np.ndarray, sphere: CollisionSphere, node_free: np.ndarray
) -> np.ndarray:
    """Which edges (E, 2) of ``points`` the swept collision sphere leaves free.

    Samples each edge exactly as :meth:`CollisionSphere.edge_samples` does (at
    most r_s / 2 apart, both ends included); the ends are the nodes, whose
    verdicts ``node_free`` (M,) already holds.

    Returns:
        (E,) bool, True where neither the nodes nor any sample is blocked.
    """
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    free = node_free[pairs[:, 0]] & node_free[pairs[:, 1]]
    todo = np.flatnonzero(free)
    for start in range(0, len(todo), CHUNK_EDGES):
        chunk = todo[start : start + CHUNK_EDGES]
        free[chunk] = _swept_free(points, pairs[chunk], sphere)
    return free


def _swept_free(points: np.ndarray, pairs: np.ndarray, sphere: CollisionSphere) -> np.ndarray:
    """Which edges (E, 2) between free nodes the swept sphere leaves free, all at once."""
    a = points[pairs[:, 0]]
    b = points[pairs[:, 1]]
    lengths = np.linalg.norm(b - a, axis=1)
    steps = np.maximum(1, np.ceil(lengths / (sphere.radius / 2.0)).astype(int))
    inner = steps - 1
    if inner.sum() == 0:
        return np.ones(len(pairs), dtype=bool)
    edge_of = np.repeat(np.arange(len(pairs)), inner)
    first = np.cumsum(inner) - inner
    k = np.arange(len(edge_of)) - first[edge_of] + 1
    t = (k / steps[edge_of])[:, None]
    samples = a[edge_of] + (b[edge_of] - a[edge_of]) * t
    hit = node_blocking(samples, sphere)
    return np.bincount(edge_of[hit], minlength=len(pairs)) == 0


def near_pairs(points: np.ndarray, l_max: float) -> np.ndarray:
    """Node pairs (i < j) at most l_max apart, sorted, as an (E, 2) int array."""
    if len(points) < 2:
        return np.zeros((0, 2), dtype=int)
    pairs = cKDTree(points).query_pairs(l_max + LENGTH_TOLERANCE_M, output_type="ndarray")
    pairs = np.sort(np.asarray(pairs, dtype=int).reshape(-1, 2), axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def candidate_edges(
    points: np.ndarray,
    sphere: CollisionSphere,
    l_max: float,
    node_free: np.ndarray,
    is_goal: np.ndarray,
) -> np.ndarray:
    """Free node pairs within l_max that a tree may use (Eq. 5, Sec. 4).

    Pairs of two goal nodes are left out (goals are roots, never joined to each
    other). An edge that passes over a third node whose two halves are free
    too is left out as well: sweeping its halves sweeps the same ground, and
    on a regular grid it would otherwise tie with them and let a tree skip
    nodes and sweep the same line twice.

    Args:
        points: (M, 2) node positions [m].
        sphere: The tool's collision sphere.
        l_max: The longest edge [m], d_s in the paper.
        node_free: (M,) whether each node's own sphere is free.
        is_goal: (M,) whether each node is a goal or virtual goal.

    Returns:
        (E, 2) int pairs (i < j), sorted.
    """
    pairs = near_pairs(points, l_max)
    pairs = pairs[~(is_goal[pairs[:, 0]] & is_goal[pairs[:, 1]])]
    pairs = pairs[free_edges(points, pairs, sphere, node_free)]
    return drop_spanning_edges(points, pairs)


def drop_spanning_edges(points: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Remove edges u–v that pass over a node w when u–w and w–v are edges too."""
    if len(pairs) == 0:
        return pairs
    known = np.sort(_keys(len(points), pairs[:, 0], pairs[:, 1]))
    tree = cKDTree(points)
    keep = np.ones(len(pairs), dtype=bool)
    for start in range(0, len(pairs), SPANNING_CHUNK):
        chunk = slice(start, start + SPANNING_CHUNK)
        keep[chunk] = ~_spanning(points, tree, pairs[chunk], known)
    return pairs[keep]


def _keys(m: int, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """One integer per node pair of ``m`` nodes, the same for (p, q) and (q, p)."""
    return np.minimum(p, q).astype(np.int64) * m + np.maximum(p, q)


def _spanning(
    points: np.ndarray, tree: cKDTree, pairs: np.ndarray, known: np.ndarray
) -> np.ndarray:
    """Per edge u–v of ``pairs``, whether it passes over a node w with u–w and w–v among
    the edges, whose sorted :func:`_keys` ``known`` holds."""
    drop = np.zeros(len(pairs), dtype=bool)
    a = points[pairs[:, 0]]
    b = points[pairs[:, 1]]
    half = np.linalg.norm(b - a, axis=1) / 2.0
    inside = tree.query_ball_point((a + b) / 2.0, half + COLLINEAR_TOLERANCE_M)
    edge_of = np.repeat(np.arange(len(pairs)), [len(ids) for ids in inside])
    if len(edge_of) == 0:
        return drop
    w = np.concatenate([np.asarray(ids, dtype=int) for ids in inside])
    u, v = pairs[edge_of, 0], pairs[edge_of, 1]
    du = np.linalg.norm(points[w] - points[u], axis=1)
    dv = np.linalg.norm(points[w] - points[v], axis=1)
    on_edge = (
        (du > COLLINEAR_TOLERANCE_M)
        & (dv > COLLINEAR_TOLERANCE_M)
        & (du + dv - 2.0 * half[edge_of] <= COLLINEAR_TOLERANCE_M)
    )
    e, w, u, v = edge_of[on_edge], w[on_edge], u[on_edge], v[on_edge]
    m = len(points)
    halves = _among(_keys(m, u, w), known) & _among(_keys(m, w, v), known)
    drop[e[halves]] = True
    return drop


def _among(keys: np.ndarray, known: np.ndarray) -> np.ndarray:
    """Which of ``keys`` the sorted array ``known`` holds."""
    at = np.minimum(np.searchsorted(known, keys), len(known) - 1)
    return known[at] == keys
