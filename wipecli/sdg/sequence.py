"""The order a collect tree's branches are swept in: the shortest moves the tree allows.

:mod:`~wipecli.sdg.branches` cuts a tree into branches in post-order, one subtree of
a junction after the other. The tree asks less than that. An edge must wait only for
every edge of the subtree below it (Sec. 4, Fig. 7): what a branch pushes to a
junction is carried on by the branch through it. So a branch needs only the branches
that end at one of the nodes it sweeps out of (:func:`predecessors`), and branches
of different subtrees may alternate.

:func:`interleave` uses that freedom to cut the moves between branches. A move
costs the distance [m] from where one branch ends to where the next begins, plus
:data:`TURN_WEIGHT_M_PER_RAD` times the turn [rad] from the heading it ends in to
the next one's first edge (modulo π: a footprint turned by π is the same). The
order starts nearest next: from where the tool is, the cheapest branch among those
whose predecessors are all swept. Then single branches are moved elsewhere in the
order (insertion moves, as in or-opt for the TSP) while that lowers the total and
keeps every branch after its predecessors. The branches that reach the goal keep
their order, the one :func:`~wipecli.planning.sweep_order.best_sweep_order` chose by
simulating the outcome: each pushes on what the ones before it left at the goal.
That simulation also keeps the post-order where it collects more than this order.

Measured (``python benchmarks/wholebody.py``, chopping board, collect, seeds 0..4):
performance unchanged in every plan; execution time TIAGo GRID 34.4 → 33.1 s, RRT
39.4 → 38.2 s, KDE 41.7 → 38.8 s; Panda GRID 47.2 → 43.9 s, RRT 45.0 → 42.4 s, KDE
48.3 → 44.7 s (nearest next alone: 33.2, 38.2, 39.8; 43.8, 45.6, 43.6 s). Skim keeps
the builder's order: reordered nearest next within each tree, it gained nothing
(its trees are small) and the Panda's skim RRT lost 2.4 s; with its trees
alternating too, the chopping board's skim RRT lost 1.1 pp at the Cartesian level.
"""

from __future__ import annotations

import math

import numpy as np

from wipecli.sdg.graph import Branch, Sdg, make_sdg

TURN_WEIGHT_M_PER_RAD = 0.2
"""What a turn of the tool costs against a move of it, in metres per radian.

Fitted on TIAGo's branch changes (collect, chopping board, 165 changes: change time
≈ 1.18 s + 1.25 s/m · distance + 0.71 s/rad · turn, R² 0.44), a turn of 1 rad costs
as much as 0.57 m. The Panda's changes follow neither (R² 0.05): its time goes to
the arm's posture. Mean execution time of the 15 collect plans of
``benchmarks/wholebody.py`` per robot, TIAGo / Panda: 37.14 / 44.08 s at 0.1,
36.74 / 43.67 s at 0.2, 37.33 / 46.06 s at 0.4 (post-order: 38.5 / 46.8 s)."""

MAX_PASSES = 20
"""Passes of insertion moves at most (each tries every branch at every place)."""


def interleave(sdg: Sdg, start_xy: np.ndarray, start_heading: float) -> Sdg:
    """``sdg`` with its branches reordered for shorter moves, as far as the tree allows.

    Args:
        sdg: An SDG; only a collect SDG is reordered, anything else is returned as is.
        start_xy: Where the tool starts, surface frame (x, y) [m].
        start_heading: The direction the tool would sweep in without turning [rad]:
            the footprint yaw plus π/2 (TCP +y along the motion, DESIGN §3).

    Returns:
        The SDG with the same branches, each after every branch that ends at a node
        it sweeps out of, and the branches that end at the goal in their order;
        ``sdg`` itself where no such order costs less than its own.
    """
    branches = list(sdg.branches)
    if sdg.action != "collect" or len(branches) < 3:
        return sdg
    after = predecessors(branches)
    xy = np.asarray(start_xy, dtype=float)
    first, move = _move_costs(sdg.nodes, branches, xy, float(start_heading))
    own = list(range(len(branches)))
    order = min((_nearest_next(first, move, after), own), key=lambda o: _total(first, move, o))
    order = _improved(order, first, move, after)
    if _total(first, move, order) >= _total(first, move, own) - 1e-12:
        return sdg
    return make_sdg(
        sdg.action, sdg.nodes, sdg.node_kind, [branches[k] for k in order],
        disconnected=sdg.disconnected, long_edges=sdg.long_edges, tree=sdg.tree,
        blocked_goals=sdg.blocked_goals,
    )  # fmt: skip


def predecessors(branches: list[Branch]) -> list[set[int]]:
    """Per branch, the indices of the branches that must be swept before it: those that
    end at a node it sweeps out of, and the goal branch before it (a goal branch is one
    that ends at a goal)."""
    ending: dict[int, list[int]] = {}
    for k, branch in enumerate(branches):
        ending.setdefault(branch.node_ids[-1], []).append(k)
    after = [
        {j for node in branch.node_ids[:-1] for j in ending.get(node, [])} for branch in branches
    ]
    goals = [k for k, branch in enumerate(branches) if branch.goal is not None]
    for earlier, later in zip(goals[:-1], goals[1:], strict=True):
        after[later].add(earlier)
    return after


def _move_costs(
    nodes: np.ndarray, branches: list[Branch], start_xy: np.ndarray, start_heading: float
) -> tuple[np.ndarray, np.ndarray]:
    """The cost of each branch first (from the tool's start) and of each move, [a, b]
    from the end of branch a to the start of branch b."""

    def heading(a: int, b: int) -> float:
        dx, dy = nodes[b] - nodes[a]
        return math.atan2(float(dy), float(dx))

    begin = np.array([nodes[b.node_ids[0]] for b in branches])
    end = np.array([nodes[b.node_ids[-1]] for b in branches])
    # every branch sweeps at least one edge
    into = np.array([heading(*b.node_ids[:2]) for b in branches])
    out = np.array([heading(*b.node_ids[-2:]) for b in branches])

    def turn(h_from: np.ndarray, h_to: np.ndarray) -> np.ndarray:
        d = np.mod(h_to - h_from, math.pi)
        return np.minimum(d, math.pi - d)

    first = np.linalg.norm(begin - start_xy, axis=1)
    first += TURN_WEIGHT_M_PER_RAD * turn(np.full(len(branches), start_heading), into)
    move = np.linalg.norm(begin[None, :, :] - end[:, None, :], axis=2)
    move += TURN_WEIGHT_M_PER_RAD * turn(out[:, None], into[None, :])
    return first, move


def _total(first: np.ndarray, move: np.ndarray, order: list[int]) -> float:
    return float(
        first[order[0]] + sum(move[a, b] for a, b in zip(order[:-1], order[1:], strict=True))
    )


def _nearest_next(first: np.ndarray, move: np.ndarray, after: list[set[int]]) -> list[int]:
    """From the start, always the cheapest branch whose predecessors are all swept (the
    first of equals: deterministic)."""
    swept: set[int] = set()
    order: list[int] = []
    costs = first
    while len(order) < len(after):
        ready = [k for k in range(len(after)) if k not in swept and after[k] <= swept]
        pick = min(ready, key=lambda k: costs[k])
        swept.add(pick)
        order.append(pick)
        costs = move[pick]
    return order


def _improved(
    order: list[int], first: np.ndarray, move: np.ndarray, after: list[set[int]]
) -> list[int]:
    """``order`` after insertion moves, until none lowers the total: each branch in turn
    is taken out and put back at the place that lowers the total most, among the places
    after all its predecessors and before every branch it precedes."""
    n = len(order)
    behind: list[list[int]] = [[] for _ in range(n)]
    for k, pre in enumerate(after):
        for p in pre:
            behind[p].append(k)
    # cost[a, b] of b after a, with row and column n for the start and the end (free)
    cost = np.zeros((n + 1, n + 1))
    cost[:n, :n] = move
    cost[n, :n] = first
    for _ in range(MAX_PASSES):
        improved = False
        for k in list(order):
            at = order.index(k)
            rest = order[:at] + order[at + 1 :]
            place = {b: i for i, b in enumerate(rest)}
            lo = max((place[p] + 1 for p in after[k]), default=0)
            hi = min((place[b] for b in behind[k]), default=n - 1)
            ends = np.array([n, *rest, n])  # the start, the others, the end
            gain = cost[ends[at], k] + cost[k, ends[at + 1]] - cost[ends[at], ends[at + 1]]
            j = np.arange(lo, hi + 1)  # k's place in the new order
            p, q = ends[j], ends[j + 1]
            loss = cost[p, k] + cost[k, q] - cost[p, q]
            best = int(np.argmin(loss))
            if loss[best] < gain - 1e-12 and int(j[best]) != at:
                rest.insert(int(j[best]), k)
                order, improved = rest, True
        if not improved:
            break
    return order
