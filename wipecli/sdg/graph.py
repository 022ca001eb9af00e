"""The Semantic Directed Graph of one wiping action (paper Sec. 4, Fig. 7).

An SDG holds the nodes of a surface (coverage nodes first, then the collect
goal node or the skim virtual goal nodes), the directed edges that are swept
in contact, and those edges grouped into ordered branches: each branch is one
continuous contact motion from its first node to its last; between branches
the tool lifts off and transits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.surface import Surface

NODE_KINDS: tuple[str, ...] = ("coverage", "goal", "virtual_goal", "lead_in")
"""What a node of an SDG is: placed by coverage, the collect goal n_g, a skim virtual goal,
or where a pushing branch touches down behind its leaf (:mod:`~wipecli.sdg.lead_in`)."""
GOAL_KINDS: tuple[str, ...] = ("goal", "virtual_goal")
"""The goals' kinds: the collect goal n_g and the skim virtual goals (:attr:`Sdg.goal_ids`)."""

TREES: tuple[str, ...] = ("goal_directed", "shortest_path", "mst")
"""Tree builders for collect and skim (DESIGN §3 "Trees for collect and skim"):
``goal_directed`` is an MST over goal-directed weights rooted at the goal(s),
``shortest_path`` a shortest-path tree, ``mst`` the paper's plain minimum
spanning tree (Eq. 5, Sec. 4)."""


@dataclass(frozen=True)
class Branch:
    """One contact motion of an SDG: nodes swept in order (paper Sec. 5.1).

    Attributes:
        node_ids: Indices into ``Sdg.nodes``, swept from the first to the last.
        goal: The index of the goal or virtual goal node the branch ends at, or
            None when it ends at a junction (or, for absorb, anywhere).
    """

    node_ids: tuple[int, ...]
    goal: int | None = None

    @property
    def edges(self) -> tuple[tuple[int, int], ...]:
        """The directed edges of the branch, in sweep order."""
        return tuple(zip(self.node_ids[:-1], self.node_ids[1:], strict=True))


@dataclass(frozen=True)
class Sdg:
    """A Semantic Directed Graph (paper Sec. 4, Fig. 7, Eq. 4–6).

    Attributes:
        action: ``absorb``, ``collect`` or ``skim``.
        nodes: (M, 2) surface-frame positions [m]: coverage nodes first (in
            the order given), then the goal node (collect) or the virtual goal
            nodes (skim), then the lead-ins (collect, skim); read-only.
        node_kind: Per node, one of :data:`NODE_KINDS`.
        edges: The directed edges swept in contact, in execution order.
        branches: The contact motions in execution order.
        disconnected: Coverage nodes that no free edge connects to the graph;
            they are in no branch.
        long_edges: Swept edges longer than l_max = d_s: for collect and skim
            the edges that connect otherwise disconnected nodes, for absorb the
            tour's long moves.
        tree: ``goal_directed`` or ``mst`` (collect, skim), None for absorb.
        blocked_goals: Goal positions (x, y) [m] whose collision sphere touches
            an obstacle, with that obstacle's name: the collect goal is kept as
            a node all the same, such skim virtual goals are dropped.
    """

    action: str
    nodes: np.ndarray
    node_kind: tuple[str, ...]
    edges: tuple[tuple[int, int], ...]
    branches: tuple[Branch, ...]
    disconnected: tuple[int, ...] = ()
    long_edges: tuple[tuple[int, int], ...] = ()
    tree: str | None = None
    blocked_goals: tuple[tuple[tuple[float, float], str], ...] = ()

    def __post_init__(self) -> None:
        self.nodes.setflags(write=False)

    @property
    def coverage_ids(self) -> tuple[int, ...]:
        """Indices of the coverage nodes."""
        return tuple(i for i, kind in enumerate(self.node_kind) if kind == "coverage")

    @property
    def goal_ids(self) -> tuple[int, ...]:
        """Indices of the goal and virtual goal nodes."""
        return tuple(i for i, kind in enumerate(self.node_kind) if kind in GOAL_KINDS)

    def branch_points(self, branch: Branch) -> np.ndarray:
        """(L, 2) surface-frame positions [m] of a branch's nodes, in sweep order."""
        return self.nodes[list(branch.node_ids)]

    @property
    def length_m(self) -> float:
        """Total length of the swept edges [m] (the SDG's Cartesian contact distance)."""
        if not self.edges:
            return 0.0
        ids = np.asarray(self.edges, dtype=int)
        return float(np.linalg.norm(self.nodes[ids[:, 1]] - self.nodes[ids[:, 0]], axis=1).sum())

    def to_json(self) -> dict[str, Any]:
        """The SDG as plain JSON types: what ``sdg.json`` holds."""
        return {
            "action": self.action,
            "tree": self.tree,
            "nodes": [
                {"id": i, "xy": [float(x), float(y)], "kind": kind}
                for i, ((x, y), kind) in enumerate(zip(self.nodes, self.node_kind, strict=True))
            ],
            "edges": [[int(a), int(b)] for a, b in self.edges],
            "branches": [
                {"nodes": [int(i) for i in b.node_ids], "goal": b.goal} for b in self.branches
            ],
            "disconnected": [int(i) for i in self.disconnected],
            "long_edges": [[int(a), int(b)] for a, b in self.long_edges],
            "blocked_goals": [
                {"xy": [float(x), float(y)], "obstacle": name}
                for (x, y), name in self.blocked_goals
            ],
            "length_m": self.length_m,
        }


def make_sdg(
    action: str,
    nodes: np.ndarray,
    node_kind: Sequence[str],
    branches: Sequence[Branch],
    **fields: Any,
) -> Sdg:
    """An :class:`Sdg` whose ``edges`` are those of ``branches`` in order."""
    nodes = np.array(nodes, dtype=float).reshape(-1, 2)
    edges = tuple(edge for branch in branches for edge in branch.edges)
    return Sdg(action, nodes, tuple(node_kind), edges, tuple(branches), **fields)


class SdgBuilder(Protocol):
    """The signature every SDG builder of the action library shares (DESIGN §1 stage 5)."""

    def __call__(
        self,
        nodes: np.ndarray,
        surface: Surface,
        sphere: CollisionSphere,
        start_xy: np.ndarray,
        tree: str = "goal_directed",
        *,
        footprint: tuple[float, float] | None = None,
    ) -> Sdg:
        """Build the SDG over valid coverage nodes (K, 2) [m] of ``surface``."""
        ...


def check_tree(tree: str) -> None:
    """Raise ValueError naming the valid trees if ``tree`` is not one of :data:`TREES`."""
    if tree not in TREES:
        raise ValueError(f"unknown tree '{tree}'; valid trees: {', '.join(TREES)}")
