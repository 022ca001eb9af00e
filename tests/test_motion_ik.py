"""Damped-least-squares IK (Sec. 5.1, Eq. 7): reach, limits, frozen joints, restarts, sets.

Every success is re-checked here by forward kinematics (``RobotModel.tcp_pose``) and the
robot's limits, not by the numbers the solver reports. 1000 poses and timings are in
``benchmarks/ik.py``; the unit test runs 200 per robot with the same threshold.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ur10_robot_file
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.motion import (
    IkOptions,
    IkResult,
    ik_solutions,
    max_joint_distance,
    movable_joints,
    pose_error,
    sample_configuration,
    solve_ik,
    solve_ik_local,
)
from wipecli.motion.ik import lift_motion
from wipecli.robot import RobotModel, load_robot_file, load_robot_model

TOL = IkOptions()


@pytest.fixture(scope="module", params=["tiago", "panda"])
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return load_robot_model(load_robot_file(request.param))


@pytest.fixture(scope="module")
def tiago() -> RobotModel:
    return load_robot_model(load_robot_file("tiago"))


def reaches(robot: RobotModel, result: IkResult, target: np.ndarray) -> bool:
    """Whether ``result.q`` puts the TCP on ``target`` within tolerance and the limits."""
    position, orientation = pose_error(robot, result.q, target)
    return (
        position <= TOL.position_tolerance_m
        and orientation <= TOL.orientation_tolerance_rad
        and robot.within_limits(result.q)
    )


def nearby_target(
    robot: RobotModel, rng: np.random.Generator, q: np.ndarray, step_m: float = 0.01
) -> np.ndarray:
    """TCP pose of a configuration near ``q`` whose TCP is about ``step_m`` away."""
    direction = np.where(movable_joints(robot), rng.normal(size=robot.nq), 0.0)
    origin = robot.tcp_pose(q)[:3, 3]
    scale = 0.01
    for _ in range(30):
        q_near = np.clip(q + scale * direction, robot.lower, robot.upper)
        moved = float(np.linalg.norm(robot.tcp_pose(q_near)[:3, 3] - origin))
        if abs(moved - step_m) < 0.05 * step_m or moved == 0.0:
            break
        scale *= step_m / moved
    return robot.tcp_pose(q_near)


def test_random_reachable_poses_are_solved_from_home_at_least_99_percent(
    robot: RobotModel,
) -> None:
    """FK poses of random torso + arm configurations (base at 0) are solved from home."""
    rng = np.random.default_rng(0)
    mask, home = movable_joints(robot), robot.home()
    poses, solved = 200, 0
    for _ in range(poses):
        target = robot.tcp_pose(sample_configuration(robot, rng, mask, home))
        result = solve_ik(robot, target, home, mask, restarts=20, rng=rng)
        assert robot.within_limits(result.q)
        assert result.success == reaches(robot, result, target)
        solved += result.success
    assert solved >= 0.99 * poses


def test_warm_started_1cm_steps_converge_in_few_iterations(robot: RobotModel) -> None:
    """From the previous configuration a 1 cm step takes a handful of iterations."""
    rng = np.random.default_rng(1)
    mask = movable_joints(robot)
    iterations, solved = [], 0
    for _ in range(100):
        q = sample_configuration(robot, rng, mask, robot.home())
        target = nearby_target(robot, rng, q)
        result = solve_ik_local(robot, target, q, mask)
        solved += reaches(robot, result, target)
        iterations.append(result.iterations)
    assert solved >= 99
    assert np.median(iterations) <= 3
    assert np.percentile(iterations, 95) <= 10


def test_frozen_joints_never_move(tiago: RobotModel) -> None:
    """The base joints (and any joint the mask freezes) keep their start values exactly."""
    rng = np.random.default_rng(2)
    mask = movable_joints(tiago)
    mask[tiago.joint_names.index("arm_3_joint")] = False
    start = tiago.home()
    start[:3] = [0.4, -0.3, 0.7]
    for _ in range(20):
        target = tiago.tcp_pose(sample_configuration(tiago, rng, mask, start))
        result = solve_ik(tiago, target, start, mask, restarts=3, rng=rng)
        assert np.array_equal(result.q[~mask], start[~mask])


def test_default_mask_freezes_only_the_planar_base(robot: RobotModel) -> None:
    mask = movable_joints(robot)
    frozen = {name for name, free in zip(robot.joint_names, mask, strict=True) if not free}
    assert frozen == ({"base_x", "base_y", "base_yaw"} if robot.nq == 11 else set())
    assert movable_joints(robot, base=True).all()


def test_base_mode_reaches_a_pose_the_arm_alone_cannot(tiago: RobotModel) -> None:
    """With the base joints movable the IK drives the base to a target 1.6 m away."""
    home = tiago.home()
    target = tiago.tcp_pose(home)
    target[:3, 3] += [1.5, 0.6, 0.0]
    with_base = solve_ik(tiago, target, home, movable_joints(tiago, base=True))
    arm_only = solve_ik(tiago, target, home, movable_joints(tiago))
    assert with_base.success and reaches(tiago, with_base, target)
    assert not arm_only.success
    assert np.linalg.norm(with_base.q[:2]) > 1.0


def test_unreachable_target_fails_cleanly(robot: RobotModel) -> None:
    """A target 3 m away gives success False, honest errors and a q within limits."""
    home = robot.home()
    target = robot.tcp_pose(home)
    target[:3, 3] += [3.0, 0.0, 0.0]
    result = solve_ik(robot, target, home, restarts=3, rng=np.random.default_rng(3))
    assert not result.success
    assert result.position_error_m > 1.0
    assert result.position_error_m == pytest.approx(pose_error(robot, result.q, target)[0])
    assert robot.within_limits(result.q)
    assert not result.q.flags.writeable


def test_ik_solutions_are_distinct_and_all_reach_the_target(robot: RobotModel) -> None:
    rng = np.random.default_rng(4)
    mask, home = movable_joints(robot), robot.home()
    target = robot.tcp_pose(home)
    solutions = tuple(ik_solutions(robot, target, [home], mask, rng=rng, count=6))
    assert len(solutions) >= 3
    for i, a in enumerate(solutions):
        assert reaches(robot, a, target)
        for b in solutions[i + 1 :]:
            assert max_joint_distance(a.q[mask], b.q[mask]) >= 0.1


def test_ik_solutions_are_searched_only_as_far_as_they_are_taken(robot: RobotModel) -> None:
    """The first solution comes before the search for the others: a caller that takes it
    alone leaves the generator where the whole search would not."""
    mask, home = movable_joints(robot), robot.home()
    target = robot.tcp_pose(home)
    whole_rng, first_rng = np.random.default_rng(4), np.random.default_rng(4)
    whole = tuple(ik_solutions(robot, target, [home], mask, rng=whole_rng, count=6))
    first = next(ik_solutions(robot, target, [home], mask, rng=first_rng, count=6))
    assert len(whole) >= 3 and np.array_equal(first.q, whole[0].q)
    assert first_rng.random() != whole_rng.random()


def test_requested_yaw_is_kept_not_traded(tiago: RobotModel) -> None:
    """Turning the target about its TCP z turns the solution's TCP x by the same angle."""
    home = tiago.home()
    base = tiago.tcp_pose(home)
    for yaw in (-1.0, 0.5, 1.2):
        c, s = np.cos(yaw), np.sin(yaw)
        target = base.copy()
        target[:3, :3] = base[:3, :3] @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        result = solve_ik(tiago, target, home, restarts=10, rng=np.random.default_rng(5))
        assert reaches(tiago, result, target)
        x_axis = tiago.tcp_pose(result.q)[:3, 0]
        assert np.degrees(np.arccos(np.clip(x_axis @ target[:3, 0], -1, 1))) < 0.1


def test_restarts_are_reproducible_with_the_same_seed(tiago: RobotModel) -> None:
    target = tiago.tcp_pose(
        sample_configuration(tiago, np.random.default_rng(6), movable_joints(tiago), tiago.home())
    )
    runs = [
        solve_ik(tiago, target, tiago.stowed(), restarts=10, rng=np.random.default_rng(7))
        for _ in range(2)
    ]
    assert np.array_equal(runs[0].q, runs[1].q) and runs[0].iterations == runs[1].iterations


@settings(max_examples=25, deadline=None)
@given(
    start=st.lists(st.floats(-4.0, 4.0), min_size=8, max_size=8),
    offset=st.lists(st.floats(-0.4, 0.4), min_size=3, max_size=3),
)
def test_returned_q_is_within_limits_from_any_start(
    tiago: RobotModel, start: list[float], offset: list[float]
) -> None:
    """Even from a start outside the limits, the returned configuration is within them."""
    q_init = np.concatenate([[0.0, 0.0, 0.0], start])
    target = tiago.tcp_pose(tiago.home())
    target[:3, 3] += offset
    result = solve_ik_local(tiago, target, q_init)
    assert tiago.within_limits(result.q)
    assert result.success == reaches(tiago, result, target)


def test_bad_arguments_raise_value_error(tiago: RobotModel) -> None:
    home = tiago.home()
    target = tiago.tcp_pose(home)
    with pytest.raises(ValueError, match="rng"):
        solve_ik(tiago, target, home, restarts=2)
    with pytest.raises(ValueError, match="4x4"):
        solve_ik_local(tiago, np.full((4, 4), np.nan), home)
    with pytest.raises(ValueError, match="configuration"):
        solve_ik_local(tiago, target, home[:5])
    with pytest.raises(ValueError, match="movable"):
        solve_ik_local(tiago, target, home, np.ones(3, dtype=bool))


def test_lift_motion_moves_the_tcp_back_along_its_axis_at_a_fixed_orientation(robot):
    import pinocchio as pin

    rng = np.random.default_rng(5)
    movable = movable_joints(robot)
    distance = 1e-3  # first order: exact as the distance shrinks
    tested = 0
    while tested < 20:
        q = sample_configuration(robot, rng, movable, robot.home())
        jacobian = pin.computeFrameJacobian(
            robot.model, robot.data, q, robot.tcp_frame_id, pin.LOCAL_WORLD_ALIGNED
        )[:, movable]
        if np.linalg.svd(jacobian, compute_uv=False).min() < 0.05:
            continue  # near a singularity the damping trades accuracy for bounded steps
        tested += 1
        dq = lift_motion(robot, q, distance, movable)
        assert np.all(dq[~movable] == 0.0)
        before, after = robot.tcp_pose(q), robot.tcp_pose(q + dq)
        wanted = before[:3, 3] - distance * before[:3, 2]
        assert np.linalg.norm(after[:3, 3] - wanted) < 0.1 * distance
        turn = np.arccos(np.clip((np.trace(before[:3, :3].T @ after[:3, :3]) - 1) / 2, -1, 1))
        assert turn < 0.1 * distance


def test_a_panda_with_its_shoulder_joints_nearly_aligned_lifts_with_more_joint_motion():
    """The same TCP pose in another IK solution lifts with a fraction of the motion."""
    panda = load_robot_model(load_robot_file("panda"))
    aligned = np.array([1.442, 0.299, -0.958, -2.852, 1.138, 2.873, 0.167])  # joints 1, 3 ≈ ∥
    others = ik_solutions(
        panda, panda.tcp_pose(aligned), [aligned], rng=np.random.default_rng(0), count=8,
        min_distance_rad=0.2,
    )  # fmt: skip
    effort = [np.abs(lift_motion(panda, r.q, 0.05)).max() for r in others]
    assert np.abs(lift_motion(panda, aligned, 0.05)).max() > 2.0 * min(effort)


def test_ik_solutions_lie_whole_turns_nearest_their_start(tmp_path) -> None:
    """A UR10's joints span ±2π: a solution from a random seed could land a turn away
    from the start, and the transit to it wound the joint round (a Kinova's joint 1
    travelled 17.3 rad where 4.8 did, 20 s of an 83 s plan)."""
    from wipecli.motion.kinematics import movable_joints, unwound

    home = (
        "{shoulder_pan_joint: 0.0, shoulder_lift_joint: -1.2, elbow_joint: 1.6, "
        "wrist_1_joint: -1.97, wrist_2_joint: -1.57, wrist_3_joint: 0.0}"
    )
    path = ur10_robot_file(tmp_path, home)
    ur10 = load_robot_model(load_robot_file(str(path)), base_pose=[0, 0, 0, 0])
    home, movable = ur10.home(), movable_joints(ur10)
    turns = movable & (ur10.upper - ur10.lower > 2 * np.pi)
    turned = home + np.array([2 * np.pi, 0, 0, 0, 2 * np.pi, -2 * np.pi])
    np.testing.assert_allclose(unwound(ur10, turned, home, movable), home, atol=1e-12)
    target = ur10.tcp_pose(home)
    solutions = tuple(ik_solutions(ur10, target, [home], rng=np.random.default_rng(0), count=6))
    assert len(solutions) >= 3
    for solution in solutions:  # no whole turn of a joint brings it nearer the start
        for shift in (-2 * np.pi, 2 * np.pi):
            other = solution.q + shift
            inside = (other >= ur10.lower) & (other <= ur10.upper) & turns
            assert np.all(np.abs(other - home)[inside] >= np.abs(solution.q - home)[inside])
        np.testing.assert_allclose(ur10.tcp_pose(solution.q), target, atol=1e-3)


def test_a_context_solves_a_warm_start_once_and_its_cold_ik_matches_the_plain_one(
    board, monkeypatch
) -> None:
    """The same target from the same start is solved once per context (the descent is
    deterministic) and counted each time; a cold IK that starts with such a warm start
    gives what ``solve_ik`` gives without the memo."""
    from dataclasses import replace

    import wipecli.motion.ik as ik_module
    from wipecli.motion.path_following import tcp_target

    ctx, surface, _ = board
    ctx = replace(ctx, ik_memo={}, rng=np.random.default_rng(3))
    q = ctx.robot.home()
    target = tcp_target(surface, np.array([0.1, 0.1]), 0.0)
    descents = []
    real = ik_module._descend
    monkeypatch.setattr(ik_module, "_descend", lambda *args: descents.append(1) or real(*args))
    calls = ctx.stats.ik_calls
    first, again = ctx.ik(target, q), ctx.ik(np.array(target), np.array(q))
    assert again is first and len(descents) == 1 and ctx.stats.ik_calls == calls + 2
    assert ctx.ik(target, q + 1e-3 * ctx.movable).q is not first.q and len(descents) == 2
    far = tcp_target(surface, np.array([0.9, 0.9]), 1.0)  # beyond the arm: restarts run
    cold = ctx.ik_cold(far, q, restarts=2, rng=np.random.default_rng(5))
    plain = ik_module.solve_ik(
        ctx.robot, far, q, ctx.movable, restarts=2, rng=np.random.default_rng(5)
    )
    assert not ctx.ik(far, q).success  # so the restarts did run
    assert np.array_equal(cold.q, plain.q) and cold.iterations == plain.iterations
