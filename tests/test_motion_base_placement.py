"""Where base placement puts its candidate poses around the nodes."""

from __future__ import annotations

import math

import numpy as np

from wipecli.motion.base_placement import BEYOND_NODES_M, RING_DISTANCES_M, _ring_distances


def _square(half: float, step: float = 0.05) -> np.ndarray:
    """Nodes over a square of side 2·half around the origin (the centroid)."""
    axis = np.arange(-half, half + 1e-9, step)
    return np.array([(x, y) for x in axis for y in axis])


def test_a_surface_within_the_rings_keeps_them():
    board = _square(0.2)  # the chopping board's size
    for bearing in np.arange(0.0, 2.0 * math.pi, math.radians(15.0)):
        assert _ring_distances(board, float(bearing)) == RING_DISTANCES_M


def test_around_a_surface_larger_than_the_rings_the_candidates_stand_beyond_its_nodes():
    """On a 1.3 m square table every ring lay on the table, and the base never left."""
    table = _square(0.65)
    for bearing in np.arange(0.0, 2.0 * math.pi, math.radians(15.0)):
        side = -np.array([math.cos(bearing), math.sin(bearing)])
        farthest = float(np.max(table @ side))
        distances = _ring_distances(table, float(bearing))
        assert min(distances) >= farthest + BEYOND_NODES_M[0] - 1e-12
        np.testing.assert_allclose(np.array(distances) - farthest, BEYOND_NODES_M)
