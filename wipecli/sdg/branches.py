"""Branches of a tree: the order its edges are swept in (Sec. 4 Fig. 7, Sec. 5.1).

Each branch runs from a leaf towards the root (paper Sec. 5.1: "starting from
a leaf node and expanding backward to the branch's root node"). Subtrees are
swept in post-order, so an edge is swept only after every edge below it. At
each node the child whose edge is most collinear with the node's own edge to
its parent (the smallest turn) comes last; a branch passes through a node only
when it arrives from that last child, otherwise it ends there. What a branch
pushes to such a junction is carried on later by the sweep through it; every
edge is swept exactly once and a tree's final branch ends at its root.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from wipecli.sdg.graph import Branch


def forest_branches(
    parent: np.ndarray,
    roots: Sequence[int],
    points: np.ndarray,
    root_directions: Sequence[np.ndarray | None],
    start_xy: np.ndarray,
) -> list[list[Branch]]:
    """The branches of each tree of a forest, in sweep order.

    Args:
        parent: (M,) the parent of every node, −1 for roots and unreached nodes.
        roots: The roots, goal or virtual goal nodes.
        points: (M, 2) node positions [m].
        root_directions: Per root, the direction the medium should leave it in
            (a skim edge's outward normal), so the root's last child is the
            most collinear with it; None (collect) orders the root's children
            by angle around it instead, starting at the side nearer ``start_xy``.
        start_xy: Where the tool starts (x, y) [m].

    Returns:
        Per root, its tree's branches; those that end at the root carry it as
        their ``goal``.
    """
    order = _child_order(parent, roots, points, root_directions, start_xy)
    return [_branches(parent, int(root), order) for root in roots]


def _child_order(
    parent: np.ndarray,
    roots: Sequence[int],
    points: np.ndarray,
    root_directions: Sequence[np.ndarray | None],
    start_xy: np.ndarray,
) -> dict[int, list[int]]:
    """Per node, its children in sweep order: the straightest continuation last."""
    child = np.flatnonzero(parent >= 0)
    up = parent[child]
    out = np.zeros_like(points)
    has_up = parent >= 0
    out[has_up] = points[parent[has_up]] - points[has_up]
    for root, direction in zip(roots, root_directions, strict=True):
        if direction is not None:
            out[root] = direction
    straight = np.sum(_unit(points[up] - points[child]) * _unit(out[up]), axis=1)
    ranked = np.lexsort((child, straight, up))
    order: dict[int, list[int]] = {}
    for c, node in zip(child[ranked].tolist(), up[ranked].tolist(), strict=True):
        order.setdefault(node, []).append(c)
    for root, direction in zip(roots, root_directions, strict=True):
        if direction is None and root in order:
            order[root] = _around(points, root, order[root], start_xy)
    return order


def _branches(parent: np.ndarray, root: int, order: dict[int, list[int]]) -> list[Branch]:
    """Post-order DFS from ``root``, cutting branches at junctions."""
    branches: list[Branch] = []
    carry: dict[int, list[int]] = {}
    stack: list[tuple[int, int]] = [(root, 0)]
    while stack:
        node, i = stack[-1]
        kids = order.get(node, [])
        if i < len(kids):
            stack[-1] = (node, i + 1)
            stack.append((kids[i], 0))
            continue
        stack.pop()
        if node == root:
            continue
        path = carry.pop(node, [])
        path.append(node)
        up = int(parent[node])
        if up == root or order[up][-1] != node:
            path.append(up)
            branches.append(Branch(tuple(path), goal=root if up == root else None))
        else:
            carry[up] = path
    return branches


def _unit(vectors: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > 0)


def _around(points: np.ndarray, node: int, kids: list[int], start_xy: np.ndarray) -> list[int]:
    """Children ordered by angle around ``node``, from the widest gap, nearer end first."""
    rel = points[kids] - points[node]
    angle = np.arctan2(rel[:, 1], rel[:, 0])
    ranked = [kids[k] for k in np.lexsort((kids, angle))]
    a = np.sort(angle)
    gaps = np.diff(np.append(a, a[0] + 2.0 * math.pi))
    cut = int(np.argmax(gaps)) + 1
    ranked = ranked[cut:] + ranked[:cut]
    d_first = np.linalg.norm(points[ranked[0]] - start_xy)
    d_last = np.linalg.norm(points[ranked[-1]] - start_xy)
    return ranked[::-1] if d_last < d_first else ranked
