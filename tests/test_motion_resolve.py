"""Resolving an action's branches: touch-down, sweep, lift-off, and the moves between."""

from __future__ import annotations

import math

import numpy as np

from wipecli.motion.joint_path import FREE_STEP, JointPathBuilder
from wipecli.motion.resolve import ActionResolver
from wipecli.sdg.graph import Branch, make_sdg


def _resolve(board, action: str, points: np.ndarray, branches: list[tuple[int, ...]]):  # noqa: ANN001, ANN202
    ctx, surface, offsets = board
    builder = JointPathBuilder(ctx.robot.home())
    resolver = ActionResolver(
        ctx, builder, surface, offsets, (0.10, 0.07), {"action": action}, math.radians(225.0),
        keep_short=action == "absorb",
    )  # fmt: skip
    sdg = make_sdg(action, points, ("coverage",) * len(points), [Branch(b) for b in branches])
    return resolver.resolve(sdg), builder.build()


def test_a_single_node_branch_touches_down_and_lifts_off(board):
    motion, path = _resolve(board, "absorb", np.array([[0.20, 0.14]]), [(0,)])
    assert motion.reached == {0} and not motion.abandoned
    assert [s.kind for s in path.segments] == ["transit", "approach", "contact", "retract"]


def test_branches_are_joined_by_retract_transit_approach_in_short_steps(board):
    points = np.array([[0.15, 0.12], [0.15, 0.06], [0.30, 0.12], [0.30, 0.06]])
    motion, path = _resolve(board, "collect", points, [(0, 1), (2, 3)])
    assert motion.reached == {0, 1, 2, 3}
    kinds = [s.kind for s in path.segments]
    assert kinds == ["transit", "approach", "contact", "retract"] * 2
    for segment in path.segments:
        if segment.kind != "contact":
            steps = np.abs(np.diff(path.positions[segment.start : segment.end + 1], axis=0))
            assert steps.max() <= FREE_STEP + 1e-9


def _first_contact_yaw(board, path) -> float:  # noqa: ANN001
    ctx, surface, _ = board
    contact = next(s for s in path.segments if s.kind == "contact")
    x_axis = surface.transform[:3, :3].T @ ctx.robot.tcp_pose(path.positions[contact.start])[:3, 0]
    return math.atan2(x_axis[1], x_axis[0])


def test_each_branch_is_held_as_the_twin_choice_says_and_branch_by_branch_without_one(
    board, monkeypatch
):
    from wipecli.motion import resolve

    points = np.array([[0.15, 0.12], [0.15, 0.06]])
    calls = []

    def choose(flags):  # noqa: ANN001, ANN202
        def twin_choices(ctx, surface, branches, q):  # noqa: ANN001, ANN202
            calls.append(len(branches))
            return flags

        return twin_choices

    yaws = {}
    for flags in ([False], [True]):
        monkeypatch.setattr(resolve, "twin_choices", choose(flags))
        _, path = _resolve(board, "collect", points, [(0, 1)])
        yaws[flags[0]] = _first_contact_yaw(board, path)
    # the same footprint, turned by π
    assert abs(math.cos(yaws[True] - yaws[False]) + 1.0) < 1e-3
    # no choice: the branch-by-branch rule decides
    kept = []
    monkeypatch.setattr(resolve, "twin_choices", choose(None))
    monkeypatch.setattr(
        resolve, "branch_twin", lambda ctx, surface, points, yaws, q: kept.append(yaws) or yaws
    )
    _resolve(board, "collect", points, [(0, 1)])
    assert len(kept) == 1 and calls == [1, 1, 1]
