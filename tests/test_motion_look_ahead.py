"""Look-ahead: which IK solution a branch touches down in."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from wipecli.motion import look_ahead
from wipecli.motion.joint_path import JointPathBuilder
from wipecli.motion.look_ahead import (
    BranchesAhead,
    Outlook,
    family_misses,
    outlook,
    touch_down_solution,
)
from wipecli.motion.path_following import tcp_target
from wipecli.motion.yaw_reference import limit_margin
from wipecli.sdg.graph import Branch, make_sdg

YAW = 3.93
TAU = 2.0 * np.pi
BRANCH = np.array([[0.15, 0.10], [0.21, 0.10], [0.27, 0.12]])


def test_a_branch_the_arm_holds_has_no_failures_and_a_margin(board):
    ctx, surface, _ = board
    q = ctx.ik_free(tcp_target(surface, BRANCH[0], YAW), ctx.robot.home(), frozenset(surface.body))
    seen = outlook(ctx, surface, frozenset(surface.body), q, BRANCH, [YAW, YAW], YAW)
    assert seen.failures == 0 and 0.0 < seen.margin <= 0.5
    # the margin is the smallest along the way, not the start's
    across = np.array([BRANCH[0], [0.35, 0.25]])
    far = outlook(ctx, surface, frozenset(surface.body), q, across, [YAW], YAW)
    assert far.failures == 0 and far.margin < limit_margin(ctx, q)
    # yaws a whole turn apart are the same footprint: no turn in place is simulated
    wrapped = outlook(ctx, surface, frozenset(surface.body), q, BRANCH, [YAW + TAU] * 2, YAW)
    assert wrapped == seen


def test_poses_out_of_reach_count_as_failures(board):
    ctx, surface, _ = board
    q = ctx.ik_free(tcp_target(surface, BRANCH[0], YAW), ctx.robot.home(), frozenset(surface.body))
    far = np.array([BRANCH[0], [BRANCH[0][0], 1.5]])  # 1.4 m across the table: out of reach
    seen = outlook(ctx, surface, frozenset(surface.body), q, far, [YAW], YAW)
    assert seen.failures > 50


@pytest.fixture
def scripted(monkeypatch):
    """Candidates 0 (the warm start), 1, 2 with the outlooks the test scripts."""
    script: dict[int, Outlook] = {}
    colliding: set[int] = set()
    ctx = SimpleNamespace(
        ik=lambda target, q: SimpleNamespace(success=True, q=np.zeros(1)),
        free=lambda q, allowed=frozenset(): int(q[0]) not in colliding,
        robot=SimpleNamespace(velocity=np.ones(1), acceleration=np.full(1, 2.0)),
        movable=None, rng=None, stats=SimpleNamespace(ik_calls=0),
    )  # fmt: skip
    others = [SimpleNamespace(q=np.full(1, k)) for k in (1, 2)]
    monkeypatch.setattr(look_ahead, "ik_solutions", lambda *a, **k: others)
    monkeypatch.setattr(look_ahead, "tcp_target", lambda *a, **k: np.eye(4))
    monkeypatch.setattr(look_ahead, "outlook", lambda c, s, al, q, *rest: script[int(q[0])])

    def choose(
        tour: bool,
        branches: int = 0,
        ahead: BranchesAhead | None = None,
        left: int = 0,
        change_s: dict[int, float | None] | None = None,
    ) -> int | None:
        measured = None if change_s is None else (lambda q: change_s[int(q[0])])
        q = touch_down_solution(
            ctx, None, frozenset(), np.zeros(1), BRANCH, [0.0, 0.0], 0.0, tour, branches, ahead,
            left, measured,
        )  # fmt: skip
        return None if q is None else int(q[0])

    return script, choose, colliding


def test_a_pushing_branch_keeps_the_warm_start_unless_it_fails_or_nears_a_limit(
    scripted, monkeypatch
):
    script, choose, _ = scripted
    script.update({0: Outlook(0, 0.05), 1: Outlook(0, 0.30), 2: Outlook(0, 0.20)})
    assert choose(tour=False) is None  # no failure, 2 % kept: the nearest solution
    script[0] = Outlook(0, 0.01)
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 3.0)  # both no dearer than allowed
    assert choose(tour=False) == 1  # near a limit: the first that keeps 2 % (not the most)
    script[0] = Outlook(4, 0.30)
    assert choose(tour=False) == 1  # fewer failures; the first of equals
    script.update({1: Outlook(5, 0.3), 2: Outlook(4, 0.4)})
    assert choose(tour=False) is None  # nothing fails less than the warm start


def test_a_later_branch_changes_family_for_margin_alone_only_where_it_costs_little(
    scripted, monkeypatch
):
    """Where the warm start fails nowhere but nears a limit, another solution is taken only
    if the move there and the lifts of the branches left are predicted to cost at most
    SWITCH_GAIN_S more than staying; where the warm start fails, whatever it costs."""
    script, choose, _ = scripted
    script.update({0: Outlook(0, 0.01), 1: Outlook(0, 0.30), 2: Outlook(0, 0.20)})
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 1.0)
    # candidate k is k rad away: 1.5 s and 2.5 s from rest to rest, the warm start 0 s
    assert choose(tour=False) is None  # both dearer than 0 + 1 s
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 2.0)
    assert choose(tour=False) == 1  # 1.5 s: taken; 2 (2.5 s) would not be
    script[1] = Outlook(1, 0.30)
    assert choose(tour=False) is None  # 1 fails, and 2 costs too much
    # with branches left, their lifts count: 0 lifts in 0.6 s, 1 in 0.2 s, 2 in 0.3 s
    monkeypatch.setattr(look_ahead, "lift_s", lambda ctx, q: {0: 0.6, 1: 0.2, 2: 0.3}[int(q[0])])
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 1.0)
    assert choose(tour=False, left=4) == 2  # 2.5 + 2.4 s against 4.8 + 1 s
    script[0] = Outlook(3, 0.30)
    assert choose(tour=False) == 2  # the warm start fails: no limit on the cost
    assert choose(tour=True) == 2  # nor for a tour


def test_a_change_of_family_for_margin_alone_must_also_be_measured_to_cost_little(
    scripted, monkeypatch
):
    """Predicted to cost little, a solution taken for margin alone is still refused where
    the move onto it, as the caller would plan it, takes more than SWITCH_GAIN_S longer
    than the move onto the warm start's; where either cannot be planned, or the warm
    start fails, or at an action's first branch, nothing is measured."""
    script, choose, _ = scripted
    script.update({0: Outlook(0, 0.01), 1: Outlook(0, 0.30), 2: Outlook(0, 0.20)})
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 2.0)  # 1 (1.5 s from rest) predicted in
    assert choose(tour=False, change_s={0: 1.0, 1: 3.5}) is None  # measured 2.5 s dearer
    assert choose(tour=False, change_s={0: 1.0, 1: 2.9}) == 1  # 1.9 s dearer: taken
    assert choose(tour=False, change_s={0: None, 1: 9.0}) == 1  # no move onto the warm start
    assert choose(tour=False, change_s={0: 1.0, 1: None}) == 1  # left to the caller to fail
    script[0] = Outlook(1, 0.30)  # the warm start fails: taken, whatever it costs
    assert choose(tour=False, change_s={}) == 1
    script[0] = Outlook(0, 0.01)
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 3.0)
    monkeypatch.setattr(look_ahead, "lift_s", lambda ctx, q: 0.1)
    assert choose(tour=False, branches=1, change_s={}) == 1  # the first branch: by its cost


def test_a_tour_takes_the_fewest_failures_then_the_largest_margin(scripted):
    script, choose, colliding = scripted
    script.update({0: Outlook(0, 0.01), 1: Outlook(0, 0.30), 2: Outlook(0, 0.20)})
    assert choose(tour=True) == 1
    colliding.add(1)
    assert choose(tour=True) == 2  # a colliding solution is never touched down in
    colliding.clear()
    script.update({1: Outlook(1, 0.45)})
    assert choose(tour=True) == 2
    script.update({0: Outlook(0, 0.25)})
    assert choose(tour=True) is None  # the warm start is best


def test_an_actions_first_branch_weighs_the_move_there_and_every_branchs_lifts(
    scripted, monkeypatch
):
    script, choose, _ = scripted
    script.update({k: Outlook(0, 0.05) for k in (0, 1, 2)})
    lifts = {0: 0.6, 1: 0.2, 2: 0.3}  # seconds a retract takes from each candidate
    monkeypatch.setattr(look_ahead, "lift_s", lambda ctx, q: lifts[int(q[0])])
    # candidate k is k rad from the start: 1.5 s and 2.5 s at 1 rad/s and 2 rad/s²; the
    # others must save SWITCH_GAIN_S against the warm start
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 1.0)
    assert choose(tour=False) is None  # not the first branch: no failure, 2 % kept
    assert choose(tour=False, branches=1) is None  # 1.2 s, against 1.9 s and 3.1 s
    assert choose(tour=False, branches=3) is None  # 3.6 s, against 2.7 s: saves too little
    assert choose(tour=False, branches=4) == 1  # 4.8 s, against 3.1 s and 4.9 s
    script[1] = Outlook(1, 0.05)
    assert choose(tour=False, branches=10) == 2  # failures come first: 12 s against 8.5 s
    script[2] = Outlook(0, 0.01)
    assert choose(tour=False, branches=10) is None  # then the margin


def test_an_actions_first_branch_weighs_more_solutions_cheapest_first(scripted, monkeypatch):
    """The first branch asks for FIRST_SOLUTIONS distinct solutions, the others for
    SOLUTIONS; the first follows the branch ahead from the cheapest first and stops where
    even an outlook without failures could not make one beat the best: the choice of
    following every candidate, with fewer outlooks."""
    script, choose, _ = scripted
    asked: list[int] = []
    followed: list[int] = []
    others = [SimpleNamespace(q=np.full(1, k)) for k in (1, 2, 3, 4, 5)]

    def solutions(*args, count, **kwargs):
        asked.append(count)
        return others

    monkeypatch.setattr(look_ahead, "ik_solutions", solutions)
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 1.0)
    # all at the start configuration (no move there): the lifts alone rank them
    monkeypatch.setattr(look_ahead, "rest_to_rest_s", lambda *a: 0.0)
    lifts = {0: 0.9, 1: 0.5, 2: 0.2, 3: 0.3, 4: 0.7, 5: 0.25}
    monkeypatch.setattr(look_ahead, "lift_s", lambda ctx, q: lifts[int(q[0])])
    script.update({0: Outlook(0, 0.01), 1: Outlook(0, 0.3), 2: Outlook(2, 0.3)})
    script.update({3: Outlook(0, 0.05), 4: Outlook(0, 0.3), 5: Outlook(0, 0.01)})

    def follow(c, s, al, q, *rest):
        followed.append(int(q[0]))
        return script[int(q[0])]

    monkeypatch.setattr(look_ahead, "outlook", follow)
    # 10 branches: a candidate costs 20 lifts (+1 s to switch); 2 fails, 5 nears a limit
    assert choose(tour=False, branches=10) == 3
    assert asked == [look_ahead.FIRST_SOLUTIONS]
    # the warm start, then 2 (0.2 s), 5 (0.25 s), 3 (0.3 s); 1 and 4 cost more than 3
    assert followed == [0, 2, 5, 3]
    asked.clear()
    script[0] = Outlook(1, 0.3)
    assert choose(tour=False) == 1  # not the first branch: the first that fails less
    assert asked == [look_ahead.SOLUTIONS]


def test_a_family_that_misses_the_branches_ahead_loses_to_a_dearer_one_that_reaches_them(
    scripted, monkeypatch
):
    """Given the branches ahead, a candidate's family misses count after its failures and
    margin and before its cost; they are counted for the warm start and for a candidate
    only when it would win without them."""
    script, choose, _ = scripted
    script.update({k: Outlook(0, 0.05) for k in (0, 1, 2)})
    monkeypatch.setattr(look_ahead, "SWITCH_GAIN_S", 1.0)
    monkeypatch.setattr(look_ahead, "lift_s", lambda ctx, q: {0: 0.6, 1: 0.2, 2: 0.3}[int(q[0])])
    misses = {0: 0, 1: 0, 2: 0}
    counted: list[int] = []

    def missing(ctx, surface, allowed, q, yaw, ahead):  # noqa: ANN001, ANN202
        counted.append(int(q[0]))
        return misses[int(q[0])]

    monkeypatch.setattr(look_ahead, "family_misses", missing)
    ahead = BranchesAhead([BRANCH] * 4, 0.10, 0.0)
    assert choose(tour=False, branches=4, ahead=ahead) == 1  # as without: 3.1 s against 4.8 s
    assert counted == [0, 1]  # 2 (4.9 s) cannot beat 1 by its cost: not counted
    misses.update({0: 1, 1: 2})
    counted.clear()
    assert choose(tour=False, branches=4, ahead=ahead) == 2  # the dearest, but it misses none
    assert counted == [0, 1, 2]
    misses.update({0: 0, 2: 1})
    assert choose(tour=False, branches=4, ahead=ahead) is None  # the warm start misses none
    misses[0] = 3
    assert choose(tour=False, branches=4, ahead=ahead) == 2  # the fewest misses
    script[2] = Outlook(1, 0.05)
    assert choose(tour=False, branches=4, ahead=ahead) == 1  # failures come first
    assert choose(tour=False, branches=4) == 1  # without the branches ahead: by cost alone


def test_an_actions_first_branch_weighs_the_candidates_where_the_warm_start_has_none(
    scripted, monkeypatch
):
    """A warm start without a collision-free solution leaves a branch to the caller's
    search, but at a pushing action's first branch the candidates are weighed as ever."""
    script, choose, colliding = scripted
    script.update({k: Outlook(0, 0.05) for k in (1, 2)})
    monkeypatch.setattr(look_ahead, "lift_s", lambda ctx, q: {1: 0.2, 2: 0.3}[int(q[0])])
    colliding.add(0)  # the warm start's solution collides
    assert choose(tour=False) is None and choose(tour=True) is None
    assert choose(tour=False, branches=4) == 1  # 1.5 + 8 · 0.2 s against 2.5 + 8 · 0.3 s
    script[1] = Outlook(2, 0.05)
    assert choose(tour=False, branches=4) == 2  # failures first
    colliding.update({1, 2})
    assert choose(tour=False, branches=4) is None  # no candidate is free either


def test_family_misses_counts_the_branches_whose_first_node_the_warm_starts_miss(board):
    ctx, surface, _ = board
    allowed = frozenset(surface.body)
    q = ctx.ik_free(tcp_target(surface, BRANCH[0], YAW), ctx.robot.home(), allowed)
    near = BRANCH + np.array([0.02, 0.06])
    far = np.array([[BRANCH[0][0], 1.5], [BRANCH[0][0] + 0.06, 1.5]])  # 1.4 m across: no reach
    reach = BranchesAhead([BRANCH, near, BRANCH], 0.10, 0.0)
    assert family_misses(ctx, surface, allowed, q, YAW, reach) == 0
    # a branch beyond reach is missed, and the chain goes on to the next from before it
    missing = BranchesAhead([BRANCH, far, near, far], 0.10, 0.0)
    assert family_misses(ctx, surface, allowed, q, YAW, missing) == 2
    # the first branch is the one touched down in: never a miss itself
    assert family_misses(ctx, surface, allowed, q, YAW, BranchesAhead([far], 0.10, 0.0)) == 0


def test_lift_s_is_the_rest_to_rest_time_of_the_lifts_joint_motion(monkeypatch):
    robot = SimpleNamespace(velocity=np.ones(2), acceleration=np.full(2, 2.0))
    ctx = SimpleNamespace(robot=robot, movable=np.ones(2, dtype=bool))
    monkeypatch.setattr(look_ahead, "lift_motion", lambda *a: np.array([0.08, -0.32]))
    assert look_ahead.lift_s(ctx, np.zeros(2)) == pytest.approx(2.0 * np.sqrt(0.32 / 2.0))


@pytest.mark.parametrize("keep_short", [True, False])
def test_the_resolver_touches_down_where_the_look_ahead_says(board, monkeypatch, keep_short):
    from wipecli.motion import resolve

    ctx, surface, offsets = board
    asked, chosen = [], []

    def pick(
        ctx, surface, allowed, start, points, yaws, yaw, tour, branches, ahead, left, change_s
    ):  # noqa: ANN001, ANN202
        asked.append((tour, branches, ahead, left))
        # another IK branch than the warm start's: a cold solution from a far seed
        q = ctx.ik_free(tcp_target(surface, points[0], yaw), start, allowed, exclude=start)
        chosen.append(q)
        return q

    monkeypatch.setattr(resolve, "touch_down_solution", pick)
    builder = JointPathBuilder(ctx.robot.home())
    resolver = resolve.ActionResolver(
        ctx, builder, surface, offsets, (0.10, 0.07), {}, YAW, keep_short=keep_short
    )
    resolver._branch(0, [0, 1, 2], BRANCH)
    path = builder.build()
    contact = next(s for s in path.segments if s.kind == "contact")
    assert asked == [(keep_short, 0, None, 0)]
    assert np.array_equal(path.positions[contact.start], chosen[0])


def test_the_resolver_weighs_lifts_at_an_actions_first_branch_only(board, monkeypatch):
    from wipecli.motion import resolve

    ctx, surface, offsets = board
    asked = []

    def keep(
        ctx, surface, allowed, start, points, yaws, yaw, tour, branches, ahead, left, change_s
    ):  # noqa: ANN001, ANN202
        asked.append(branches)
        lefts.append(left)
        if ahead is not None:  # the first branch's family must reach each branch's first node
            assert len(ahead.points) == branches and ahead.offset == float(offsets[0])
            assert ahead.long_side == 0.10 and np.array_equal(ahead.points[1][0], nodes[2])

    monkeypatch.setattr(resolve, "touch_down_solution", keep)
    branches = (Branch((0, 1)), Branch((2, 3)), Branch((4, 5, 6), goal=6))
    nodes = np.array([[0.10, 0.10], [0.16, 0.10], [0.10, 0.16], [0.16, 0.16],
                      [0.10, 0.22], [0.16, 0.22], [0.22, 0.22]])  # fmt: skip
    sdg = make_sdg("collect", nodes, ("coverage",) * 6 + ("goal",), branches)
    lefts: list[int] = []
    for keep_short, expected, left in ((False, [3, 0, 0], [3, 2, 1]), (True, [0, 0, 0], [0] * 3)):
        asked.clear()
        lefts.clear()
        resolver = resolve.ActionResolver(
            ctx, JointPathBuilder(ctx.robot.home()), surface, offsets, (0.10, 0.07), {}, YAW,
            keep_short=keep_short,
        )  # fmt: skip
        resolver.resolve(sdg)
        assert asked == expected  # an absorbing tour is weighed by its margin alone
        assert lefts == left  # a push's branches left, this one included


def test_the_resolver_measures_a_change_of_branch_by_the_move_it_would_make(board):
    """What the look-ahead measures a change of family by (``_change_s``) is the duration,
    at rest at both ends, of the move that ``_approach`` then makes: from the last contact
    (its retract planned again) onto the next branch's first configuration."""
    from wipecli.motion import resolve
    from wipecli.motion.branch_change import move_seconds

    ctx, surface, offsets = board
    builder = JointPathBuilder(ctx.robot.home())
    resolver = resolve.ActionResolver(
        ctx, builder, surface, offsets, (0.10, 0.07), {}, YAW, keep_short=False
    )
    resolver._branch(0, [0, 1, 2], BRANCH)
    xy, yaw = BRANCH[0] + np.array([0.0, 0.08]), YAW + 1.0  # the tool turns on the way
    q = ctx.ik_free(tcp_target(surface, xy, yaw), builder.last, frozenset(surface.body))
    seconds = resolver._change_s(q, xy, yaw)
    assert resolver._approach(q, xy, yaw) is not None
    path = builder.build()  # down to the point before q: the next contact run starts at q
    last_contact = next(s for s in path.segments if s.kind == "contact").end
    assert [s.kind for s in path.segments if s.start >= last_contact] == [
        "retract", "transit", "approach"
    ]  # fmt: skip
    move = [*path.positions[last_contact:], q]
    assert seconds == move_seconds(move, ctx.robot.velocity, ctx.robot.acceleration)
    assert seconds > 0.5


def test_posture_cost_is_the_move_there_plus_two_lifts_per_branch_left(monkeypatch):
    robot = SimpleNamespace(velocity=np.ones(2), acceleration=np.full(2, 2.0))
    ctx = SimpleNamespace(robot=robot, movable=np.ones(2, dtype=bool))
    monkeypatch.setattr(look_ahead, "lift_s", lambda c, q: 0.25 + float(q[0]))
    start, q = np.zeros(2), np.array([0.5, -2.0])
    move = 0.5 + 1.5 + 0.5  # 2 rad from rest to rest: up to 1 rad/s at 2 rad/s², 1.5 rad at it
    assert look_ahead.posture_cost_s(ctx, start, q, 0) == pytest.approx(move)
    assert look_ahead.posture_cost_s(ctx, start, q, 3) == pytest.approx(move + 6 * 0.75)
