"""The arm's reach: what it excludes must be out of reach indeed."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wipecli.motion.base_placement import slow_joints, wiping_joints
from wipecli.motion.kinematics import movable_joints, sample_configuration
from wipecli.motion.reach import Reach, measure_reach
from wipecli.robot import load_robot_file, load_robot_model


@pytest.fixture(scope="module", params=["tiago", "panda"])
def arm(request):  # noqa: ANN001, ANN201
    robot = load_robot_model(load_robot_file(request.param))
    movable = wiping_joints(robot)
    return robot, movable, measure_reach(robot, movable)


def test_the_wrist_sits_a_tool_length_behind_the_tcp(arm):
    robot, _, reach = arm
    assert reach.wrist is not None and reach.shoulder != reach.wrist
    assert 0.1 < -reach.wrist_offset[2] < 0.3  # behind the TCP, along its axis
    assert np.hypot(*reach.wrist_offset[:2]) < 1e-9
    assert reach.wrist_radius < reach.tcp_radius


def test_no_pose_the_arm_reaches_is_excluded(arm):
    """Contact poses from forward kinematics of random configurations (the surface normal
    is then the TCP's −z): the arm reaches every one, so none may be excluded, at any
    shoulder position the fixed joints give."""
    robot, movable, reach = arm
    rng = np.random.default_rng(7)
    home = robot.home()
    for _ in range(500):
        q = sample_configuration(robot, rng, movable, home)
        tcp = robot.tcp_pose(q)
        start = sample_configuration(robot, rng, movable, home)  # same fixed joints
        assert not reach.excludes(robot, start, tcp[:3, 3], -tcp[:3, 2])


def test_a_node_the_wrist_cannot_follow_the_tcp_to_is_excluded(arm):
    """Inside the TCP's sphere, on a wall facing away from the shoulder: the wrist would
    have to stand a tool length farther out than it ever does."""
    robot, _, reach = arm
    q = robot.home()
    shoulder = robot.frame_pose(q, reach.shoulder)[:3, 3]
    out = np.array([1.0, 0.0, 0.0])
    position = shoulder + (reach.wrist_radius + 0.01 + reach.wrist_offset[2]) * out
    assert np.linalg.norm(position - shoulder) < reach.tcp_radius
    assert not reach.excludes(robot, q, position)  # the TCP alone could be there
    assert reach.excludes(robot, q, position, normal=out)
    assert not reach.excludes(robot, q, position, normal=-out)  # facing the shoulder
    assert reach.excludes(robot, q, shoulder + (reach.tcp_radius + 0.01) * out)


def test_the_wrist_circle_is_measured_at_its_nearest_point():
    """A tool mounted off the wrist's axis: the wrist turns with the yaw on a circle, and
    a node is excluded only when all of the circle is out of the wrist's reach (checked
    against the circle sampled at every degree)."""
    robot = SimpleNamespace(frame_pose=lambda q, frame: np.eye(4))  # the shoulder at 0
    offset = np.array([0.05, 0.03, -0.15])
    reach = Reach(np.ones(2, dtype=bool), "shoulder", 10.0, "wrist", offset, 0.6)
    rng = np.random.default_rng(3)
    yaws = np.radians(np.arange(360))
    decided = {True: 0, False: 0}
    for _ in range(400):
        position = rng.uniform(-0.8, 0.8, 3)
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        # a TCP frame with +z = −normal, turned by each yaw about it
        x0 = np.cross(normal, [0.0, 0.0, 1.0] if abs(normal[2]) < 0.9 else [1.0, 0.0, 0.0])
        x0 /= np.linalg.norm(x0)
        y0 = np.cross(-normal, x0)
        nearest = min(
            np.linalg.norm(
                position
                + offset[0] * (math.cos(a) * x0 + math.sin(a) * y0)
                + offset[1] * (-math.sin(a) * x0 + math.cos(a) * y0)
                - offset[2] * normal
            )
            for a in yaws
        )
        excluded = reach.excludes(robot, np.zeros(1), position, normal)
        if abs(nearest - 0.6) > 1e-3:  # a degree's sampling is that close to the circle
            assert excluded == (nearest > 0.6)
            decided[excluded] += 1
    assert decided[True] > 20 and decided[False] > 20


def test_a_prismatic_first_joint_excludes_nothing():
    """TIAGo with its torso movable: the torso carries the shoulder up and down, so no
    distance from it bounds the reach."""
    robot = load_robot_model(load_robot_file("tiago"))
    reach = measure_reach(robot, movable_joints(robot))
    assert reach.shoulder == "torso_lift_joint"
    assert not reach.excludes(robot, robot.home(), np.array([50.0, 0.0, 0.0]), np.eye(3)[2])


def test_a_joint_held_between_the_shoulder_and_the_tcp_excludes_nothing():
    """The distances are measured with the held joints at home; held elsewhere (as the
    torso heights are, were the lift after the shoulder) they would bound nothing."""
    robot = load_robot_model(load_robot_file("tiago"))
    movable = wiping_joints(robot)
    movable[robot.joint_names.index("arm_4_joint")] = False  # the elbow held
    reach = measure_reach(robot, movable)
    assert reach.shoulder == "arm_1_joint" and reach.tcp_radius == math.inf
    assert not reach.excludes(robot, robot.home(), np.array([50.0, 0.0, 0.0]), np.eye(3)[2])


def test_path_following_gives_up_a_node_only_the_wrist_bound_excludes_without_ik(board):
    """An edge to a node inside the TCP's sphere, on the board, that the wrist cannot
    follow the TCP to: abandoned before any IK. One a little nearer, which only a wrist
    below the board could not reach, is searched: the callers pass the surface's normal
    the right way round."""
    from wipecli.motion.context import MotionContext
    from wipecli.motion.path_following import follow_edge

    held, surface, offsets = board
    movable = wiping_joints(held.robot)
    ctx = MotionContext(held.robot, held.collision, movable, np.random.default_rng(0))
    q = ctx.robot.home()
    a, n = np.array([0.2, 0.1]), surface.normal

    def node(test) -> np.ndarray:  # noqa: ANN001
        for x in np.arange(0.2, 3.0, 0.005):  # along the board's x axis, away from the robot
            b = np.array([x, 0.1])
            if test(surface.to_world(b[None, :])[0]):
                return b
        pytest.fail("no such node")

    beyond = node(lambda p: ctx.out_of_reach(q, p, n) and not ctx.out_of_reach(q, p))
    nearer = node(lambda p: ctx.out_of_reach(q, p, -n) and not ctx.out_of_reach(q, p, n))
    for b, searched in ((beyond, False), (nearer, True)):
        calls = ctx.stats.ik_calls
        solved = follow_edge(ctx, surface, frozenset(surface.body), q, a, b, 0.0, 0.0, offsets)
        assert (ctx.stats.ik_calls > calls) == searched
        assert searched or solved is None


def test_the_wiping_joints_are_all_but_the_base_and_the_slow_ones():
    robot = load_robot_model(load_robot_file("tiago"))
    wiping = wiping_joints(robot)
    names = [n for n, w in zip(robot.joint_names, wiping, strict=True) if w]
    assert names == [f"arm_{k}_joint" for k in range(1, 8)]
    assert np.array_equal(wiping, movable_joints(robot) & ~slow_joints(robot))


def test_the_set_up_measures_the_reach_once_and_the_plans_use_it(tmp_path, root):
    """A property of the robot, as the pair filter is: measured when the task's models
    are loaded, reported as ``reach_map``, and kept for the plans after."""
    from wipecli.planning.setup import prepare
    from wipecli.task import load_task

    text = (root / "tasks" / "chopping_board.yaml").read_text()
    (tmp_path / "board.yaml").write_text(text.replace("../meshes/", f"{root}/meshes/"))
    task = load_task(tmp_path / "board.yaml")  # a file of its own: nothing cached yet
    checking = prepare(task, whole_body=True)  # wipe check, validate, simulate
    assert checking.reach is None and checking.timings_s["reach_map"] == 0.0
    first = prepare(task, whole_body=True, with_reach=True)
    assert first.reach is not None and first.timings_s["reach_map"] > 0.0
    assert np.array_equal(first.reach.movable, wiping_joints(first.robot))
    again = prepare(task, whole_body=True, with_reach=True)
    assert again.reach is first.reach and again.timings_s["reach_map"] == 0.0
    assert prepare(task, whole_body=False).reach is None


def test_a_context_measures_its_own_reach_when_given_one_for_other_joints(board):
    from wipecli.motion.context import MotionContext

    held, _, _ = board
    robot, rng = held.robot, np.random.default_rng(0)
    wiping = wiping_joints(robot)
    reach = measure_reach(robot, wiping)
    assert MotionContext(robot, held.collision, wiping, rng, reach=reach).reach is reach
    other = MotionContext(robot, held.collision, movable_joints(robot), rng, reach=reach)
    assert other.reach is None  # for the arm alone, not with the torso
    far = np.array([50.0, 0.0, 0.0])
    assert not other.out_of_reach(robot.home(), far)  # a prismatic first joint bounds nothing
    assert np.array_equal(other.reach.movable, movable_joints(robot))
    assert MotionContext(robot, held.collision, wiping, rng, reach=reach).out_of_reach(
        robot.home(), far
    )
