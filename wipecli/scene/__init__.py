"""The geometric state of a task: scene objects and surfaces (paper Sec. 4, G_s)."""

from wipecli.scene.build import Scene, build_scene
from wipecli.scene.objects import SceneObject
from wipecli.scene.surface import EDGES, Surface

__all__ = ["EDGES", "Scene", "SceneObject", "Surface", "build_scene"]
