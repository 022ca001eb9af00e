"""What a base pose is worth to a wiping action: the share of its medium it can move.

A base pose that reaches most coverage nodes may still be worth nothing: a skim
whose edge lies beyond the arm's reach pushes everything to within a few
centimetres of the edge and off none of it, and a collect whose goal is out of
reach leaves its pile short of the goal. The paper (Sec. 5.2) gives each cluster
of nodes a base pose that reaches all of them; with one pose for the whole task
(until such clusters land) a pose is valued by the particles whose whole way to
the goal it reaches:

- each particle belongs to its nearest coverage node that a branch sweeps (within
  d_s of it; farther ones no node moves);
- absorb: a node's particles count when the node is reachable;
- collect and skim: when the node and every node after it on its branches to
  the tree's goal (the goal or the skim edge's virtual goal included) are
  reachable, for the medium travels that whole way;
- the actions of a goal count alike: a pose is worth the mean of their shares.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Sdg

FLOOR_TOLERANCE = 1e-9
"""Shares within this of each other count as equal where :func:`share` weighs one against
a floor: float sums of the same particles in another order may differ by that."""


@dataclass(frozen=True)
class PlacementTarget:
    """The SDG nodes one wiping action needs a base pose to reach, and what each is worth.

    Attributes:
        surface: The surface the action wipes.
        nodes: (M, 2) every SDG node, surface frame [m].
        weights: (M,) the particles that belong to each node (0 for goal nodes).
        needs: Per node, the node ids that must all be reachable for its particles to
            count: itself and, for a tree, the rest of its way to the goal.
        tool: The tool the action wipes with (whose collision model checks the robot
            at its nodes), or None for the one the robot holds.
    """

    surface: Surface
    nodes: np.ndarray
    weights: np.ndarray
    needs: tuple[np.ndarray, ...]
    tool: str | None = None

    def value(
        self,
        reaches: Callable[[int], bool],
        ways: bool = True,
        give_up: Callable[[float], bool] | None = None,
    ) -> float:
        """The particles counted when ``reaches(i)`` tells whether node i is reachable:
        those of the nodes whose whole way is reachable (or, without ``ways``, that are
        reachable themselves).

        Each node is asked at most once, and a node's way is asked from the goal end
        (shared by many nodes' ways), stopping at the first node out of reach. With
        ``give_up``, told the particles lost so far after each loss, the count stops
        where it says so, and what was counted until then is returned.
        """
        known: dict[int, bool] = {}

        def reachable(i: int) -> bool:
            if i not in known:
                known[i] = bool(reaches(i))
            return known[i]

        counted = lost = 0.0
        for i in np.flatnonzero(self.weights > 0.0):
            if all(reachable(int(j)) for j in (self.needs[i][::-1] if ways else (i,))):
                counted += self.weights[i]
            else:
                lost += self.weights[i]
                if give_up is not None and give_up(float(lost)):
                    break
        return float(counted)

    def value_of(self, reached: np.ndarray, ways: bool = True) -> float:
        """:meth:`value` when whether each node is reachable is known already: ``reached``,
        one boolean per node (a base pose's reach band, say), counted in one pass.

        The same number as :meth:`value` gives (the weights are whole particle counts,
        so their sums do not depend on the order they are added in).
        """
        counted_ids, flat, starts = self._ways if ways else self._selves
        if not len(counted_ids):
            return 0.0
        whole_way = np.logical_and.reduceat(np.asarray(reached, dtype=bool)[flat], starts)
        return float(np.sum(self.weights[counted_ids][whole_way]))

    @cached_property
    def _ways(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nodes with particles, their ways laid end to end, and where each way
        starts in that: what :meth:`value_of` reduces over."""
        ids = np.flatnonzero(self.weights > 0.0)
        ways = [self.needs[i] for i in ids]
        lengths = np.array([len(w) for w in ways], dtype=int)
        flat = np.concatenate(ways).astype(int) if len(ways) else np.zeros(0, dtype=int)
        return ids, flat, np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(int)

    @cached_property
    def _selves(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """As :attr:`_ways` with each node's way only itself (``ways=False``)."""
        ids = np.flatnonzero(self.weights > 0.0)
        return ids, ids, np.arange(len(ids))


def placement_target(
    surface: Surface, sdg: Sdg, particles_xy: np.ndarray, reach_m: float, tool: str | None = None
) -> PlacementTarget:
    """The :class:`PlacementTarget` of an action's SDG over its medium's particles.

    Args:
        surface: The surface wiped.
        sdg: The action's SDG.
        particles_xy: (N, 2) the medium's particles, surface frame [m].
        reach_m: How far from a coverage node its particles may lie [m] (d_s).
        tool: The action's tool (:attr:`PlacementTarget.tool`).
    """
    nodes = np.asarray(sdg.nodes, dtype=float).reshape(-1, 2)
    # a node in no branch (disconnected) is never swept: its particles are nobody's
    swept = {i for branch in sdg.branches for i in branch.node_ids}
    coverage = np.array([i for i in sdg.coverage_ids if i in swept], dtype=int)
    weights = np.zeros(len(nodes))
    xy = np.asarray(particles_xy, dtype=float).reshape(-1, 2)
    if len(coverage) and len(xy):
        d = np.linalg.norm(xy[:, None, :] - nodes[coverage][None, :, :], axis=2)
        nearest = np.argmin(d, axis=1)
        near = d[np.arange(len(xy)), nearest] <= reach_m
        np.add.at(weights, coverage[nearest[near]], 1.0)
    if weights.sum() == 0.0:
        weights[coverage] = 1.0  # no particle near any node: every node alike
    if sdg.action == "absorb":
        return PlacementTarget(
            surface, nodes, weights, tuple(np.array([i]) for i in range(len(nodes))), tool
        )
    after = np.full(len(nodes), -1)
    for branch in sdg.branches:
        for a, b in branch.edges:
            after[a] = b
    needs = []
    for i in range(len(nodes)):
        way, node = [i], after[i]
        while node >= 0 and len(way) <= len(nodes):
            way.append(int(node))
            node = after[node]
        needs.append(np.array(way))
    return PlacementTarget(surface, nodes, weights, tuple(needs), tool)


def share(
    targets: Sequence[PlacementTarget],
    reaches: Callable[[int, int], bool],
    ways: bool = True,
    *,
    floor: float | None = None,
    beat: bool = False,
) -> float:
    """The mean over the targets of the share [0, 1] of each one's particles counted
    (:meth:`PlacementTarget.value`), when ``reaches(t, i)`` tells whether node i of
    target t is reachable.

    Each wiping action counts alike, whatever its particle count: a pose that serves a
    goal's every action in part beats one that serves its larger medium alone.

    With ``floor`` (the best share so far), the count stops as soon as the share can
    no longer reach ``floor`` or, with ``beat`` (a tie would lose), exceed it (shares
    within :data:`FLOOR_TOLERANCE` of each other count as equal, and the callers weigh
    shares so too), and a number below ``floor`` is returned instead (given a target
    with particles): a candidate that cannot win is not measured to the end.
    ``reaches`` is then asked a first part of what it is asked without, perhaps
    nothing.
    """
    counted = [(k, t) for k, t in enumerate(targets) if t.weights.sum() > 0.0]
    shares: list[float] = []
    for k, t in counted:
        whole = float(t.weights.sum())
        give_up = None
        if floor is not None:
            ahead = len(counted) - len(shares) - 1
            give_up = _hopeless(floor, beat, sum(shares), ahead, whole, len(counted))
            if give_up(0.0):
                return floor - 2.0 * FLOOR_TOLERANCE
        shares.append(t.value(lambda i, k=k: reaches(k, i), ways, give_up) / whole)
        if give_up is not None and give_up(whole - shares[-1] * whole):
            return min(sum(shares) / len(counted), floor - 2.0 * FLOOR_TOLERANCE)
    return sum(shares) / len(shares) if shares else 0.0


def share_of(
    targets: Sequence[PlacementTarget], reached: Sequence[np.ndarray], ways: bool = True
) -> float:
    """:func:`share` (without a floor) when whether each node is reachable is known:
    ``reached[k]`` one boolean per node of target k (:meth:`PlacementTarget.value_of`)."""
    shares = [
        t.value_of(r, ways) / float(t.weights.sum())
        for t, r in zip(targets, reached, strict=True)
        if t.weights.sum() > 0.0
    ]
    return sum(shares) / len(shares) if shares else 0.0


def _hopeless(
    floor: float, beat: bool, done: float, ahead: int, whole: float, count: int
) -> Callable[[float], bool]:
    """Whether, with ``lost`` of a target's ``whole`` particles lost, the mean share of
    ``count`` targets cannot reach ``floor`` (or, with ``beat``, exceed it) even if the
    rest of this target and all ``ahead`` targets after it count in full; ``done`` is
    the sum of the shares before it."""

    def hopeless(lost: float) -> bool:
        best_case = (done + (whole - lost) / whole + ahead) / count
        if beat:
            return best_case <= floor + FLOOR_TOLERANCE
        return best_case < floor - FLOOR_TOLERANCE

    return hopeless
