"""Convex hulls of link and tool meshes, and their coal geometry.

Planning checks the convex hull of each collision mesh instead of its triangles: one
GJK query per pair instead of a BVH traversal, the standard trade of fidelity for
speed in motion planning (MoveIt and cuRobo do the same). A hull only ever adds
volume, so a configuration that is free for the hulls is free for the meshes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh


def convex_hull(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The convex hull of a point set.

    Args:
        vertices: (N, 3) points [m], N >= 4 and not coplanar.

    Returns:
        (V, 3) hull vertices [m] and (F, 3) triangle vertex indices, outward-facing.
    """
    hull = trimesh.convex.convex_hull(np.asarray(vertices, dtype=float))
    return np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=np.int64)


def coal_convex(vertices: np.ndarray, faces: np.ndarray) -> Any:
    """A ``coal.Convex`` of a convex polytope given as triangles."""
    import coal

    points = coal.StdVec_Vec3s()
    points.extend([np.array(v, dtype=float) for v in vertices])
    triangles = coal.StdVec_Triangle()
    triangles.extend([coal.Triangle(int(a), int(b), int(c)) for a, b, c in faces])
    return coal.Convex(points, triangles)


def coal_mesh(vertices: np.ndarray, faces: np.ndarray) -> Any:
    """A ``coal.BVHModelOBBRSS`` of a triangle mesh (for static, possibly concave objects)."""
    import coal

    model = coal.BVHModelOBBRSS()
    model.beginModel(len(faces), len(vertices))
    for a, b, c in faces:
        model.addTriangle(
            np.array(vertices[a], dtype=float),
            np.array(vertices[b], dtype=float),
            np.array(vertices[c], dtype=float),
        )
    model.endModel()
    return model


def hull_of_geometry(geometry: Any) -> Any:
    """``geometry`` itself if it is a primitive or convex, else the coal.Convex of its hull."""
    import coal

    if isinstance(geometry, coal.BVHModelBase):
        return coal_convex(*convex_hull(np.array(geometry.vertices(), dtype=float)))
    return geometry
