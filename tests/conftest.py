"""Shared fixtures: the repository's folders and task files.

Hypothesis runs derandomized, so the suite (and CI) gives the same verdict on every
run; ``pytest --hypothesis-profile=default`` draws new random examples to look for
failures.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("deterministic", derandomize=True)
settings.load_profile("deterministic")

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks"
SCENARIOS = [TASKS / f"{name}.yaml" for name in ("chopping_board", "table", "windshield")]
EXAMPLES = sorted((TASKS / "examples").glob("*.yaml"))


@pytest.fixture
def root() -> Path:
    return ROOT


BOARD_BASE_POSE = [0.117, -0.023, -0.35]
"""Where base placement puts TIAGo for the chopping board."""


def board_at(base_pose):  # noqa: ANN001, ANN201
    """TIAGo at ``base_pose`` by the chopping board: a motion context seeded 0, the board,
    the sponge's yaw offsets."""
    import numpy as np

    from wipecli.collision import ToolShape, build_collision_model
    from wipecli.motion.context import MotionContext
    from wipecli.motion.free_dof import yaw_offsets
    from wipecli.motion.kinematics import movable_joints
    from wipecli.robot import load_robot_model
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    task = load_task(TASKS / "chopping_board.yaml")
    scene = build_scene(task)
    robot = load_robot_model(task.robot, base_pose=base_pose)
    collision = build_collision_model(robot, scene, ToolShape.from_task(task, "sponge"))
    ctx = MotionContext(robot, collision, movable_joints(robot), np.random.default_rng(0))
    return ctx, scene.surfaces["chopping_board"], yaw_offsets(task.tool("sponge"))


@pytest.fixture(scope="module")
def board():
    """TIAGo at its chopping-board base pose: motion context, the board, the sponge's offsets."""
    return board_at(BOARD_BASE_POSE)


def board_surface():  # noqa: ANN201
    """The chopping board's surface, from the shipped task."""
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    return build_scene(load_task(TASKS / "chopping_board.yaml")).surfaces["chopping_board"]


def swallowing_ctrl_c(then):  # noqa: ANN001, ANN202
    """A stage that swallows Ctrl-C as trimesh's optional imports do, then does ``then``."""
    import os
    import signal

    def stage(*args, **kwargs):  # noqa: ANN202
        try:
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):  # the handler runs between bytecodes
                pass
        except BaseException:  # noqa: BLE001, S110 - what the library does
            pass
        return then(*args, **kwargs)

    return stage


def ur10_robot_file(folder: Path, home: str) -> Path:
    """A robot file of example-robot-data's UR10 (no SRDF; joints of ±2π but the elbow's
    ±π) with the ``home`` posture given as a YAML flow mapping, written into ``folder``."""
    path = folder / "ur10.yaml"
    path.write_text(
        "name: ur10\nurdf: robots/ur_description/urdf/ur10_robot.urdf\nsrdf: null\n"
        "base: {type: fixed, footprint_radius: 0.10}\n"
        "tool_mount_frame: tool0\ntool_mount: {xyz: [0.0, 0.0, 0.05], rpy: [0.0, 0.0, 0.0]}\n"
        "active_joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,"
        " wrist_2_joint, wrist_3_joint]\n"
        f"home: {home}\n"
        "stowed: {shoulder_pan_joint: 0.0, shoulder_lift_joint: -1.5708, elbow_joint: 2.5,"
        " wrist_1_joint: -2.5, wrist_2_joint: -1.5708, wrist_3_joint: 0.0}\n"
        "limits:\n  revolute: {velocity_max: 1.0, acceleration: 2.0}\n"
        "  prismatic: {acceleration: 0.1}\n"
        "  base: {linear_velocity: 0.5, linear_acceleration: 1.0, yaw_velocity: 1.0,"
        " yaw_acceleration: 2.0}\n"
    )
    return path
