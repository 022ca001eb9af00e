"""Footprint geometry of the contact model (DESIGN §3): sub-steps, inside test, exit edges.

The footprint is the tool's area-of-effect rectangle ``a x b`` [m] centred on
the TCP's projection onto the surface and turned by the footprint yaw; its
frame has x' along TCP +x (extent a) and y' along TCP +y (extent b).

Floating-point ties. The rules say "boundary included", and a pushed particle
lands exactly on the footprint boundary, so ties are the normal case, not a
corner case. They are resolved as the exact geometry would:

* the inside test accepts ``|x'| <= a/2 + BOUNDARY_TOL_M`` and
  ``|y'| <= b/2 + BOUNDARY_TOL_M`` (1e-12 m, about 1000 times the rounding of a
  surface-frame coordinate of a few metres; a particle 1e-6 m outside is
  outside);
* the push distance to the exit point is ``max(0, min(t_x', t_y'))`` with
  ``t_j = (sign(u_j) h_j - p_j) / u_j``; a direction component with
  ``|u_j| <= PARALLEL_TOL`` counts as parallel to that pair of sides (no
  ``t_j``), so a particle on a side edge of a footprint moving along that edge
  is carried to the leading edge (as exactly parallel motion would), not
  stopped by a rounding error of the direction. A particle on (or within the
  slack outside) a side it moves out through gets t = 0: it stays, and the
  footprint slides past it, again as the exact geometry says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SUBSTEP_FRACTION = 0.25
"""Longest sub-step as a fraction of the footprint's shorter side."""

MIN_PUSH_M = 1e-4
"""A sub-step move shorter than this [m] is a turn in place and pushes nothing."""

BOUNDARY_TOL_M = 1e-12
"""Slack [m] of the inside test, so particles on the boundary stay inside."""

PARALLEL_TOL = 1e-12
"""A unit-direction component at most this large counts as zero in the push."""


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Angle(s) wrapped into ``[-pi, pi)`` [rad]."""
    return np.remainder(np.asarray(angle, dtype=np.float64) + np.pi, 2.0 * np.pi) - np.pi


@dataclass(frozen=True, eq=False)
class SubSteps:
    """The footprint poses of the interpolated tool path, in time order.

    Attributes:
        x, y: (K,) footprint centre at the end of each sub-step [m].
        yaw: (K,) footprint yaw at the end of each sub-step [rad], unwrapped.
        dx, dy: (K,) in-plane displacement of each sub-step [m].
        pair: (K,) index i of the sample pair (i, i + 1) the sub-step belongs to.
    """

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    pair: np.ndarray

    def __len__(self) -> int:
        return int(self.x.shape[0])


def interpolate_substeps(
    x: np.ndarray, y: np.ndarray, yaw: np.ndarray, contact: np.ndarray, short_side: float
) -> SubSteps:
    """Sub-step poses between consecutive in-contact samples (DESIGN §3).

    A move of in-plane length L between samples i and i + 1, both in contact,
    is split into n = max(1, ceil(L / (short_side / 4))) equal sub-steps;
    position is interpolated linearly and yaw the short way (a difference of
    exactly pi turns by -pi). Sub-step k (1..n) ends at fraction k / n, so a
    move of L = 0 gives one sub-step at the end pose.

    Args:
        x, y, yaw: (M,) sample poses in the surface frame [m, m, rad].
        contact: (M,) bool, whether each sample is in contact.
        short_side: The footprint's shorter side min(a, b) [m].
    """
    contact = np.asarray(contact, dtype=bool)
    pairs = np.flatnonzero(contact[:-1] & contact[1:])
    dx = x[pairs + 1] - x[pairs]
    dy = y[pairs + 1] - y[pairs]
    dyaw = wrap_angle(yaw[pairs + 1] - yaw[pairs])
    length = np.hypot(dx, dy)
    n = np.maximum(1, np.ceil(length / (SUBSTEP_FRACTION * short_side))).astype(np.int64)
    owner = np.repeat(np.arange(len(pairs)), n)
    k = np.arange(owner.size) - np.repeat(np.cumsum(n) - n, n) + 1
    n_owner = n[owner]
    frac = k / n_owner
    return SubSteps(
        x=x[pairs][owner] + frac * dx[owner],
        y=y[pairs][owner] + frac * dy[owner],
        yaw=yaw[pairs][owner] + frac * dyaw[owner],
        dx=dx[owner] / n_owner,
        dy=dy[owner] / n_owner,
        pair=pairs[owner],
    )


def inside_any(
    px: np.ndarray,
    py: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    yaw: np.ndarray,
    half: tuple[float, float],
    chunk: int = 64,
) -> np.ndarray:
    """Which points lie inside at least one of the footprints (boundary included).

    Args:
        px, py: (P,) points in the surface frame [m].
        cx, cy, yaw: (K,) footprint poses [m, m, rad].
        half: (a/2, b/2) [m].
        chunk: Poses tested per vectorised block (bounds memory at chunk x P).

    Returns:
        (P,) bool.
    """
    hit = np.zeros(px.shape, dtype=bool)
    ha, hb = half[0] + BOUNDARY_TOL_M, half[1] + BOUNDARY_TOL_M
    reach = math.hypot(ha, hb) + 1e-9
    for start in range(0, len(cx), chunk):
        stop = start + chunk
        # Only points in the box around this block's footprints can be inside one.
        near = np.flatnonzero(
            ~hit
            & (px >= cx[start:stop].min() - reach)
            & (px <= cx[start:stop].max() + reach)
            & (py >= cy[start:stop].min() - reach)
            & (py <= cy[start:stop].max() + reach)
        )
        if near.size == 0:
            continue
        c = np.cos(yaw[start:stop])[:, None]
        s = np.sin(yaw[start:stop])[:, None]
        rx = px[near][None, :] - cx[start:stop, None]
        ry = py[near][None, :] - cy[start:stop, None]
        inside = (np.abs(c * rx + s * ry) <= ha) & (np.abs(c * ry - s * rx) <= hb)
        hit[near[inside.any(axis=0)]] = True
    return hit


def exit_edges(start: np.ndarray, end: np.ndarray, size: tuple[float, float]) -> np.ndarray:
    """The first surface boundary line each segment start -> end crosses.

    Args:
        start, end: (P, 2) segment ends in the surface frame [m]; ``end`` lies
            outside the closed surface rectangle.
        size: (size_x, size_y) [m].

    Returns:
        (P,) int8 codes into ``SURFACE_EDGES`` (+x, -x, +y, -y); a segment
        through a corner goes to the first edge in that order.
    """
    sx, sy = size
    lines = ((0, sx, 1), (0, 0.0, -1), (1, sy, 1), (1, 0.0, -1))
    fraction = np.full((len(start), 4), np.inf)
    for column, (axis, bound, sign) in enumerate(lines):
        beyond = sign * (end[:, axis] - bound) > 0.0
        delta = end[beyond, axis] - start[beyond, axis]
        fraction[beyond, column] = np.maximum((bound - start[beyond, axis]) / delta, 0.0)
    return np.argmin(fraction, axis=1).astype(np.int8)
