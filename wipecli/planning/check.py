"""``wipe check``: everything a task file says, validated, with its symbolic plan.

Nothing is planned geometrically. The task file is loaded and cross-checked, the
goal is planned symbolically, every wiping step is grounded through the action
library, the scene, the robot model and its collision models are built (the
robot file's URDF, frames and postures checked, the robot's start pose checked
for collisions) and each medium's particles are drawn, so the errors ``wipe
plan`` would report about the task and robot files are reported here.
A tool larger than the surface it wipes, a collect goal that no edge can reach
(within an obstacle's collision sphere) or few can (closer to an edge than half the
tool's depth) and a fixed base mounted on nothing are warned of.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wipecli.actions import GroundedAction, ground
from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.planning.particles import initial_particles
from wipecli.planning.setup import check_start, first_tool, prepare
from wipecli.scene import Scene
from wipecli.symbolic import SymbolicPlan, plan_symbolic
from wipecli.task import Task, load_task

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TaskCheck:
    """A checked task file.

    Attributes:
        task: The loaded task.
        symbolic: Its symbolic plan.
        particle_counts: Per medium, how many particles it starts with.
        roles: Per scene object, what it is to the surfaces: ``carries <surface>``
            (part of its body) or ``obstacle to <surface>``; empty for neither.
    """

    task: Task
    symbolic: SymbolicPlan
    particle_counts: dict[str, int]
    roles: dict[str, list[str]]


def check_task(path: Path, goal: str | None = None) -> TaskCheck:
    """Load and check the task file at ``path`` (``goal`` replaces its goal).

    Raises:
        WipeError: The file, its goal or its particles are invalid (the subclass
            names the file and key).
    """
    task = load_task(path, goal=goal)
    symbolic = plan_symbolic(task)
    grounded = [ground(task, step.name, step.args) for step in symbolic.wiping_actions]
    setup = prepare(task, whole_body=True)
    check_start(task, setup, first_tool(task, symbolic))
    scene = setup.scene
    for action in grounded:
        _warn_if_tool_outsizes(action, scene)
        if action.name == "collect":
            _warn_if_goal_blocked(action, scene)
            _warn_if_goal_at_edge(action, scene)
    if setup.robot.robot_file.base_type == "fixed":
        _warn_if_mounted_on_nothing(task, scene)
    counts = {
        m.name: len(initial_particles(task, m.name, scene.surfaces[m.surface]))
        for m in task.spec.media
    }
    surfaces = list(scene.surfaces.values())
    roles = {
        obj.name: [f"carries {s.name}" for s in surfaces if obj.name in s.body]
        + [f"obstacle to {s.name}" for s in surfaces if obj.name in s.obstacles]
        for obj in task.spec.scene
    }
    return TaskCheck(task, symbolic, counts, roles)


def _warn_if_tool_outsizes(action: GroundedAction, scene: Scene) -> None:
    """Warn when the tool's area of effect fits the surface in neither orientation: its
    footprint then reaches past the surface's edges wherever it is put down."""
    surface = scene.surfaces[action.surface]
    a, b = (float(v) for v in action.tool.area_of_effect)
    w, h = (float(v) for v in surface.size)
    if (a > w or b > h) and (b > w or a > h):
        log.warning(
            "%s %s on '%s': the area of effect of tool '%s' (%.3f x %.3f m) fits the surface "
            "(%.3f x %.3f m) in neither orientation",
            action.name,
            action.medium.name,
            surface.name,
            action.tool.name,
            a,
            b,
            w,
            h,
        )


def _warn_if_goal_blocked(action: GroundedAction, scene: Scene) -> None:
    """Warn when the collect goal lies within the tool's collision sphere of an
    obstacle: no edge can reach it, and every plan of the action collects nothing."""
    surface = scene.surfaces[action.surface]
    sphere = CollisionSphere(surface, scene.obstacles_of(surface.name), action.tool.area_of_effect)
    goal = np.asarray(surface.collect_goal, dtype=float)
    (obstacle,) = sphere.blocking(goal[None, :])
    if obstacle is not None:
        log.warning(
            "collect %s on '%s': the collect goal (%.3f, %.3f) is within the collision sphere "
            "(%.0f mm across) of '%s', so no edge can reach it and a plan collects nothing",
            action.medium.name,
            surface.name,
            goal[0],
            goal[1],
            1e3 * sphere.diameter,
            obstacle,
        )


def _warn_if_goal_at_edge(action: GroundedAction, scene: Scene) -> None:
    """Warn when the collect goal lies closer to an edge of its surface than half the
    tool's depth (b/2, DESIGN §3's leading face): a sweep that ends there pushes its
    pile over the edge, which the trees refuse (:func:`~wipecli.sdg.sweep_rule.keeps_medium_on`),
    so few edges reach the goal, or none (the chopping board's goal 2 cm from its edge:
    5.25 % collected, 3.5 cm: 97.75 %, --cartesian)."""
    surface = scene.surfaces[action.surface]
    x, y = (float(v) for v in surface.collect_goal)
    sx, sy = (float(v) for v in surface.size)
    gaps = {"-x": x, "+x": sx - x, "-y": y, "+y": sy - y}
    edge = min(gaps, key=gaps.__getitem__)
    depth = float(action.tool.area_of_effect[1])
    if gaps[edge] < depth / 2.0:
        log.warning(
            "collect %s on '%s': the collect goal (%.3f, %.3f) lies %.0f mm from the surface's "
            "%s edge, less than half the depth of tool '%s' (%.0f mm): a sweep that ends "
            "there would push its pile over the edge, so few edges reach it, or none",
            action.medium.name,
            surface.name,
            x,
            y,
            1e3 * gaps[edge],
            edge,
            action.tool.name,
            1e3 * depth / 2.0,
        )


MOUNT_GAP_M = 0.01
"""How far [m] above the floor or an object's top a fixed base may be mounted and
still stand on it."""


def _warn_if_mounted_on_nothing(task: Task, scene: Scene) -> None:
    """Warn when a fixed base is mounted above the floor with no scene object's top just
    below its mount point: a z given wrong (a table's 0.75 typed as 7.5) plans as a
    robot hanging in the air."""
    x, y, z = (float(v) for v in task.spec.robot.base[:3])
    if z <= MOUNT_GAP_M:
        return
    for obj in scene.objects.values():
        low, high = obj.aabb
        inside = low[0] <= x <= high[0] and low[1] <= y <= high[1]
        if inside and -MOUNT_GAP_M <= z - high[2] <= MOUNT_GAP_M:
            return
    log.warning(
        "the robot is mounted at (%.3f, %.3f, %.3f) m, above the floor, on no scene object "
        "(none has its top within %.0f mm of that height there): check robot.base",
        x,
        y,
        z,
        1e3 * MOUNT_GAP_M,
    )
