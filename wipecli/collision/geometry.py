"""Collision geometry of robot links, the tool and the scene, in one pinocchio GeometryModel.

Everything is attached to the planning model of :class:`wipecli.robot.RobotModel`
(reduced, with the base joints in front): a link's collision elements are read from
the URDF on the *full* model and re-attached to the frame of the same name in the
planning model, so a link follows the base joints and locked joints sit at the home
posture. Link meshes become their convex hulls (:mod:`wipecli.collision.hulls`). The
tool hangs on the ``tcp`` frame; scene objects are fixed to the universe.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wipecli.collision.adjacency import body_frame_id
from wipecli.collision.hulls import coal_convex, coal_mesh, convex_hull, hull_of_geometry
from wipecli.errors import RobotFileError, TaskFileError
from wipecli.robot.model import RobotModel
from wipecli.robot.robot_file import package_dirs
from wipecli.robot.urdf import UrdfError, build_collision_geometry, build_model
from wipecli.scene.build import Scene
from wipecli.scene.objects import load_mesh
from wipecli.spatial import invert, transform_points

TOOL_BOX_HEIGHT_M = 0.02
"""Thickness of the box that stands in for a tool without a mesh, below the TCP [m]."""
TOOL_PREFIX = "tool:"
SCENE_PREFIX = "scene:"


@dataclass(frozen=True)
class ToolShape:
    """The tool's body: its mesh (origin = TCP, body at z <= 0) or, without one, a box.

    Attributes:
        name: The tool's name in the task file.
        mesh: Mesh file, or None for a box of area_of_effect x 0.02 m below the TCP.
        area_of_effect: Footprint [m] along TCP +x and +y.
    """

    name: str
    mesh: Path | None
    area_of_effect: tuple[float, float]

    @classmethod
    def from_task(cls, task: Any, name: str) -> ToolShape:
        """The shape of tool ``name`` of a :class:`wipecli.task.Task` (mesh path resolved)."""
        spec = task.tool(name)
        mesh = task.resolve(spec.mesh) if spec.mesh else None
        return cls(name, mesh, (float(spec.area_of_effect[0]), float(spec.area_of_effect[1])))


@dataclass(frozen=True, eq=False)
class CollisionGeometry:
    """Geometry objects of robot, tool and scene (no collision pairs yet).

    Attributes:
        model: pinocchio GeometryModel over ``robot.model``.
        bodies: Body name per geometry object: the link name, ``"tool:<name>"`` or
            ``"scene:<name>"`` (a link may own several geometry objects).
        kinds: ``"link"``, ``"tool"`` or ``"scene"`` per geometry object.
        joints: Parent joint (index in ``robot.model``) per geometry object.
    """

    model: Any
    bodies: tuple[str, ...]
    kinds: tuple[str, ...]
    joints: tuple[int, ...]

    def indices(self, kind: str) -> list[int]:
        """Indices of the geometry objects of one kind."""
        return [i for i, k in enumerate(self.kinds) if k == kind]

    @property
    def links(self) -> list[str]:
        """Names of the links with collision geometry, in model order, each once."""
        return list(dict.fromkeys(self.bodies[i] for i in self.indices("link")))


def build_geometry(
    robot: RobotModel, scene: Scene | None = None, tool: ToolShape | None = None
) -> CollisionGeometry:
    """Geometry objects of the robot's links, and of the tool and the scene where given.

    Raises:
        RobotFileError: The URDF's collision geometry cannot be read.
        TaskFileError: The tool mesh cannot be read.
    """
    import pinocchio as pin

    geometry = pin.GeometryModel()
    bodies: list[str] = []
    kinds: list[str] = []
    for link, obj in link_geometry(robot):
        geometry.addGeometryObject(obj)
        bodies.append(link)
        kinds.append("link")
    if tool is not None:
        geometry.addGeometryObject(tool_geometry(robot, tool))
        bodies.append(TOOL_PREFIX + tool.name)
        kinds.append("tool")
    for name, obj in scene_geometry(scene).items() if scene is not None else ():
        geometry.addGeometryObject(obj)
        bodies.append(SCENE_PREFIX + name)
        kinds.append("scene")
    joints = tuple(int(obj.parentJoint) for obj in geometry.geometryObjects)
    return CollisionGeometry(geometry, tuple(bodies), tuple(kinds), joints)


def link_geometry(robot: RobotModel) -> list[tuple[str, Any]]:
    """(link name, GeometryObject) for each URDF collision element, on ``robot.model``.

    A mesh becomes its convex hull; primitives (box, cylinder, sphere) stay exact.
    """
    import pinocchio as pin

    path = robot.robot_file.urdf_path
    try:
        full = build_model(path)
        # a mesh path that is neither package:// nor absolute is the URDF's folder's
        source = build_collision_geometry(full, path, [*package_dirs(), str(path.parent)])
    except UrdfError as e:
        msg = f"cannot read the collision geometry of {path}: {e}"
        raise RobotFileError(msg, file=robot.robot_file.file, key_path=("urdf",)) from e
    model, out = robot.model, []
    for obj in source.geometryObjects:
        frame = full.frames[obj.parentFrame]  # the link's body frame, on the same joint
        in_link = frame.placement.inverse() * obj.placement
        frame_id = body_frame_id(model, frame.name)
        target = model.frames[frame_id]
        placement = target.placement * in_link
        geometry = hull_of_geometry(obj.geometry)
        joint = target.parentJoint
        out.append((frame.name, pin.GeometryObject(obj.name, joint, frame_id, placement, geometry)))
    return out


def tool_geometry(robot: RobotModel, tool: ToolShape) -> Any:
    """The tool's GeometryObject on the TCP frame: its mesh's convex hull, or a box
    of ``area_of_effect`` x 0.02 m whose top face is the TCP's contact face."""
    import coal
    import pinocchio as pin

    frame = robot.model.frames[robot.tcp_frame_id]
    placement = frame.placement
    if tool.mesh is not None:
        try:
            mesh = load_mesh(tool.mesh)
        except ValueError as e:
            raise TaskFileError(f"cannot read the mesh of tool '{tool.name}': {e}") from e
        geometry = coal_convex(*convex_hull(np.asarray(mesh.vertices)))
    else:
        a, b = tool.area_of_effect
        geometry = coal.Box(a, b, TOOL_BOX_HEIGHT_M)
        below = pin.SE3(np.eye(3), np.array([0.0, 0.0, -TOOL_BOX_HEIGHT_M / 2]))
        placement = placement * below
    name = TOOL_PREFIX + tool.name
    return pin.GeometryObject(name, frame.parentJoint, robot.tcp_frame_id, placement, geometry)


def scene_geometry(scene: Scene) -> dict[str, Any]:
    """Scene object name -> GeometryObject fixed to the universe (boxes and cylinders
    exact, meshes as their triangles: static objects need no hull)."""
    import coal
    import pinocchio as pin

    out = {}
    for name, obj in scene.objects.items():
        if obj.shape == "box":
            geometry = coal.Box(*np.asarray(obj.geometry.side, dtype=float))
        elif obj.shape == "cylinder":
            geometry = coal.Cylinder(float(obj.geometry.radius), float(obj.geometry.lz))
        else:
            local = transform_points(invert(obj.transform), obj.vertices)
            geometry = coal_mesh(local, obj.faces)
        placement = pin.SE3(np.array(obj.transform, dtype=float))
        out[name] = pin.GeometryObject(SCENE_PREFIX + name, 0, 0, placement, geometry)
    return out


def index_pairs(a: Sequence[int], b: Sequence[int]) -> list[tuple[int, int]]:
    """All geometry index pairs (i, j), i < j, with one index in ``a`` and one in ``b``."""
    return sorted({(min(i, j), max(i, j)) for i in a for j in b if i != j})
