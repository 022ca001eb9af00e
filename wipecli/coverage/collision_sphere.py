"""The collision sphere model of coverage (paper Sec. 4, Fig. 5; DESIGN §3).

A node on a surface is valid when a sphere of diameter d_s = ‖D_aoe‖, centred
r_s + 1 mm above the node along the surface normal, touches no obstacle of the
surface; an edge is valid when the sphere swept along it (sampled at ≤ r_s/2)
touches none. The body carrying the surface is never an obstacle to it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import fcl
import numpy as np

from wipecli.scene.objects import SceneObject
from wipecli.scene.surface import Surface

CLEARANCE_M = 1e-3
"""The sphere floats this far above the plane so the surface itself never touches it."""


class CollisionSphere:
    """Checks nodes and edges of a surface with the tool's collision sphere.

    Args:
        surface: The surface the nodes lie on.
        obstacles: The obstacles of that surface (``Scene.obstacles_of``).
        area_of_effect: The tool's footprint (a, b) [m]; d_s = ‖(a, b)‖. Kept as
            ``area_of_effect`` for the strategies that cover by the footprint (KDE).
    """

    def __init__(
        self, surface: Surface, obstacles: Sequence[SceneObject], area_of_effect: Sequence[float]
    ) -> None:
        self.surface = surface
        self.area_of_effect = (float(area_of_effect[0]), float(area_of_effect[1]))
        self.diameter = float(math.hypot(*area_of_effect))
        self.radius = self.diameter / 2.0
        self.height = self.radius + CLEARANCE_M
        self._obstacles = [(obj.name, obj.collision_object(), *obj.aabb) for obj in obstacles]
        self._sphere = fcl.CollisionObject(fcl.Sphere(self.radius), fcl.Transform())
        self._request = fcl.CollisionRequest()

    def centres(self, xy: np.ndarray) -> np.ndarray:
        """World centres of the sphere above surface-frame nodes (M, 2)."""
        return self.surface.to_world(xy, self.height)

    def blocking(self, xy: np.ndarray) -> list[str | None]:
        """Per node, the name of the first obstacle its sphere touches, or None if valid."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        result: list[str | None] = [None] * len(xy)
        if not self._obstacles or len(xy) == 0:
            return result
        centres = self.centres(xy)
        r = self.radius
        for name, obj, low, high in self._obstacles:
            near = np.all((centres + r >= low) & (centres - r <= high), axis=1)
            for i in np.flatnonzero(near):
                if result[i] is not None:
                    continue
                self._sphere.setTranslation(centres[i])
                if fcl.collide(self._sphere, obj, self._request, fcl.CollisionResult()):
                    result[i] = name
        return result

    def valid(self, xy: np.ndarray) -> np.ndarray:
        """Which surface-frame nodes (M, 2) are valid."""
        return np.array([name is None for name in self.blocking(xy)], dtype=bool)

    def edge_samples(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Points along the edge a→b, both ends included, at most r_s/2 apart."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        steps = max(1, math.ceil(float(np.linalg.norm(b - a)) / (self.radius / 2.0)))
        return a + (b - a) * np.linspace(0.0, 1.0, steps + 1)[:, None]

    def edge_blocking(self, a: np.ndarray, b: np.ndarray) -> str | None:
        """The first obstacle the sphere swept from node a to node b touches, or None."""
        for name in self.blocking(self.edge_samples(a, b)):
            if name is not None:
                return name
        return None

    def edge_valid(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the sphere swept from a to b touches no obstacle."""
        return self.edge_blocking(a, b) is None
