"""Choosing each branch's own or twin yaws over the branches ahead (Viterbi)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from wipecli.motion.path_following import tcp_target
from wipecli.motion.yaw_reference import TWIN_MARGIN, chain
from wipecli.motion.yaw_sequence import rest_to_rest_s, twin_choices, viterbi

POINTS = np.array([[0.14, 0.20], [0.20, 0.20]])
"""One edge in the middle of the board, along its x axis."""


def test_rest_to_rest_is_the_slowest_joints_triangle_or_trapezoid():
    v, a = np.array([1.0, 1.0]), np.array([2.0, 2.0])
    # 0.5 rad: a triangle reaching 1 rad/s at the middle, 1 s
    assert rest_to_rest_s(v, a, np.zeros(2), np.array([0.5, -0.1])) == pytest.approx(1.0)
    # 2 rad: 0.5 s up, 1.5 s at 1 rad/s, 0.5 s down
    assert rest_to_rest_s(v, a, np.zeros(2), np.array([0.1, -2.0])) == pytest.approx(2.5)
    assert rest_to_rest_s(v, a, np.ones(2), np.ones(2)) == 0.0


def test_viterbi_finds_the_cheapest_sequence_when_costs_do_not_depend_on_the_past():
    rng = np.random.default_rng(3)
    for steps, states in [(1, 2), (4, 2), (5, 3)]:
        table = rng.integers(0, 3, size=(steps, states, 2)).astype(float)

        def step(k, s, carried, table=table):  # noqa: ANN001, ANN202
            return tuple(table[k, s]), carried

        got = viterbi(steps, states, None, step)
        best = min(
            itertools.product(range(states), repeat=steps),
            key=lambda seq: (tuple(table[range(steps), seq].sum(axis=0)), seq),
        )
        assert tuple(got) == best


def test_viterbi_passes_on_what_each_state_leaves():
    """A change of state costs 1, starting in state 0. State 1 is free, state 0 costs 5
    at the first step and 0.1 after: the cheapest sequence changes once, at the start
    (1.0). Were nothing passed on, every step would count a change into state 1 and
    the steps after the first would take state 0 ([1, 0, 0, 0])."""
    prices = [5.0, 0.1, 0.1, 0.1]

    def step(k, s, last):  # noqa: ANN001, ANN202
        return (float(s != last) + (prices[k] if s == 0 else 0.0),), s

    assert viterbi(4, 2, 0, step) == [1, 1, 1, 1]
    assert viterbi(0, 2, 0, step) == []


def test_twin_choices_carry_each_state_s_last_configuration_to_the_next_branch(monkeypatch):
    """With IK chains replaced by a one-joint arm whose joint follows the yaw (the first
    configuration at the branch's first yaw, the last at its last, each the whole-turn
    shift nearest the warm start), the choice is the cheapest over all four sequences,
    and the second branch's chains start where the first branch's states end."""
    from types import SimpleNamespace

    from wipecli.motion import yaw_sequence

    starts = []

    def chain(ctx, surface, points, yaws, q):  # noqa: ANN001, ANN202
        starts.append((len(points), float(q[0])))
        first = yaws[0] + 2 * math.pi * round((q[0] - yaws[0]) / (2 * math.pi))
        last = first + (yaws[-1] - yaws[0])
        return 0, 0.5, np.array([first]), np.array([last])

    monkeypatch.setattr(yaw_sequence, "chain", chain)
    ctx = SimpleNamespace(robot=SimpleNamespace(velocity=np.ones(1), acceleration=np.ones(1)))
    # the first branch turns by 2.5 rad along it; the second starts 1.3 rad off its end
    first, second = (np.zeros((3, 2)), [0.2, 2.7]), (np.zeros((2, 2)), [4.0])
    flags = twin_choices(ctx, None, [first, second], np.array([0.0]))
    second_starts = {round(q, 9) for n, q in starts if n == len(second[0])}

    def total(twin_a, twin_b):  # noqa: ANN001, ANN202
        a = [y + math.pi * twin_a for y in first[1]]
        b = second[1][0] + math.pi * twin_b
        end = chain(ctx, None, first[0], a, np.array([0.0]))[3]
        reach_b = chain(ctx, None, second[0], [b], end)[2]
        v, acc = np.ones(1), np.ones(1)
        start = np.array([a[0]])
        return rest_to_rest_s(v, acc, np.zeros(1), start) + rest_to_rest_s(v, acc, end, reach_b)

    best = min(itertools.product([False, True], repeat=2), key=lambda f: total(*f))
    assert tuple(flags) == best
    # the second branch's chains start from each state's end of the first: own ends at
    # 2.7, the twin (3.34 shifted to −2.94 near the start) at −0.44
    assert second_starts == {round(2.7, 9), round(0.2 + math.pi - 2 * math.pi + 2.5, 9)}


def test_twin_choices_take_the_twin_the_arm_is_already_in(board):
    """At 150° both yaws of the edge are sound (no IK failure, margin ≥ TWIN_MARGIN), but
    from an arm holding 150° the one turned by π costs a 3.4 s turn of the wrist."""
    ctx, surface, _ = board
    yaw = math.radians(150.0)
    start = ctx.ik(tcp_target(surface, POINTS[0], yaw), ctx.robot.home())
    assert start.success
    q = np.array(start.q)
    far, near = [yaw + math.pi], [yaw]
    for held in (far, near):
        failures, margin, first, _ = chain(ctx, surface, POINTS, held, q)
        assert failures == 0 and margin >= TWIN_MARGIN and first is not None
    v, a = ctx.robot.velocity, ctx.robot.acceleration
    assert rest_to_rest_s(v, a, q, chain(ctx, surface, POINTS, far, q)[2]) > 3.0
    assert twin_choices(ctx, surface, [(POINTS, far)], q) == [True]
    assert twin_choices(ctx, surface, [(POINTS, near)], q) == [False]
    # a branch without edges has no choice and does not count
    assert twin_choices(ctx, surface, [(POINTS[:1], []), (POINTS, far)], q) == [False, True]


def test_twin_choices_make_none_where_the_warm_start_reaches_one_yaw_only(board):
    """At 180° the warm start from the arm holding it reaches the node, turned by π it
    does not: resolution would find that configuration another way, so nothing is
    predicted from it."""
    ctx, surface, _ = board
    yaw = math.radians(180.0)
    start = ctx.ik(tcp_target(surface, POINTS[0], yaw), ctx.robot.home())
    assert start.success
    q = np.array(start.q)
    assert chain(ctx, surface, POINTS[:1], [yaw + math.pi], q)[2] is None
    assert twin_choices(ctx, surface, [(POINTS, [yaw])], q) is None
    assert twin_choices(ctx, surface, [(POINTS[:1], [])], q) == [False]
