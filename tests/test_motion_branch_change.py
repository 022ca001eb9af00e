"""The move between two branches: the retract and the approach turn the tool as the fastest
move does."""

from __future__ import annotations

import math

import numpy as np
from test_motion_resolve import _contact_yaws, _resolve

from wipecli.motion import branch_change
from wipecli.motion.branch_change import move_seconds
from wipecli.motion.joint_path import JointPathBuilder
from wipecli.timing import time_parameterize

V = np.array([1.0, 1.0, 0.5])
A = np.array([2.0, 2.0, 1.0])


def test_a_move_is_timed_as_the_path_stores_and_stage_8_times_it():
    points = [np.zeros(3), np.array([0.3, -0.1, 0.05]), np.array([0.31, 0.4, 0.05])]
    builder = JointPathBuilder(points[0])
    builder.add("transit", points[1:])
    stored = builder.build().positions
    expected = time_parameterize(stored, V, A).times[-1]
    assert math.isclose(move_seconds(points, V, A), expected, rel_tol=1e-6)


def _duration(board, path) -> float:  # noqa: ANN001
    ctx, _, _ = board
    return float(
        time_parameterize(path.positions, ctx.robot.velocity, ctx.robot.acceleration).times[-1]
    )


POINTS = np.array([[0.12, 0.08], [0.24, 0.08], [0.30, 0.14], [0.30, 0.24]])
"""Two branches whose edges are 90° apart: the second starts in another yaw."""


def test_turning_on_the_way_up_and_down_makes_the_change_faster(board, monkeypatch):
    turned_motion, turned = _resolve(board, "collect", POINTS, [(0, 1), (2, 3)])
    monkeypatch.setattr(branch_change, "RETRACT_TURN_SHARES", (0.0,))
    monkeypatch.setattr(branch_change, "APPROACH_TURN_SHARES", (0.0,))
    plain_motion, plain = _resolve(board, "collect", POINTS, [(0, 1), (2, 3)])
    assert turned_motion.reached == plain_motion.reached == {0, 1, 2, 3}
    # the same contact runs in the same yaws, only the move between them differs
    assert [s.kind for s in turned.segments] == [s.kind for s in plain.segments]
    yaws, plain_yaws = _contact_yaws(board, turned), _contact_yaws(board, plain)
    assert all(
        abs(math.remainder(a - b, 2 * math.pi)) < 1e-3
        for a, b in zip(yaws, plain_yaws, strict=True)
    )
    assert abs(math.remainder(yaws[1] - yaws[0], 2 * math.pi)) > math.radians(45)
    assert _duration(board, turned) < _duration(board, plain) - 0.05


def test_a_turning_retract_and_approach_stay_on_the_normal_and_turn_only_off_the_surface(board):
    ctx, surface, _ = board
    _, path = _resolve(board, "collect", POINTS, [(0, 1), (2, 3)])
    contacts = [s for s in path.segments if s.kind == "contact"]
    moves = [s for s in path.segments if s.kind in ("retract", "approach")][1:3]  # between them
    inverse = surface.transform[:3, :3].T
    for move, node in zip(moves, (contacts[0].end, contacts[1].start), strict=True):
        top = move.end if move.kind == "retract" else move.start
        turn = math.remainder(
            _yaw(ctx, surface, path, top) - _yaw(ctx, surface, path, node), 2 * math.pi
        )
        assert abs(turn) > math.radians(10)  # both take a share of the 90° turn
        at = surface.to_surface(ctx.robot.tcp_pose(path.positions[node])[None, :3, 3])[0]
        for q in path.positions[move.start : move.end + 1]:
            tcp = ctx.robot.tcp_pose(q)
            local = surface.to_surface(tcp[None, :3, 3])[0]
            assert np.linalg.norm(local[:2] - at[:2]) < 0.01  # validation's 1 cm
            x_axis = inverse @ tcp[:3, 0]
            yaw_off = abs(
                math.remainder(
                    math.atan2(x_axis[1], x_axis[0]) - _yaw(ctx, surface, path, node), 2 * math.pi
                )
            )
            if local[2] < 0.0099:
                assert yaw_off < 1e-2  # the first centimetre is a pure lift


def _yaw(ctx, surface, path, i) -> float:  # noqa: ANN001
    x_axis = surface.transform[:3, :3].T @ ctx.robot.tcp_pose(path.positions[i])[:3, 0]
    return math.atan2(x_axis[1], x_axis[0])
