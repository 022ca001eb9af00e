"""The yaw an action starts from: the arm's most comfortable of the footprint's twins."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import board_at

from wipecli.motion import yaw_reference
from wipecli.motion.yaw_reference import (
    CANDIDATES,
    TWIN_MARGIN,
    branch_twin,
    chain_margin,
    limit_margin,
    margin_table,
    reference_yaw,
    sample_nodes,
)

NODES = np.array([[0.06, 0.06], [0.34, 0.06], [0.20, 0.14], [0.06, 0.22], [0.34, 0.22]])


def test_the_limit_margin_is_the_smallest_fraction_of_a_range_left(board):
    ctx, _, _ = board
    robot = ctx.robot
    middle = robot.home().copy()
    bounded = ctx.movable & np.isfinite(robot.lower) & np.isfinite(robot.upper)
    middle[bounded] = 0.5 * (robot.lower[bounded] + robot.upper[bounded])
    assert limit_margin(ctx, middle) == pytest.approx(0.5)
    j = int(np.flatnonzero(bounded)[-1])
    near = middle.copy()
    near[j] = robot.lower[j] + 0.1 * (robot.upper[j] - robot.lower[j])
    assert limit_margin(ctx, near) == pytest.approx(0.1)


def test_sample_nodes_take_the_central_node_and_the_corners():
    grid = np.array([[x, y] for x in np.linspace(0.0, 0.4, 5) for y in np.linspace(0.0, 0.2, 3)])
    picked = sample_nodes(grid)
    assert len(picked) == 5
    assert np.allclose(picked[0], [0.2, 0.1])
    assert {tuple(p) for p in picked[1:]} == {(0.0, 0.0), (0.4, 0.0), (0.0, 0.2), (0.4, 0.2)}
    assert np.array_equal(sample_nodes(grid[:3]), grid[:3])


def test_the_reference_yaw_leaves_the_arm_room_to_turn_either_way(board):
    ctx, surface, _ = board
    yaw = reference_yaw(ctx, surface, NODES, ctx.robot.home(), current=0.0)
    # the default yaw stays within π/2 of the current one: IK reaches that whole window
    window = yaw + np.radians(np.arange(-90.0, 91.0, 15.0))
    table = margin_table(ctx, surface, NODES, ctx.robot.home(), window)
    assert np.all(table >= 0.0)
    # while a yaw here fails at some node, so the choice matters
    assert np.any(margin_table(ctx, surface, NODES, ctx.robot.home(), np.zeros(1)) < 0.0)


SHIFTED_BASE_POSE = [0.3, -0.023, -0.35]
"""TIAGo parked 18 cm further along +x than at its chopping-board pose (``conftest``)."""
NEAR_EDGE = np.array([[0.04, 0.04], [0.12, 0.04], [0.20, 0.04], [0.28, 0.04]])
"""Nodes along the board's −y edge; from there the arm reaches the first ones at fewer yaws."""


def turn(angle):
    """The size of an angle [rad] reduced to [0, π]: how far apart two yaws are."""
    return np.abs(np.remainder(np.asarray(angle) + math.pi, 2.0 * math.pi) - math.pi)


@pytest.fixture(scope="module")
def shifted_board():
    """TIAGo at ``SHIFTED_BASE_POSE``: its own seeded motion context, and the board."""
    ctx, surface, _ = board_at(SHIFTED_BASE_POSE)
    return ctx, surface


def test_the_reference_yaw_is_the_candidate_whose_window_scores_best(shifted_board, monkeypatch):
    """From another base pose the best reference is not 225°. The chosen yaw is the candidate
    whose window θ ± π/2 holds the most (yaw, node) pairs IK reaches, then the largest sum of
    their margins, the one nearest the current yaw on ties (reference_yaw's docstring): scored
    here from the margin table reference_yaw computed (IK restarts are random, so a second
    table could differ in the last margins)."""
    ctx, surface = shifted_board
    tables = []

    def recorded(*args):
        table = margin_table(*args)
        tables.append((np.array(args[-1], dtype=float), table))
        return table

    monkeypatch.setattr(yaw_reference, "margin_table", recorded)
    current = 0.3
    yaw = reference_yaw(ctx, surface, NEAR_EDGE, ctx.robot.home(), current=current)
    assert len(tables) == 1
    yaws, table = tables[0]
    assert table.shape == (CANDIDATES, len(NEAR_EDGE))
    # the candidates: the whole circle in even steps, each within π of the current yaw
    step = 2.0 * math.pi / CANDIDATES
    k = np.round(yaws / step)
    assert np.allclose(yaws, k * step)
    assert sorted(np.mod(k, CANDIDATES).astype(int).tolist()) == list(range(CANDIDATES))
    assert np.all(np.abs(yaws - current) <= math.pi + 1e-9)
    reached = table >= 0.0
    margin = np.where(reached, table, 0.0)
    within = turn(yaws[:, None] - yaws[None, :]) <= math.pi / 2 + 1e-9  # row i: i's window
    scores = [(int(reached[w].sum()), float(margin[w].sum())) for w in within]
    top = max(scores)
    best = [i for i, (n, m) in enumerate(scores) if n == top[0] and m >= top[1] - 1e-9]
    expected = min(best, key=lambda i: abs(yaws[i] - current))
    assert yaw == pytest.approx(yaws[expected])
    # and not 225°: its window misses (yaw, node) pairs the best one reaches
    at_225 = int(np.argmin(turn(yaws - math.radians(225.0))))
    assert scores[at_225][0] < top[0]
    assert turn(yaw - math.radians(225.0)) > step / 2


def test_a_branch_the_arm_cannot_hold_takes_the_twin_yaws_and_a_comfortable_one_keeps_its_own(
    board,
):
    ctx, surface, _ = board
    points = np.array([[0.10, 0.10], [0.16, 0.10], [0.22, 0.10]])
    q = ctx.robot.home()
    blocked = [0.0, 0.0]
    assert chain_margin(ctx, surface, points, blocked, q)[0] > 0
    twins = branch_twin(ctx, surface, points, blocked, q)
    assert twins == pytest.approx([math.pi, math.pi])
    assert chain_margin(ctx, surface, points, twins, q)[0] == 0
    comfortable = [math.radians(225.0)] * 2
    assert chain_margin(ctx, surface, points, comfortable, q)[1] >= TWIN_MARGIN
    assert branch_twin(ctx, surface, points, comfortable, q) == comfortable


def test_ik_free_can_be_asked_for_a_solution_other_than_one_already_tried(board):
    from wipecli.motion.context import DISTINCT_RAD
    from wipecli.motion.kinematics import max_joint_distance
    from wipecli.motion.path_following import tcp_target

    ctx, surface, _ = board
    target = tcp_target(surface, NODES[2], math.radians(225.0))
    warm = ctx.ik_free(target, ctx.robot.home(), frozenset(surface.body))
    assert warm is not None
    other = ctx.ik_free(target, ctx.robot.home(), frozenset(surface.body), exclude=warm)
    assert other is not None
    assert max_joint_distance(other, warm) >= DISTINCT_RAD
