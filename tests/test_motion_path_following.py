"""Algorithm 1: the free-DOF yaw switch around an obstacle, and the global fallback."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from wipecli.collision import ToolShape, build_collision_model
from wipecli.motion import path_following
from wipecli.motion.context import MAX_JOINT_STEP_RAD, MotionContext
from wipecli.motion.free_dof import yaw_offsets
from wipecli.motion.kinematics import max_joint_distance, movable_joints, pose_error
from wipecli.motion.path_following import follow_edge, tcp_target
from wipecli.robot import load_robot_model
from wipecli.scene import build_scene
from wipecli.task import load_task

ROOT = Path(__file__).resolve().parents[1]
A = np.array([0.15, 0.10])  # an edge along the board's x, in the surface frame [m]
B = np.array([0.21, 0.10])
# The default yaw puts TCP ±y along the motion: the sponge's long side (0.10 m) lies across
# the edge and reaches 5 cm to each side; turned by 90° it reaches only 3.5 cm.
DEFAULT_YAW = math.pi / 2.0


def _task_with_block(tmp_path: Path, lateral_m: float | None) -> Path:
    """The chopping board with a low block standing beside the edge, ``lateral_m`` from it."""
    data = yaml.safe_load((ROOT / "tasks" / "chopping_board.yaml").read_text())
    data["tools"][0]["mesh"] = str(ROOT / "meshes" / "sponge.stl")
    if lateral_m is not None:
        # surface (u, v) -> world (0.63 + v, 0.20 - u); the block is 1 cm thick, 3 cm high
        v = 0.10 + lateral_m + 0.005
        data["scene"].append(
            {"name": "block", "box": [0.01, 0.16, 0.03], "pose": {"xyz": [0.63 + v, 0.02, 0.785]}}
        )
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _context(task_file: Path) -> tuple[MotionContext, object, np.ndarray]:
    task = load_task(task_file)
    scene = build_scene(task)
    robot = load_robot_model(task.robot, base_pose=[0.0, 0.0, 0.0])
    collision = build_collision_model(robot, scene, ToolShape.from_task(task, "sponge"))
    ctx = MotionContext(robot, collision, movable_joints(robot), np.random.default_rng(0))
    surface = scene.surfaces["chopping_board"]
    return ctx, surface, yaw_offsets(task.tool("sponge"))


def _start(ctx: MotionContext, surface, yaw: float) -> np.ndarray:  # noqa: ANN001
    """A collision-free IK solution at node A with the given yaw."""
    q = ctx.ik_free(tcp_target(surface, A, yaw), ctx.robot.home(), frozenset(surface.body))
    assert q is not None, f"no collision-free IK solution at {A} with yaw {yaw}"
    return q


def _assert_follows(ctx: MotionContext, surface, q_start, solution) -> None:  # noqa: ANN001
    allowed = frozenset(surface.body)
    previous = q_start
    for q, xy, yaw in zip(
        solution.configurations, solution.poses.xy, solution.poses.yaw, strict=True
    ):
        position_error, angle_error = pose_error(ctx.robot, q, tcp_target(surface, xy, yaw))
        assert position_error < 1e-3 and angle_error < 1e-2
        assert not ctx.collision.in_collision(q, allowed=allowed)
        if not solution.reconnect:
            assert max_joint_distance(previous, q) <= MAX_JOINT_STEP_RAD + 1e-9
        previous = q
    assert np.allclose(solution.poses.xy[-1], B)


@pytest.fixture(scope="module")
def blocked(tmp_path_factory):
    return _context(_task_with_block(tmp_path_factory.mktemp("blocked"), lateral_m=0.042))


def test_the_default_yaw_collides_with_the_block_but_a_quarter_turn_does_not(blocked):
    ctx, surface, _ = blocked
    allowed = frozenset(surface.body)
    q_turned = _start(ctx, surface, DEFAULT_YAW - math.pi / 2.0)
    assert ctx.free(q_turned, allowed)
    default = ctx.ik_cold(tcp_target(surface, A, DEFAULT_YAW), q_turned, restarts=20)
    assert default.success
    assert "scene:block" in {c.b for c in ctx.collision.check(default.q, allowed=allowed)}


def test_algorithm_1_switches_to_a_free_yaw_when_the_obstacle_blocks_the_default(blocked):
    ctx, surface, offsets = blocked
    q_start = _start(ctx, surface, DEFAULT_YAW - math.pi / 2.0)
    solution = follow_edge(
        ctx, surface, frozenset(surface.body), q_start, A, B,
        DEFAULT_YAW - math.pi / 2.0, DEFAULT_YAW, offsets,
    )  # fmt: skip
    assert solution is not None and solution.method == "local"
    assert abs(abs(solution.offset) - math.pi / 2.0) < 1e-6  # offsets 0 .. 75° all collide
    assert ctx.stats.yaw_switches == 1
    _assert_follows(ctx, surface, q_start, solution)


def test_without_an_obstacle_the_default_yaw_is_kept(tmp_path):
    ctx, surface, offsets = _context(_task_with_block(tmp_path, lateral_m=None))
    q_start = _start(ctx, surface, DEFAULT_YAW)
    solution = follow_edge(
        ctx, surface, frozenset(surface.body), q_start, A, B, DEFAULT_YAW, DEFAULT_YAW, offsets
    )
    assert solution is not None and solution.offset == 0.0 and solution.method == "local"
    _assert_follows(ctx, surface, q_start, solution)


def test_when_every_local_alternative_fails_the_global_method_solves_the_edge(blocked, monkeypatch):
    ctx, surface, offsets = blocked
    q_start = _start(ctx, surface, DEFAULT_YAW - math.pi / 2.0)
    tried = []

    def failing_local(ctx, surface, allowed, q_start, poses):  # noqa: ANN001, ANN202
        tried.append(poses)
        return []

    # the global method, imported first, keeps the real one for its turns in place (else
    # the count below depended on whether an earlier test had imported it)
    import wipecli.motion.ladder  # noqa: F401

    monkeypatch.setattr(path_following, "follow_local", failing_local)
    solution = follow_edge(
        ctx, surface, frozenset(surface.body), q_start, A, B,
        DEFAULT_YAW - math.pi / 2.0, DEFAULT_YAW, offsets,
    )  # fmt: skip
    assert len(tried) == len(offsets)  # every alternative was tried locally first
    assert solution is not None and solution.method == "global"
    assert ctx.stats.global_edges == 1
    _assert_follows(ctx, surface, q_start, solution)


def test_a_push_tries_only_the_alternatives_that_keep_the_medium_on(blocked, monkeypatch):
    """Offsets the sweep rule refuses are tried neither locally nor by the global method;
    the path's own yaw (offset 0) always is."""
    from wipecli.motion import ladder

    ctx, surface, offsets = blocked
    q_start = _start(ctx, surface, DEFAULT_YAW - math.pi / 2.0)
    tried, asked, given = [], [], []

    def failing_local(ctx, surface, allowed, q_start, poses):  # noqa: ANN001, ANN202
        tried.append(float(poses.yaw[-1]))
        return []

    def recording_ladder(*args):  # noqa: ANN002, ANN202
        given.append(args[-1])

    def keeps_on(offset: float) -> bool:
        asked.append(offset)
        return abs(offset) > 2.0  # only the twin and its neighbours

    monkeypatch.setattr(path_following, "follow_local", failing_local)
    monkeypatch.setattr(ladder, "solve_ladder", recording_ladder)
    follow_edge(
        ctx, surface, frozenset(surface.body), q_start, A, B,
        DEFAULT_YAW - math.pi / 2.0, DEFAULT_YAW, offsets, keeps_on,
    )  # fmt: skip
    expected = [0.0] + [float(o) for o in offsets[1:] if abs(o) > 2.0]
    assert len(asked) == len(offsets) - 1  # offset 0 is not asked about
    assert len(tried) == len(expected) == 1 + 9  # 0, 180°, ±165°, ±150°, ±135°, ±120°
    assert given and given[0].tolist() == expected


def test_yaw_offsets_are_tried_by_the_footprints_turn_and_a_full_circle_counts_pi_once(blocked):
    """The sponge's rectangle turned by π is the same footprint: π (the default's twin)
    comes right after the default, ±165° with ±15°, and so on; the smaller offset first."""
    _, _, offsets = blocked
    assert len(offsets) == 24  # 15° steps over the full circle
    assert np.isclose(np.abs(offsets).max(), math.pi)
    turn = np.abs(offsets) % math.pi
    footprint = np.minimum(turn, math.pi - turn)
    assert offsets[0] == 0.0 and np.isclose(abs(offsets[1]), math.pi)
    assert np.all(np.diff(footprint) >= -1e-6)  # the task gives the step to 8 decimals
    assert np.round(np.degrees(offsets[2:6])).tolist() == [15.0, -15.0, 165.0, -165.0]
    assert np.isclose(abs(offsets[-1]), math.pi / 2.0)  # the short side leading comes last


def test_a_yaw_step_given_to_four_decimals_orders_and_counts_pi_alike():
    from wipecli.task.schema import ToolSpec

    spec = {"name": "t", "mesh": "t.stl", "area_of_effect": [0.1, 0.07]}
    tool = ToolSpec.model_validate({**spec, "free_dof": {"yaw": [-3.1416, 3.1416, 0.2618]}})
    offsets = yaw_offsets(tool)
    assert len(offsets) == 24  # ±3.1416 is one direction
    assert np.round(np.degrees(np.abs(offsets[:6]))).tolist() == [0, 180, 15, 15, 165, 165]
    assert np.sum(np.isclose(np.abs(offsets), math.pi)) == 1
