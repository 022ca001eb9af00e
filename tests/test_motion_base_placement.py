"""Where base placement puts its candidate poses around the nodes."""

from __future__ import annotations

import math

import numpy as np

from wipecli.motion.base_placement import CLEAR_OF_SURFACE_M, RING_DISTANCES_M, _ring_distances

BEARINGS = np.arange(0.0, 2.0 * math.pi, math.radians(15.0))


def _square(half: float, step: float = 0.05) -> np.ndarray:
    """Points over a square of side 2·half around the origin (the centroid)."""
    axis = np.arange(-half, half + 1e-9, step)
    return np.array([(x, y) for x in axis for y in axis])


def test_a_surface_within_the_rings_keeps_them():
    board = _square(0.2)  # about the chopping board's size
    for bearing in BEARINGS:
        assert _ring_distances(board, float(bearing)) == RING_DISTANCES_M


def test_around_a_larger_surface_the_rings_move_out_beyond_it_smoothly():
    """On a 1.3 m square table every ring lay on the table, and the base never left."""
    for half in (0.40, 0.59, 0.61, 0.65, 1.0):
        surface = _square(half)
        for bearing in BEARINGS:
            side = -np.array([math.cos(bearing), math.sin(bearing)])
            farthest = float(np.max(surface @ side))
            distances = np.array(_ring_distances(surface, float(bearing)))
            assert distances[0] >= farthest + CLEAR_OF_SURFACE_M - 1e-12
            np.testing.assert_allclose(np.diff(distances), np.diff(RING_DISTANCES_M))
            shift = distances[0] - RING_DISTANCES_M[0]
            assert shift == max(0.0, farthest + CLEAR_OF_SURFACE_M - RING_DISTANCES_M[0])
