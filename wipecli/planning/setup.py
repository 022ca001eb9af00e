"""One-time set-up of a plan, outside its clock: scene, robot model, collision model.

DESIGN §3 excludes imports, model loading and one-time caches (the collision-pair
filter, the capability map) from the computation time and reports them apart.
The bounds of the arm's reach (:func:`~wipecli.motion.reach.measure_reach`, 2000
random configurations: 0.14–0.19 s for TIAGo, 0.25–0.28 s for the Panda) are such
a cache: a property of the robot that path following asks before an IK search,
reported as ``reach_map``. Models and the reach are cached per task file, so
repeated plans (seeds, strategies, ``--strategy auto``, the benchmarks) load and
measure them once.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from wipecli.errors import InputError, RobotFileError, TaskFileError
from wipecli.robot.model import RobotModel
from wipecli.scene import Scene, build_scene
from wipecli.spatial import pose_matrix
from wipecli.symbolic import SymbolicPlan, plan_symbolic
from wipecli.task.task import Task

if TYPE_CHECKING:  # imported where measured: the set-up of whole-body plans only
    from wipecli.motion.reach import Reach


@dataclass(frozen=True)
class Setup:
    """What a plan needs loaded before its clock starts.

    Attributes:
        scene: The task's geometric state.
        robot: The planning model, the tools' mount applied, base at the task's pose.
        collision: Per tool name its collision model (whole-body plans only).
        timings_s: ``model_load``, ``collision_filter``, ``reach_map``, ``planner_load``
            [s] spent now.
        reach: The bounds of the arm's reach with the joints it wipes with
            (:func:`~wipecli.motion.reach.measure_reach`; whole-body plans only).
    """

    scene: Scene
    robot: RobotModel
    collision: dict[str, Any]
    timings_s: dict[str, float]
    reach: Reach | None = None

    @property
    def tcp_home(self) -> np.ndarray:
        """The TCP's world pose at the home posture."""
        return self.robot.tcp_pose(self.robot.home())


@dataclass
class _Loaded:
    """What is kept per task file: models, and what is measured of them once."""

    scene: Scene
    robot: RobotModel
    collision: dict[str, Any]
    reach: Reach | None = None


_CACHE: dict[tuple, _Loaded] = {}


def _key(task: Task) -> tuple:
    stamp = task.file.stat().st_mtime_ns if task.file.exists() else 0
    return (task.file, stamp, task.robot.file, tuple(task.spec.robot.base))


def _mount(task: Task) -> np.ndarray | None:
    mounts = {None if t.mount is None else (t.mount.xyz, t.mount.rpy) for t in task.spec.tools}
    if len(mounts) > 1:
        raise InputError(
            "the task's tools are mounted differently; one plan needs one tool mount "
            "(give every tool the same 'mount', or none)",
            file=task.file,
            key_path=("tools",),
        )
    (mount,) = mounts
    return None if mount is None else pose_matrix(*mount)


def prepare(task: Task, whole_body: bool, with_reach: bool = False) -> Setup:
    """Load (or take from the cache) everything a plan of ``task`` needs.

    Args:
        task: The task.
        whole_body: Build the collision models too (whole-body plans, and the
            commands that check or replay a trajectory).
        with_reach: Measure the bounds of the arm's reach too, unless measured
            already: what whole-body planning asks before its IK searches (checking
            and replaying do not).
    """
    from wipecli.robot import load_robot_model

    timings = {"model_load": 0.0, "collision_filter": 0.0, "reach_map": 0.0}
    key = _key(task)
    if key not in _CACHE:
        started = time.perf_counter()
        scene = build_scene(task)
        robot = load_robot_model(
            task.robot, tool_mount=_mount(task), base_pose=task.spec.robot.base
        )
        timings["model_load"] = time.perf_counter() - started
        _CACHE[key] = _Loaded(scene, robot, {})
    loaded = _CACHE[key]
    scene, robot, collision = loaded.scene, loaded.robot, loaded.collision
    if whole_body:
        from wipecli.collision import ToolShape, build_collision_model

        if with_reach and loaded.reach is None:
            from wipecli.motion.base_placement import wiping_joints
            from wipecli.motion.reach import measure_reach

            # a property of the robot, as the pair filter is: once, not once per plan
            started = time.perf_counter()
            loaded.reach = measure_reach(robot, wiping_joints(robot))
            timings["reach_map"] = time.perf_counter() - started
        for tool in task.spec.tools:
            if tool.name not in collision:
                started = time.perf_counter()
                model = build_collision_model(robot, scene, ToolShape.from_task(task, tool.name))
                spent = time.perf_counter() - started
                # the pair filter (sampled once, then cached) apart from the geometry build
                timings["collision_filter"] += model.self_filter.setup_time_s
                timings["model_load"] += spent - model.self_filter.setup_time_s
                collision[tool.name] = model
    started = time.perf_counter()
    plan_symbolic(task)  # imports unified-planning and caches the domain
    timings["planner_load"] = time.perf_counter() - started
    return Setup(scene, robot, dict(collision), timings, loaded.reach if whole_body else None)


def first_tool(task: Task, symbolic: SymbolicPlan) -> str:
    """The tool the robot holds at the start: the first wiping action's, or for a plan
    without one the task's first tool."""
    steps = symbolic.wiping_actions
    return steps[0].args[0] if steps else task.spec.tools[0].name


def check_start(task: Task, setup: Setup, tool: str) -> None:
    """Every trajectory starts where the task file puts the robot, in its home posture
    holding ``tool`` (the first action's); a start in collision is bad input, not a
    plan to attempt. Needs a whole-body ``setup``.

    Raises:
        TaskFileError: the robot or its tool overlaps a scene object at ``robot.base``,
            or the tool as the task mounts it overlaps the robot.
        RobotFileError: the home posture collides with the robot itself.
    """
    robot = setup.robot
    contacts = setup.collision[tool].check(robot.home())
    if not contacts:
        return
    with_scene = [c for c in contacts if c.b.startswith("scene:")]
    shown = with_scene or contacts
    pairs = ", ".join(f"{c.a} / {c.b}" for c in shown[:3])
    more = f" and {len(shown) - 3} more" if len(shown) > 3 else ""
    base = [round(float(v), 3) for v in task.spec.robot.base]
    if with_scene:
        raise TaskFileError(
            f"the robot at {base} collides with the scene in its home posture ({pairs}{more}); "
            "place it clear of the obstacles",
            file=task.file,
            key_path=("robot", "base"),
            line=task.line_of(("robot", "base")),
        )
    with_tool = [c for c in contacts if f"tool:{tool}" in (c.a, c.b)]
    if with_tool:
        index = next(i for i, t in enumerate(task.spec.tools) if t.name == tool)
        key_path = ("tools", index, "mount")
        listed = ", ".join(f"{c.a} / {c.b}" for c in with_tool[:3])
        raise TaskFileError(
            f"tool '{tool}', as mounted, collides with the robot in its home posture "
            f"({listed}); change the tool's mount or mesh",
            file=task.file,
            key_path=key_path,
            line=task.line_of(key_path),
        )
    raise RobotFileError(
        f"the home posture collides with the robot itself ({pairs}{more})",
        file=robot.robot_file.file,
        key_path=("home",),
    )
