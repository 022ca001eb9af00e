"""RRT coverage: the nodes of a rapidly exploring random tree (paper Sec. 4, Fig. 6 middle).

The tree grows in the surface rectangle from a root near the surface centre
(the valid point nearest it). Each iteration samples q_rand uniformly in the
rectangle, finds the nearest tree node q_near and extends towards q_rand by
at most the maximal expansion length q_delta (the paper's r_s): q_new = q_rand
when it lies within q_delta of q_near, else the point q_delta from q_near
towards q_rand. q_new joins the tree when its collision sphere is free and
the sphere swept along q_near -> q_new is free (sampled as
:meth:`CollisionSphere.edge_samples`).

Two rules keep the node set a coverage rather than a dense cloud, with node
counts and Cartesian distances like GRID's as the paper reports: a q_new
closer than ``MIN_SPACING`` * q_delta to a tree node is skipped (the region is
already explored), and a q_new whose own sphere is blocked is recorded as a
rejected node only when no recorded rejection lies within
``REJECTED_SPACING`` * q_delta. (Skipping every q_rand nearer than q_delta
instead leaves a covering of radius q_delta, about 2/3 of GRID's node count
on the chopping board.) A q_new whose node is free but whose edge is blocked
is dropped, not recorded: its sphere touches nothing.

Sampling is biased to the unexplored region, as the paper's "biased to
explore uncovered regions" suggests: each iteration draws up to ``REDRAWS``
uniform samples and takes as q_rand the first that lies farther than q_delta
from every tree node (the first draw if none does). With plain uniform
sampling most of the 400 iterations on the large table land in explored
space and are skipped, leaving a quarter of the crumbs beyond every node.

Only the nodes are returned, in the order they joined; as in the paper, the
tree's edges are not used to derive wiping motions.
"""

from __future__ import annotations

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.coverage.grid import grid_points
from wipecli.coverage.nodes import CoverageNodes
from wipecli.coverage.strategy import CoverageInput

NAME = "rrt"

MIN_SPACING = 0.7
"""A new node closer than this fraction of q_delta to a tree node is skipped."""

REJECTED_SPACING = 0.5
"""A blocked q_new within this fraction of q_delta of a recorded rejection is not recorded again."""

REDRAWS = 32
"""Draws per iteration: q_rand is the first of them farther than q_delta from every node.

Measured on the table when this was chosen (seeds 0..4, absorb / collect / skim;
today's figures are in ``benchmarks/results/cartesian.md``): 1 draw (plain
uniform sampling) 73.5 / 61.1 / 64.1 %, 8 draws 83.8 / 62.1 / 71.9 %, 32 draws
83.2 / 73.8 / 72.1 %."""

_ROOT_BATCH = 256
"""Root candidates checked per collision call while searching outward from the centre."""


def find_root(
    sphere: CollisionSphere, size: np.ndarray, resolution: float
) -> tuple[np.ndarray | None, list[tuple[np.ndarray, str]]]:
    """The valid point nearest the surface centre.

    Searches the centre, then grid points at ``resolution`` [m] in order of
    their distance from the centre.

    Returns:
        The root (or None if every point is blocked) and the centre as a rejected
        node with its obstacle if the centre itself is blocked.
    """
    centre = size / 2.0
    points = grid_points(size, resolution)
    points = np.vstack([centre, points[np.argsort(np.linalg.norm(points - centre, axis=1))]])
    rejected: list[tuple[np.ndarray, str]] = []
    for start in range(0, len(points), _ROOT_BATCH):
        batch = points[start : start + _ROOT_BATCH]
        blocking = sphere.blocking(batch)
        if start == 0 and blocking[0] is not None:
            rejected.append((centre, blocking[0]))
        for point, name in zip(batch, blocking, strict=True):
            if name is None:
                return point.copy(), rejected
    return None, rejected


def rrt_nodes(inp: CoverageInput) -> CoverageNodes:
    """RRT nodes with step q_delta = ``options.rrt.step`` (default r_s).

    Draws ``options.rrt.iterations`` samples q_rand from ``inp.rng``; the same
    generator state gives the same nodes.

    Args:
        inp: The coverage input; its particles are not used.

    Returns:
        The tree's nodes (valid, root first) and the recorded rejected nodes.
    """
    sphere = inp.sphere
    size = inp.size
    step = inp.options.rrt.step or sphere.radius
    iterations = inp.options.rrt.iterations
    root, rejected = find_root(sphere, size, step / 4.0)
    rejected_xy = [p for p, _ in rejected]
    rejected_by = [name for _, name in rejected]
    if root is None:
        return CoverageNodes(
            strategy=NAME,
            valid=np.empty((0, 2)),
            rejected=np.asarray(rejected_xy, dtype=float).reshape(-1, 2),
            rejected_by=tuple(rejected_by),
        )
    nodes = np.empty((iterations + 1, 2))
    nodes[0] = root
    count = 1
    min_gap2 = (MIN_SPACING * step) ** 2
    rejected_gap2 = (REJECTED_SPACING * step) ** 2
    draws = inp.rng.random((iterations, REDRAWS, 2)) * size
    for candidates in draws:
        q_rand = _unexplored(candidates, nodes[:count], step)
        offsets = nodes[:count] - q_rand
        dist2 = np.einsum("ij,ij->i", offsets, offsets)
        near = int(np.argmin(dist2))
        distance = float(np.sqrt(dist2[near]))
        q_near = nodes[near]
        q_new = q_rand if distance <= step else q_near + (q_rand - q_near) * (step / distance)
        gaps = nodes[:count] - q_new
        if np.einsum("ij,ij->i", gaps, gaps).min() < min_gap2:
            continue
        # the swept samples end at q_new itself, so one call checks the node and the edge
        blocking = sphere.blocking(sphere.edge_samples(q_near, q_new))
        if blocking[-1] is not None:
            if not rejected_xy or (
                np.sum((np.asarray(rejected_xy) - q_new) ** 2, axis=1).min() >= rejected_gap2
            ):
                rejected_xy.append(q_new)
                rejected_by.append(blocking[-1])
            continue
        if any(name is not None for name in blocking):
            continue
        nodes[count] = q_new
        count += 1
    return CoverageNodes(
        strategy=NAME,
        valid=nodes[:count].copy(),
        rejected=np.asarray(rejected_xy, dtype=float).reshape(-1, 2),
        rejected_by=tuple(rejected_by),
    )


def _unexplored(candidates: np.ndarray, nodes: np.ndarray, step: float) -> np.ndarray:
    """The first candidate farther than ``step`` from every node, else the first candidate."""
    offsets = candidates[:, None, :] - nodes[None, :, :]
    far = np.einsum("ijk,ijk->ij", offsets, offsets).min(axis=1) > step * step
    return candidates[int(np.argmax(far))] if far.any() else candidates[0]
