"""Scene objects as geometry: a mesh for projections and plots, an fcl object for checks."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import fcl
import numpy as np
import trimesh

from wipecli.spatial import pose_matrix
from wipecli.task.schema import SceneObjectSpec

CYLINDER_SECTIONS = 48
"""Facets of a cylinder's mesh (only projections and plots use it; fcl's cylinder is exact)."""


@dataclass(frozen=True)
class SceneObject:
    """One obstacle of the scene in the world frame.

    Attributes:
        name: The scene object's name in the task file.
        shape: ``"box"``, ``"cylinder"`` or ``"mesh"``.
        transform: World pose of the shape (centre for box and cylinder, origin for a mesh).
        vertices: (V, 3) world-frame vertices of its mesh [m], read-only.
        faces: (F, 3) vertex indices of its triangles, read-only.
        geometry: The fcl geometry in the shape's own frame.
    """

    name: str
    shape: str
    transform: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    geometry: fcl.CollisionGeometry

    def collision_object(self) -> fcl.CollisionObject:
        """A fresh fcl object at the object's world pose."""
        return fcl.CollisionObject(
            self.geometry, fcl.Transform(self.transform[:3, :3], self.transform[:3, 3])
        )

    @property
    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box (min, max) [m] of the shape fcl checks.

        A box's or a mesh's vertices bound it exactly; a cylinder's facetted mesh lies
        inside the true cylinder, so its box is computed from the axis: along world
        axis i the cylinder reaches |a_i|·h/2 + r·√(1 − a_i²) from its centre.
        """
        if self.shape == "cylinder":
            axis = self.transform[:3, 2]
            reach = np.abs(axis) * self.geometry.lz / 2.0 + self.geometry.radius * np.sqrt(
                np.clip(1.0 - axis**2, 0.0, 1.0)
            )
            centre = self.transform[:3, 3]
            return centre - reach, centre + reach
        return self.vertices.min(axis=0), self.vertices.max(axis=0)


def mesh_geometry(mesh: trimesh.Trimesh) -> fcl.BVHModel:
    """An fcl BVH model of a triangle mesh."""
    model = fcl.BVHModel()
    model.beginModel(len(mesh.vertices), len(mesh.faces))
    model.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int))
    model.endModel()
    return model


def load_mesh(path: Path, *, as_written: bool = False) -> trimesh.Trimesh:
    """Read a mesh file as one triangle mesh: merged and cleaned as trimesh processes it
    (triangles with a vertex that is no finite number dropped), or ``as_written``."""
    loaded = trimesh.load(path, force="mesh", process=not as_written)
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise ValueError(f"{path} holds no triangles")
    return loaded


def build_scene_object(spec: SceneObjectSpec, mesh_path: Path | None = None) -> SceneObject:
    """The geometry of one scene object of the task file.

    Args:
        spec: The task file's entry.
        mesh_path: The resolved mesh file, for a mesh object.
    """
    transform = pose_matrix(spec.pose.xyz, spec.pose.rpy)
    if spec.box is not None:
        mesh = trimesh.creation.box(extents=spec.box)
        geometry: fcl.CollisionGeometry = fcl.Box(*spec.box)
        shape = "box"
    elif spec.cylinder is not None:
        radius, height = spec.cylinder.radius, spec.cylinder.height
        mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=CYLINDER_SECTIONS)
        geometry = fcl.Cylinder(radius, height)
        shape = "cylinder"
    else:
        if mesh_path is None:
            raise ValueError(f"scene object '{spec.name}' is a mesh but no mesh file was given")
        mesh = load_mesh(mesh_path)
        geometry = mesh_geometry(mesh)
        shape = "mesh"
    vertices = np.asarray(mesh.vertices) @ transform[:3, :3].T + transform[:3, 3]
    faces = np.asarray(mesh.faces, dtype=np.int64)
    for array in (transform, vertices, faces):
        array.setflags(write=False)
    return SceneObject(spec.name, shape, transform, vertices, faces, geometry)
