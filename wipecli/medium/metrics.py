"""Task performance and Cartesian distance of a wiping action (Sec. 6, Eq. 4-6; DESIGN §3).

Performances are fractions in [0, 1] of the medium's N particles. A medium
with no particles is trivially done: every performance of an empty medium is
1.0 (there is nothing left to absorb, collect or skim).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from wipecli.medium.contact import ToolSamples
from wipecli.medium.particles import SURFACE_EDGES, Particles, ParticleState


def absorb_performance(particles: Particles) -> float:
    """Absorbed particles / N (Eq. 4: the goal is an empty distribution)."""
    if len(particles) == 0:
        return 1.0
    return particles.count(ParticleState.ABSORBED) / len(particles)


def collected(particles: Particles, goal_xy: ArrayLike, r_s: float) -> np.ndarray:
    """(N,) whether each particle is ``ON`` within ``r_s`` of the goal node (boundary
    included): the particles Eq. 5 counts.

    Args:
        particles: The medium after the action.
        goal_xy: Goal node (x, y) in the surface frame [m].
        r_s: Goal radius [m], the collision sphere's radius d_s / 2.
    """
    goal = np.asarray(goal_xy, dtype=np.float64).reshape(2)
    distance = np.hypot(particles.xy[:, 0] - goal[0], particles.xy[:, 1] - goal[1])
    return (particles.state == ParticleState.ON) & (distance <= r_s)


def collect_performance(particles: Particles, goal_xy: ArrayLike, r_s: float) -> float:
    """The :func:`collected` particles / N (Eq. 5)."""
    if len(particles) == 0:
        return 1.0
    return int(np.count_nonzero(collected(particles, goal_xy, r_s))) / len(particles)


class SkimPerformance(NamedTuple):
    """Skim metrics (Eq. 6).

    Attributes:
        performance: ``OFF`` particles through any edge / N, as the paper counts.
        performance_allowed_edges: ``OFF`` particles through an allowed edge / N.
        off_by_edge: Number of ``OFF`` particles per edge, all four edges
            (``+x``, ``-x``, ``+y``, ``-y``) present.
    """

    performance: float
    performance_allowed_edges: float
    off_by_edge: dict[str, int]


def skim_performance(
    particles: Particles, exit_edges: ArrayLike, allowed_edges: Iterable[str]
) -> SkimPerformance:
    """Skim performance over any edge and over the allowed ones (Eq. 6).

    Args:
        particles: The medium after the action.
        exit_edges: (N,) per-particle edge codes into ``SURFACE_EDGES``
            (``ContactRecord.exit_edges``), ``NO_EDGE`` for particles still on.
        allowed_edges: Edge names the task lets particles leave by (``skim_edges``).

    Raises:
        ValueError: For an unknown edge name or an ``exit_edges`` of the wrong length.
    """
    allowed = set(allowed_edges)
    unknown = sorted(allowed - set(SURFACE_EDGES))
    if unknown:
        raise ValueError(
            f"unknown surface edge(s) {', '.join(unknown)}; valid: {', '.join(SURFACE_EDGES)}"
        )
    edges = np.asarray(exit_edges).reshape(-1)
    if edges.shape != (len(particles),):
        raise ValueError(f"exit_edges has {edges.size} entries for {len(particles)} particles")
    off = particles.state == ParticleState.OFF
    off_by_edge = {
        name: int(np.count_nonzero(off & (edges == code)))
        for code, name in enumerate(SURFACE_EDGES)
    }
    if len(particles) == 0:
        return SkimPerformance(1.0, 1.0, off_by_edge)
    n = len(particles)
    n_allowed = sum(count for name, count in off_by_edge.items() if name in allowed)
    return SkimPerformance(int(np.count_nonzero(off)) / n, n_allowed / n, off_by_edge)


def cartesian_distance(samples: ToolSamples) -> float:
    """Length [m] of the TCP path while in contact (Sec. 6, "Cart. dist.").

    The sum of the 3-D distances between consecutive samples that are both in
    contact, positions taken as given (x, y, z).
    """
    both = samples.contact[:-1] & samples.contact[1:]
    steps = np.column_stack((np.diff(samples.x), np.diff(samples.y), np.diff(samples.z)))
    return float(np.linalg.norm(steps[both], axis=1).sum())
