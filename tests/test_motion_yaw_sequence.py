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
    """Cost 1 for each change of state after starting in state 1: the cheapest sequence
    never changes, although state 0 costs less at every step but the last."""
    prices = [0.1, 0.1, 0.1, 5.0]

    def step(k, s, last):  # noqa: ANN001, ANN202
        return (float(s != last), prices[k] if s == 0 else 0.0), s

    assert viterbi(4, 2, 1, step) == [1, 1, 1, 1]
    assert viterbi(0, 2, 1, step) == []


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
