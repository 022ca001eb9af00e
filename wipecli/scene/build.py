"""Build the scene of a task: obstacle geometry and the surfaces with their bodies and obstacles."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import fcl
import numpy as np

from wipecli.errors import TaskFileError
from wipecli.scene.objects import SceneObject, build_scene_object
from wipecli.scene.surface import Surface, convex_hull_2d
from wipecli.spatial import invert, pose_matrix, transform_points
from wipecli.task.schema import SurfaceSpec
from wipecli.task.task import Task

log = logging.getLogger(__name__)

TOUCH_TOLERANCE_M = 1e-3
"""An object's top within this distance of a surface's plane touches it (DESIGN §2.2)."""
CARRY_INSET_M = 0.01
"""How far inside a surface's bounds its body must reach the plane [m]."""
CARRY_ABOVE_M = 0.5
"""How far above a surface's plane its body must leave room [m]."""


@dataclass(frozen=True)
class Scene:
    """The geometric state G_s of a task (paper Sec. 4): scene objects and surfaces."""

    objects: dict[str, SceneObject]
    surfaces: dict[str, Surface]

    def obstacles_of(self, surface: str) -> list[SceneObject]:
        """The scene objects that obstruct wiping on ``surface``."""
        return [self.objects[name] for name in self.surfaces[surface].obstacles]


def build_scene(task: Task) -> Scene:
    """Geometry of every scene object and every surface of ``task``.

    A surface's body is the object its ``body`` names — which must carry it
    (:func:`carries`: its top within 1 mm of the plane under the surface,
    nothing of it higher) — or else every object that carries it so.
    Its obstacles are the other objects that reach into the space above it where the
    tool works — from 1 mm above the plane to the top of the collision sphere, d_s +
    1 mm, of the largest tool that can wipe a medium on it (:func:`raised_part`) —
    within its bounds or next to them: within
    one collision-sphere diameter d_s, the farthest a sphere centred above the surface
    reaches beyond it. An obstacle's footprint is the convex hull of the projection of
    that part of it; an object wholly higher (a wall cabinet) obstructs the robot's
    links, not the tool on the surface.
    """
    objects: dict[str, SceneObject] = {}
    for i, spec in enumerate(task.spec.scene):
        mesh_path = task.resolve(spec.mesh) if spec.mesh else None
        try:
            objects[spec.name] = build_scene_object(spec, mesh_path)
        except ValueError as e:
            key_path = ("scene", i, "mesh")
            raise TaskFileError(
                str(e), file=task.file, key_path=key_path, line=task.line_of(key_path)
            ) from e
    surfaces = {}
    for i, spec in enumerate(task.spec.surfaces):
        surface = _surface(spec, objects, _sphere_diameter(task, spec.name))
        if spec.body is not None and not carries(
            objects[spec.body], surface.transform, surface.size
        ):
            key_path = ("surfaces", i, "body")
            raise TaskFileError(
                f"the scene object '{spec.body}' does not carry surface '{spec.name}': "
                f"{1e2 * CARRY_INSET_M:.0f} cm or more inside the surface's bounds its top "
                f"must lie within {1e3 * TOUCH_TOLERANCE_M:.0f} mm of the plane, and none of "
                "it higher; put the surface on it (its pose) or name the object that "
                "carries it",
                file=task.file,
                key_path=key_path,
                line=task.line_of(key_path),
            )
        if not surface.body:
            log.warning(
                "surface '%s' rests on no scene object: no object's top touches its plane "
                "(within %.0f mm) under it",
                spec.name,
                1e3 * TOUCH_TOLERANCE_M,
            )
        surfaces[spec.name] = surface
    return Scene(objects=objects, surfaces=surfaces)


def _sphere_diameter(task: Task, surface: str) -> float:
    """The largest collision-sphere diameter d_s = ‖area_of_effect‖ [m] of the tools that
    can wipe a medium on ``surface`` (of every tool if none can)."""
    kinds = {m.kind for m in task.spec.media if m.surface == surface}
    tools = [t for t in task.spec.tools if kinds & (set(t.can_absorb) | set(t.can_push))]
    return max(float(np.hypot(*t.area_of_effect)) for t in tools or task.spec.tools)


def carries(body: SceneObject, transform: np.ndarray, size: tuple[float, float]) -> bool:
    """Whether ``body`` carries the surface of world pose ``transform`` and ``size``.

    Its top touches the plane under the surface: the body intersects the surface's
    rectangle, inset by :data:`CARRY_INSET_M` (a quarter of a side at most) so that an
    object beside it touching one edge does not count, thickened by
    :data:`TOUCH_TOLERANCE_M` to each side of the plane; and none of it rises more than
    that above the plane there (:data:`CARRY_ABOVE_M` of space above is checked), so the
    surface is not buried in it.
    """
    sx, sy = size
    inset = min(CARRY_INSET_M, sx / 4.0, sy / 4.0)
    rotation = transform[:3, :3]

    def slab_at(low: float, high: float) -> fcl.CollisionObject:
        centre = transform[:3, 3] + rotation @ np.array([sx / 2.0, sy / 2.0, (low + high) / 2.0])
        box = fcl.Box(sx - 2.0 * inset, sy - 2.0 * inset, high - low)
        return fcl.CollisionObject(box, fcl.Transform(rotation, centre))

    def hits(slab: fcl.CollisionObject) -> bool:
        return fcl.collide(slab, body.collision_object(), fcl.CollisionRequest()) > 0

    touch = TOUCH_TOLERANCE_M
    return hits(slab_at(-touch, touch)) and not hits(slab_at(touch, touch + CARRY_ABOVE_M))


def raised_part(local: np.ndarray, faces: np.ndarray, low: float, high: float) -> np.ndarray:
    """The points of a mesh (vertices in the surface frame) that bound its part between
    the heights ``low`` and ``high`` [m] above the plane: the vertices between them and
    where the triangles' edges cross either height.

    Their convex hull is that part of a convex object (an object that leans over the
    surface, or a table that rises above a tilted board beyond its edge, is in the
    tool's way only where it is above the plane; a wall cabinet over a counter not at
    all). Empty when no part of the mesh lies between the heights.
    """
    z = local[:, 2]
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    parts = [local[(z > low) & (z <= high)]]
    for height in (low, high):
        above = z > height
        crossing = edges[above[edges[:, 0]] != above[edges[:, 1]]]
        a, b = local[crossing[:, 0]], local[crossing[:, 1]]
        t = (height - a[:, 2]) / (b[:, 2] - a[:, 2])
        parts.append(a + (b - a) * t[:, None])
    return np.vstack(parts)


def _near(points: np.ndarray, size: tuple[float, float], margin: float) -> bool:
    """Whether the bounding box of ``points`` (surface frame) comes within ``margin`` [m]
    of the surface's bounds."""
    return bool(
        points[:, 0].max() >= -margin
        and points[:, 0].min() <= size[0] + margin
        and points[:, 1].max() >= -margin
        and points[:, 1].min() <= size[1] + margin
    )


def _surface(spec: SurfaceSpec, objects: dict[str, SceneObject], margin: float) -> Surface:
    transform = pose_matrix(spec.pose.xyz, spec.pose.rpy)
    transform.setflags(write=False)
    to_surface = invert(transform)
    size = (float(spec.size[0]), float(spec.size[1]))
    body: list[str] = [spec.body] if spec.body else []
    obstacles: list[str] = []
    footprints: dict[str, np.ndarray] = {}
    for name, obj in objects.items():
        local = transform_points(to_surface, obj.vertices)
        near = _near(local, size, margin)
        top = local[:, 2].max()
        if (
            spec.body is None
            and near
            and abs(top) <= TOUCH_TOLERANCE_M
            and carries(obj, transform, size)
        ):
            body.append(name)
            continue
        if name in body or not near or top <= TOUCH_TOLERANCE_M:
            continue
        raised = raised_part(local, obj.faces, TOUCH_TOLERANCE_M, margin + TOUCH_TOLERANCE_M)
        if not len(raised) or not _near(raised, size, margin):
            continue  # it is in the tool's way only away from the surface, or above it
        obstacles.append(name)
        # the convex hull of the projection of what is in the tool's way: exact for boxes
        # and cylinders, conservative for a non-convex mesh
        footprint = convex_hull_2d(raised[:, :2])
        footprint.setflags(write=False)
        footprints[name] = footprint
    return Surface(
        name=spec.name,
        transform=transform,
        size=size,
        skim_edges=tuple(spec.skim_edges),
        collect_goal=tuple(spec.collect_goal) if spec.collect_goal is not None else None,
        body=tuple(body),
        obstacles=tuple(obstacles),
        footprints=footprints,
        reach=margin / 2.0,
    )
