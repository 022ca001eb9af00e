"""``wipe check``: everything a task file says, validated, with its symbolic plan.

Nothing is planned geometrically. The task file is loaded and cross-checked, the
goal is planned symbolically, every wiping step is grounded through the action
library, the scene, the robot model and its collision models are built (the
robot file's URDF, frames and postures checked, the robot's start pose checked
for collisions) and each medium's particles are drawn, so the errors ``wipe
plan`` would report about the task and robot files are reported here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wipecli.actions import ground
from wipecli.planning.particles import initial_particles
from wipecli.planning.setup import check_start, first_tool, prepare
from wipecli.symbolic import SymbolicPlan, plan_symbolic
from wipecli.task import Task, load_task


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
    for step in symbolic.wiping_actions:
        ground(task, step.name, step.args)
    setup = prepare(task, whole_body=True)
    check_start(task, setup, first_tool(task, symbolic))
    scene = setup.scene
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
