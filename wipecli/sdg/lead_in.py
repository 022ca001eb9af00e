"""Lead-ins: a pushing branch touches down behind its leaf, so it sweeps what lies behind it.

Coverage leaves the particles within r_s of a node to that node's edges: GRID
spaces its nodes r_s apart, RRT steps r_s, KDE merges peaks closer than r_s. A
collect or skim branch starts at a leaf (:mod:`~wipecli.sdg.branches`), where the
footprint's trailing edge lies b/2 behind the TCP (the long side a leads, DESIGN
§3), and no edge sweeps the leaf's far side: what lies between b/2 and r_s
behind a leaf stays where it is. :func:`with_lead_ins` therefore starts such a
branch at a ``lead_in`` node up to r_s − b/2 behind its leaf, against the
branch's first edge, so the trailing edge starts up to r_s behind the leaf: just
far enough to take the farthest particle of the medium that lies there, within
the footprint's width. A branch with no particle there gets none (a lead-in
costs execution time). The lead-in is shortened where the TCP would leave the
surface or the swept collision sphere would touch an obstacle (the longest free
length, by bisection), and left out when less than :data:`MIN_LEAD_IN_M` remains.

Measured when this was introduced (mean performance over seeds 0..4 without → with):
``benchmarks/cartesian.py``, chopping board collect GRID/RRT/KDE 97.0/92.0/95.8 →
97.0/93.0/96.4 %, skim 96.4/92.3/96.3 → 96.4/94.1/96.6 %; table collect 90.7/73.7/88.1
→ 91.4/74.5/88.1 %, skim 91.6/72.8/86.7 → 92.2/74.1/86.8 %; windshield skim
99.9/95.3/98.4 → 100.0/97.3/98.8 %, collect within 0.1 pp; paths up to 10 % longer.
``benchmarks/wholebody.py``, TIAGo: collect RRT 92.0 → 93.0 %, KDE 95.8 → 96.4 %, skim
RRT 91.7 → 94.0 %, KDE 95.5 → 96.3 %, GRID unchanged; execution time of the GRID cells
+0.0 and +0.1 s, of the others −1.7 to +3.5 s, mostly the random IK draws reshuffled:
under another motion seed the same tasks without → with lead-ins moved −22 to +11 s per
plan, and Panda's 30 collect and skim plans took 228.5 → 227.4 s in all. On seeds the
choice was not made on (5..9, TIAGo, collect and skim, 3 strategies, 30 plans): mean
performance 96.76 → 97.47 %, execution time 1077.5 → 1077.4 s in all. Lead-ins
behind every leaf, particles there or not, gained more (the chopping board's collect
KDE 96.7 %, skim KDE 96.9 %) but cost TIAGo's cells 0.8–2.3 s each.
"""

from __future__ import annotations

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Branch, Sdg, make_sdg

MIN_LEAD_IN_M = 0.005
"""A lead-in shorter than this [m] is left out: it would sweep next to nothing."""
BISECTIONS = 6
"""Halvings of a blocked lead-in's length: its free length to within 1/64 of the whole."""


def lead_in_length(sphere: CollisionSphere, footprint: tuple[float, float]) -> float:
    """r_s − b/2 [m]: how far behind its leaf a pushing branch touches down."""
    return sphere.radius - float(footprint[1]) / 2.0


def with_lead_ins(
    sdg: Sdg,
    surface: Surface,
    sphere: CollisionSphere,
    footprint: tuple[float, float],
    particles: np.ndarray,
) -> Sdg:
    """``sdg`` with a lead-in node before the leaf of each branch that needs one (see the
    module docstring).

    Args:
        sdg: A collect or skim SDG; any other is returned as is.
        surface: The surface it lies on; a lead-in keeps the TCP within its bounds.
        sphere: The tool's collision sphere; the lead-in's swept sphere must be free.
        footprint: The tool's area of effect (a, b) [m].
        particles: (N, 2) the medium's particles on the surface, surface frame [m].

    Returns:
        The SDG with one ``lead_in`` node per branch that has particles behind its leaf
        and room to reach them, appended after the other nodes and swept first by its
        branch; ``sdg`` itself where no branch gets one.
    """
    longest = lead_in_length(sphere, footprint)
    if sdg.action not in ("collect", "skim") or longest < MIN_LEAD_IN_M:
        return sdg
    xy = np.asarray(particles, dtype=float).reshape(-1, 2)
    nodes = [np.asarray(p, dtype=float) for p in sdg.nodes]
    kinds = list(sdg.node_kind)
    branches = []
    for branch in sdg.branches:
        ids = branch.node_ids
        start = None
        if len(ids) >= 2:
            start = _lead_in(nodes[ids[0]], nodes[ids[1]], xy, footprint, longest, surface, sphere)
        if start is None:
            branches.append(branch)
            continue
        nodes.append(start)
        kinds.append("lead_in")
        branches.append(Branch((len(nodes) - 1, *ids), branch.goal))
    if len(nodes) == len(sdg.nodes):
        return sdg
    return make_sdg(
        sdg.action, np.array(nodes), kinds, branches, disconnected=sdg.disconnected,
        long_edges=sdg.long_edges, tree=sdg.tree, blocked_goals=sdg.blocked_goals,
    )  # fmt: skip


def _lead_in(
    leaf: np.ndarray,
    ahead: np.ndarray,
    particles: np.ndarray,
    footprint: tuple[float, float],
    longest: float,
    surface: Surface,
    sphere: CollisionSphere,
) -> np.ndarray | None:
    """Where the branch from ``leaf`` towards ``ahead`` touches down, or None for the leaf."""
    back = leaf - ahead
    norm = float(np.linalg.norm(back))
    if norm == 0.0:
        return None
    back = back / norm
    width, depth = float(footprint[0]), float(footprint[1])
    rel = particles - leaf
    behind = rel @ back - depth / 2.0  # how far behind the trailing edge at the leaf
    side = np.abs(rel @ np.array([-back[1], back[0]]))
    left = (behind > 0.0) & (behind <= longest) & (side <= width / 2.0)
    if not left.any():
        return None
    reach = _free_length(leaf, back, float(behind[left].max()), surface, sphere)
    return None if reach < MIN_LEAD_IN_M else leaf + reach * back


def _free_length(
    leaf: np.ndarray, back: np.ndarray, length: float, surface: Surface, sphere: CollisionSphere
) -> float:
    """How far up to ``length`` from ``leaf`` along the unit ``back`` the TCP stays on the
    surface and the swept sphere free [m] (0 where less than :data:`MIN_LEAD_IN_M` is)."""
    reach = min(length, float(surface.room(leaf, back)[0]))
    if reach < MIN_LEAD_IN_M:
        return 0.0
    if sphere.edge_blocking(leaf + reach * back, leaf) is None:
        return reach
    free, blocked = 0.0, reach
    for _ in range(BISECTIONS):
        middle = (free + blocked) / 2.0
        if sphere.edge_blocking(leaf + middle * back, leaf) is None:
            free = middle
        else:
            blocked = middle
    return free
