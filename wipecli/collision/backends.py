"""Narrow- and broad-phase backends that answer "which geometry pairs collide at q?".

Both take the same pinocchio GeometryModel (no geometry is built twice) and a list of
geometry index pairs that may be switched on and off:

- ``coal`` (used): pinocchio's BroadPhaseManager over coal's SSaP manager (sweep and
  prune over world AABBs) — forward kinematics, placements, broad phase, pair filter
  and GJK all in C++, with early exit. ``benchmarks/collision.py`` measures it.
- ``fcl``: python-fcl objects converted from the same coal shapes, placed from
  pinocchio's forward kinematics, culled by bounding spheres in numpy and checked pair
  by pair; the per-object and per-pair Python calls make it several times slower.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

BACKENDS = ("coal", "fcl")


class CoalBackend:
    """pinocchio + coal broad phase over the active pairs of ``geometry_model``.

    Args:
        model: The pinocchio model the geometry hangs on.
        geometry_model: Geometry objects (copied; its own collision pairs are ignored).
        pairs: Geometry index pairs (i, j) to check; all active at first.
    """

    name = "coal"

    def __init__(self, model: Any, geometry_model: Any, pairs: Sequence[tuple[int, int]]) -> None:
        import pinocchio as pin

        self._pin = pin
        self.model, self.data = model, model.createData()
        self.geometry_model = geometry_model.copy()
        self.geometry_model.removeAllCollisionPairs()
        for i, j in pairs:
            self.geometry_model.addCollisionPair(pin.CollisionPair(int(i), int(j)))
        self.geometry_data = self.geometry_model.createData()
        self.active = np.ones(len(pairs), dtype=bool)
        # the pair order pinocchio stores (it may sort i < j); ours is the caller's
        self._order = [
            self.geometry_model.findCollisionPair(pin.CollisionPair(int(i), int(j)))
            for i, j in pairs
        ]
        self._ours = {k: n for n, k in enumerate(self._order)}
        self.manager = pin.BroadPhaseManager_SSaPCollisionManager(
            self.model, self.geometry_model, self.geometry_data
        )
        self._collect = pin.CollisionCallBackCollect(
            self.geometry_model, self.geometry_data, max(1, len(pairs))
        )

    def set_active(self, pair: int, active: bool) -> None:
        """Switch pair ``pair`` (index into the constructor's ``pairs``) on or off."""
        if self.active[pair] != active:
            k = self._order[pair]
            if active:
                self.geometry_data.activateCollisionPair(k)
            else:
                self.geometry_data.deactivateCollisionPair(k)
            self.active[pair] = active

    def any_collision(self, q: np.ndarray) -> bool:
        """Whether any active pair collides at ``q`` (stops at the first)."""
        return bool(self._pin.computeCollisions(self.model, self.data, self.manager, q, True))

    def colliding(self, q: np.ndarray) -> list[int]:
        """Indices of the active pairs that collide at ``q``, ascending."""
        pin = self._pin
        pin.computeCollisions(self.model, self.data, self.manager, self._collect, q)
        hits = [
            self._ours[k]
            for k in self._collect.pair_indexes  # AABB-overlapping active pairs
            if pin.computeCollision(self.geometry_model, self.geometry_data, k)
        ]
        return sorted(hits)

    def distances(self, q: np.ndarray, pairs: Sequence[int]) -> np.ndarray:
        """Signed distance [m] of each listed pair at ``q`` (negative: penetration)."""
        pin = self._pin
        model, data = self.geometry_model, self.geometry_data
        pin.updateGeometryPlacements(self.model, self.data, model, data, q)
        return np.array(
            [pin.computeDistance(model, data, self._order[p]).min_distance for p in pairs]
        )


class FclBackend:
    """python-fcl over the same geometry; same interface as :class:`CoalBackend`.

    Broad phase: bounding spheres of the placed objects, culled with numpy (python-fcl's
    managers report copies of the objects to their callbacks, which cannot be told
    apart, so they cannot filter pairs); narrow phase: ``fcl.collide`` per surviving pair.
    """

    name = "fcl"

    def __init__(self, model: Any, geometry_model: Any, pairs: Sequence[tuple[int, int]]) -> None:
        import fcl
        import pinocchio as pin

        self._pin, self._fcl = pin, fcl
        self.model, self.data = model, model.createData()
        self.geometry_model = geometry_model
        self.geometry_data = geometry_model.createData()
        self.pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        self.active = np.ones(len(self.pairs), dtype=bool)
        objects = list(geometry_model.geometryObjects)
        self.objects = [fcl.CollisionObject(_to_fcl(g.geometry)) for g in objects]
        centres, radii = [], []
        for g in objects:
            g.geometry.computeLocalAABB()
            centres.append(np.array(g.geometry.aabb_center, dtype=float))
            radii.append(float(g.geometry.aabb_radius))
        self._centres, self._radii = np.array(centres), np.array(radii)
        self._reach = self._radii[self.pairs[:, 0]] + self._radii[self.pairs[:, 1]]
        self.moving = [i for i, g in enumerate(objects) if g.parentJoint != 0]
        self._world = np.zeros((len(objects), 3))
        self._place(np.zeros(model.nq), range(len(objects)))  # fixed objects: once
        self._request = fcl.CollisionRequest()

    def set_active(self, pair: int, active: bool) -> None:
        """Switch pair ``pair`` on or off."""
        self.active[pair] = active

    def _place(self, q: np.ndarray, indices: Sequence[int]) -> None:
        """Place fcl objects at their poses from pinocchio's forward kinematics at ``q``."""
        pin, fcl = self._pin, self._fcl
        pin.updateGeometryPlacements(
            self.model, self.data, self.geometry_model, self.geometry_data, q
        )
        for i in indices:
            pose = self.geometry_data.oMg[i]
            rotation, translation = pose.rotation, pose.translation
            self.objects[i].setTransform(fcl.Transform(rotation, translation))
            self._world[i] = rotation @ self._centres[i] + translation

    def _candidates(self, q: np.ndarray) -> np.ndarray:
        self._place(q, self.moving)
        gap = self._world[self.pairs[:, 0]] - self._world[self.pairs[:, 1]]
        near = np.einsum("ij,ij->i", gap, gap) <= self._reach**2
        return np.flatnonzero(near & self.active)

    def _collides(self, n: int) -> bool:
        i, j = self.pairs[n]
        result = self._fcl.CollisionResult()
        return self._fcl.collide(self.objects[i], self.objects[j], self._request, result) > 0

    def any_collision(self, q: np.ndarray) -> bool:
        """Whether any active pair collides at ``q`` (stops at the first)."""
        return any(self._collides(n) for n in self._candidates(q))

    def colliding(self, q: np.ndarray) -> list[int]:
        """Indices of the active pairs that collide at ``q``, ascending."""
        return [int(n) for n in self._candidates(q) if self._collides(n)]


def make_backend(name: str, model: Any, geometry_model: Any, pairs: Sequence) -> Any:
    """The backend called ``name`` (one of :data:`BACKENDS`)."""
    if name == "coal":
        return CoalBackend(model, geometry_model, pairs)
    if name == "fcl":
        return FclBackend(model, geometry_model, pairs)
    raise ValueError(f"unknown collision backend {name!r}; valid: {', '.join(BACKENDS)}")


def _to_fcl(geometry: Any) -> Any:
    """The python-fcl twin of a coal shape (box, cylinder, sphere, convex, BVH)."""
    import coal
    import fcl

    if isinstance(geometry, coal.Box):
        return fcl.Box(*(2.0 * np.asarray(geometry.halfSide)))
    if isinstance(geometry, coal.Cylinder):
        return fcl.Cylinder(geometry.radius, 2.0 * geometry.halfLength)
    if isinstance(geometry, coal.Sphere):
        return fcl.Sphere(geometry.radius)
    if isinstance(geometry, coal.ConvexBase):
        vertices = np.asarray(geometry.points(), dtype=float)
        triangles = [geometry.polygons(k) for k in range(geometry.num_polygons)]
        faces = np.array([[3, t[0], t[1], t[2]] for t in triangles], dtype=np.int64).ravel()
        return fcl.Convex(vertices, len(triangles), faces)
    if isinstance(geometry, coal.BVHModelBase):
        model = fcl.BVHModel()
        vertices = np.asarray(geometry.vertices(), dtype=float)
        faces = np.array([[t[0], t[1], t[2]] for t in geometry.tri_indices()], dtype=np.int64)
        model.beginModel(len(vertices), len(faces))
        model.addSubModel(vertices, faces)
        model.endModel()
        return model
    raise TypeError(f"no python-fcl twin for {type(geometry).__name__}")
