"""The sweep rule of collect and skim: what a push carries stays on the surface (DESIGN §3).

The SDG's trees use it on every candidate edge at the default tool yaw
(:func:`keeps_medium_on`); whole-body path following asks it of each free-DOF
alternative, whose footprint leads with another face (:func:`sweeps_keep_on`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

RULE_CHUNK = 50_000
"""Sweeps :func:`sweeps_keep_on` judges at a time: it samples 99 points per sweep (180
for the sponge turned, when a side face leads too), and on
the finest node spacing a task may ask for (1 cm on the 1.6 × 0.9 m table, 6 million
sweeps) all at once took 6 GB."""

LATERAL_SAMPLES = 11
"""Points checked across the footprint's long side (1 cm apart for the sponge)."""
ALONG_SAMPLES = 9
"""Points checked along the band a leading point can be fed from."""

SweepRule = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""(child ids, parent ids) → whether sweeping child → parent is allowed."""


def keeps_medium_on(
    points: np.ndarray,
    size: tuple[float, float],
    footprint: tuple[float, float],
    open_edges: tuple[str, ...] = (),
) -> SweepRule:
    """The sweep rule over nodes ``points`` at the default yaw (:func:`sweeps_keep_on`).

    This keeps collect and skim from pushing the medium off the wrong edge, on the
    way to a skim goal too (an edge into one that ran along a closed edge was
    allowed, and pushed 16 % of a medium off it).
    """

    def rule(child: np.ndarray, parent: np.ndarray) -> np.ndarray:
        return sweeps_keep_on(points[child], points[parent], size, footprint, open_edges)

    return rule


def sweeps_keep_on(
    starts: np.ndarray,
    ends: np.ndarray,
    size: tuple[float, float],
    footprint: tuple[float, float],
    open_edges: tuple[str, ...] = (),
    turn: float = 0.0,
) -> np.ndarray:
    """(E,) whether each sweep start → end keeps what the footprint pushes on the surface,
    or lets it leave by an open edge.

    A push carries each particle along the motion to the footprint's leading
    boundary (the faces whose outward normal points along the motion: at the
    default yaw the long side a, b/2 ahead of the TCP) and the boundary carries
    it on to the sweep's end. A sweep is allowed when, at its end, every point of
    the leading boundary that a particle on the surface can be pushed to (one the
    footprint picked up anywhere along the sweep, from behind its start on) lies
    on the surface. Beyond an edge in ``open_edges`` (skim's allowed edges) a
    leading point may lie anywhere: what it pushes there leaves the surface the
    way the task wants.

    Args:
        starts: (E, 2) sweep starts, surface frame [m].
        ends: (E, 2) sweep ends [m].
        size: The surface's extent (x, y) [m].
        footprint: The area of effect (a, b) [m] along TCP +x and +y.
        open_edges: Edges (``"-x"`` …) beyond which the medium may go.
        turn: The footprint's turn from the default yaw [rad] (a free-DOF
            alternative; π is the default's twin, the same rectangle).
    """
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    ends = np.asarray(ends, dtype=float).reshape(-1, 2)
    faces, depth = _leading_boundary(footprint, turn)
    verdicts = [
        _sweeps(starts[k : k + RULE_CHUNK], ends[k : k + RULE_CHUNK], faces, depth, size,
                open_edges)
        for k in range(0, len(starts), RULE_CHUNK)
    ]  # fmt: skip
    return np.concatenate(verdicts) if verdicts else np.zeros(0, dtype=bool)


def _leading_boundary(footprint: tuple[float, float], turn: float) -> tuple[np.ndarray, float]:
    """The footprint's leading boundary points (P, 2) as (ahead, lateral) of the TCP,
    for motion along +ahead, and half the footprint's extent along the motion [m]."""
    a, b = footprint
    # TCP +x (the long side a) and +y in (ahead, lateral) coordinates: at the default
    # yaw (DESIGN §3's, the motion's direction + π/2) +x points across the motion and
    # +y back along it
    x_axis = np.array([-math.sin(turn), math.cos(turn)])
    y_axis = np.array([-math.cos(turn), -math.sin(turn)])
    across_a = np.linspace(-a / 2.0, a / 2.0, LATERAL_SAMPLES)
    across_b = np.linspace(-b / 2.0, b / 2.0, max(2, math.ceil(b / a * (LATERAL_SAMPLES - 1)) + 1))
    faces = [
        normal * offset + spread[:, None] * axis[None, :]
        for normal, offset, spread, axis in (
            (y_axis, b / 2.0, across_a, x_axis),
            (-y_axis, b / 2.0, across_a, x_axis),
            (x_axis, a / 2.0, across_b, y_axis),
            (-x_axis, a / 2.0, across_b, y_axis),
        )
        if normal[0] > 1e-9  # faces the motion
    ]
    half = a / 2.0 * abs(math.sin(turn)) + b / 2.0 * abs(math.cos(turn))
    return np.vstack(faces), half


def _sweeps(
    starts: np.ndarray,
    ends: np.ndarray,
    faces: np.ndarray,
    depth: float,
    size: tuple[float, float],
    open_edges: tuple[str, ...],
) -> np.ndarray:
    sx, sy = size
    along = np.linspace(0.0, 1.0, ALONG_SAMPLES)  # from behind the start to the face

    def on_surface(xy: np.ndarray) -> np.ndarray:
        return (xy[..., 0] >= 0.0) & (xy[..., 0] <= sx) & (xy[..., 1] >= 0.0) & (xy[..., 1] <= sy)

    def inside_or_out_through_open(xy: np.ndarray) -> np.ndarray:
        """Within every bound whose edge is not open (beyond an open edge is fine)."""
        x, y = xy[..., 0], xy[..., 1]
        ok = np.ones(x.shape, dtype=bool)
        for edge, beyond in (("-x", x < 0.0), ("+x", x > sx), ("-y", y < 0.0), ("+y", y > sy)):
            if edge not in open_edges:
                ok &= ~beyond
        return ok

    delta = ends - starts
    length = np.maximum(np.linalg.norm(delta, axis=1), 1e-12)
    d = delta / length[:, None]
    side = np.column_stack([-d[:, 1], d[:, 0]])
    ahead, lateral = faces[:, 0], faces[:, 1]
    centre = ends[:, None, :] + side[:, None, :] * lateral[None, :, None]  # (E,P,2)
    front = centre + d[:, None, :] * ahead[None, :, None]
    # the footprint's trailing extent at the start, from the end
    back = -(length + depth)
    gap = ahead[None, :] - back[:, None]  # (E,P)
    reach = back[:, None, None] + gap[:, :, None] * along[None, None, :]  # (E,P,9)
    source = centre[:, :, None, :] + d[:, None, None, :] * reach[:, :, :, None]  # (E,P,9,2)
    fed = on_surface(source).any(axis=2)  # (E,P): particles can be pushed to that point
    safe = ~fed | inside_or_out_through_open(front)
    return safe.all(axis=1)
