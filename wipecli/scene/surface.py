"""A surface to wipe: its frame, bounds, the body that carries it and the obstacles above it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wipecli.spatial import invert, transform_points

EDGES: tuple[str, ...] = ("+x", "-x", "+y", "-y")


@dataclass(frozen=True)
class Surface:
    """A planar surface (DESIGN §2.2): frame at a corner, +z the normal.

    Attributes:
        name: The surface's name.
        transform: World pose of the surface frame (4×4), read-only.
        size: Extent (x, y) [m] along the frame's axes.
        skim_edges: The edges particles may leave by.
        collect_goal: The collect goal node (x, y) in the surface frame [m], or None.
        body: Names of the scene objects that carry the surface.
        obstacles: Names of the scene objects that reach into the space above it
            where the tool works (1 mm to d_s + 1 mm above the plane).
        footprints: Per obstacle, its footprint on the surface: the convex hull
            (K, 2) of the projection of its part in that space, in the surface
            frame [m], counter-clockwise.
        reach: How far [m] beyond its bounds the TCP can still be in contact with it:
            r_s = d_s / 2 of the largest tool that can wipe a medium on it, the
            farthest any such footprint reaches from the TCP (infinite: the whole plane).
    """

    name: str
    transform: np.ndarray
    size: tuple[float, float]
    skim_edges: tuple[str, ...]
    collect_goal: tuple[float, float] | None
    body: tuple[str, ...]
    obstacles: tuple[str, ...]
    footprints: dict[str, np.ndarray]
    reach: float = math.inf

    @property
    def normal(self) -> np.ndarray:
        """The surface normal in the world frame."""
        return self.transform[:3, 2].copy()

    def to_world(self, xy: np.ndarray, height: float | np.ndarray = 0.0) -> np.ndarray:
        """World points of surface-frame points (x, y) at ``height`` [m] above the plane."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        z = np.broadcast_to(np.asarray(height, dtype=float), (len(xy),))
        return transform_points(self.transform, np.column_stack([xy, z]))

    def to_surface(self, points: np.ndarray) -> np.ndarray:
        """Surface-frame coordinates (x, y, z) of world points; z is the height above the plane."""
        return transform_points(invert(self.transform), np.atleast_2d(points))

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Which surface-frame points lie within the bounds (boundary included)."""
        xy = np.atleast_2d(xy)
        return (
            (xy[:, 0] >= 0.0)
            & (xy[:, 0] <= self.size[0])
            & (xy[:, 1] >= 0.0)
            & (xy[:, 1] <= self.size[1])
        )

    def room(self, xy: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """How far [m] each surface-frame point within the bounds may move along its unit
        direction ((M, 2) or (2,) each, broadcast) before it leaves them."""
        xy, directions = np.broadcast_arrays(
            np.atleast_2d(np.asarray(xy, dtype=float)), np.atleast_2d(directions)
        )
        room = np.full(directions.shape, np.inf)
        up, down = directions > 0.0, directions < 0.0
        room[up] = (np.asarray(self.size, dtype=float) - xy)[up] / directions[up]
        room[down] = -xy[down] / directions[down]
        return room.min(axis=1)

    def blocked(self, xy: np.ndarray) -> np.ndarray:
        """Which surface-frame points lie under an obstacle's footprint (boundary included)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        inside = np.zeros(len(xy), dtype=bool)
        for polygon in self.footprints.values():
            inside |= points_in_convex_polygon(xy, polygon)
        return inside


def points_in_convex_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Which points lie inside a counter-clockwise convex polygon (boundary included).

    A "polygon" of fewer than 3 vertices (an object that reaches the space above a
    surface in a point or along a segment) has no area and holds no point.
    """
    if len(polygon) < 3:
        return np.zeros(len(points), dtype=bool)
    start = polygon
    edge = np.roll(polygon, -1, axis=0) - polygon
    rel = points[:, None, :] - start[None, :, :]
    cross = edge[None, :, 0] * rel[:, :, 1] - edge[None, :, 1] * rel[:, :, 0]
    return np.all(cross >= -1e-12, axis=1)


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of 2-D points (Andrew's monotone chain)."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 12), axis=0)
    if len(pts) <= 2:
        return pts

    def half(sequence: np.ndarray) -> list[np.ndarray]:
        chain: list[np.ndarray] = []
        for p in sequence:
            while len(chain) >= 2:
                a, b = chain[-2], chain[-1]
                if (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) > 0:
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower = half(pts)
    upper = half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])
