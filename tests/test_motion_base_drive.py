"""The drive to a base pose: differential-drive moves that keep the tool out of contact."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.motion.base_drive import (
    WAYS_TRIED,
    base_moves,
    plan_drive,
    route_alternatives,
    route_moves,
)
from wipecli.motion.joint_path import straight_fill
from wipecli.timing import sideways_speed


def test_every_stored_point_of_a_drive_passes_the_clearance(board):
    ctx, _, _ = board
    start = ctx.robot.home()
    goal = (float(start[0]) - 0.3, float(start[1]) + 0.2, float(start[2]) + 0.5)
    drive = plan_drive(ctx, start, goal)
    assert drive and drive[-1][0] == "base"
    points = [start]
    for _, configurations in drive:
        for q in configurations:
            points += [*straight_fill(points[-1], q), q]
    reached = points[-1][:3]
    assert np.allclose(reached, goal)
    # a clearance that only points strictly inside one of the drive's moves fail (a band
    # of base x around that move's middle): no drive, so the fill points are checked
    ends = [start] + [q for _, configurations in drive for q in configurations]
    a, b = max(
        zip(ends[:-1], ends[1:], strict=True), key=lambda ab: abs(float(ab[1][0] - ab[0][0]))
    )
    middle, half = 0.5 * float(a[0] + b[0]), 0.1 * abs(float(b[0] - a[0]))
    band = lambda q: abs(float(q[0]) - middle) > half  # noqa: E731
    assert all(band(q) for q in ends) and not all(band(q) for q in points)
    assert plan_drive(ctx, start, goal, clear=band) is None
    again = plan_drive(ctx, start, goal, clear=lambda q: True)
    assert [k for k, _ in again] == [k for k, _ in drive]
    for (_, a), (_, b) in zip(again, drive, strict=True):
        assert np.array_equal(np.array(a), np.array(b))


# --- base_moves: the differential-drive waypoints ------------------------------------------

NAMES = ("base_x", "base_y", "base_yaw")


def drive_of(start, goal) -> np.ndarray:
    """(P, 3) poses: ``start`` then the waypoints of ``base_moves``."""
    return np.array([start, *base_moves(start, goal)], dtype=float)


def assert_differential_drive(start, goal) -> np.ndarray:
    """Turn in place, drive straight, turn in place: never sideways, yaw continuous."""
    poses = drive_of(start, goal)
    step = np.diff(poses, axis=0)
    # base_moves skips turns below 1e-9 rad, so a drive may carry such a turn
    moved = np.hypot(step[:, 0], step[:, 1]) > 0.0
    turned = np.abs(step[:, 2]) > 1e-9
    assert not np.any(moved & turned), "a move both drives and turns"
    assert moved.sum() <= 1, "more than one straight drive"
    assert np.all(np.abs(step[:, 2]) <= math.pi + 1e-12), "a turn of more than π: yaw wrapped"
    times = np.arange(len(poses), dtype=float)
    np.testing.assert_allclose(sideways_speed(poses, times, NAMES), 0.0, atol=1e-8)
    # a goal within 1 µm of the start counts as reached (base_moves drives no shorter)
    np.testing.assert_allclose(poses[-1, :2], goal[:2], rtol=0.0, atol=1e-6)
    assert math.remainder(poses[-1, 2] - goal[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    return poses


def assert_moves(start, goal, expected) -> None:
    moves = base_moves(start, goal)
    assert len(moves) == len(expected)
    np.testing.assert_allclose(np.array(moves).reshape(-1, 3), np.array(expected).reshape(-1, 3))


def drives_forward(poses: np.ndarray) -> bool:
    """Whether the one straight drive of ``poses`` goes where the base faces."""
    (k,) = np.flatnonzero(np.hypot(*np.diff(poses[:, :2], axis=0).T) > 0.0)
    facing = np.array([math.cos(poses[k, 2]), math.sin(poses[k, 2])])
    return float(np.dot(poses[k + 1, :2] - poses[k, :2], facing)) > 0.0


def total_turn(poses: np.ndarray) -> float:
    return float(np.abs(np.diff(poses[:, 2])).sum())


def test_base_moves_turn_drive_straight_and_turn():
    start, goal = (0.0, 0.0, 0.0), (1.0, 1.0, math.pi / 2)
    expected = [(0.0, 0.0, math.pi / 4), (1.0, 1.0, math.pi / 4), (1.0, 1.0, math.pi / 2)]
    assert_moves(start, goal, expected)
    assert drives_forward(assert_differential_drive(start, goal))


def test_base_moves_drive_straight_when_already_facing_the_goal():
    assert_moves((0.2, 0.1, 0.0), (1.2, 0.1, 0.0), [(1.2, 0.1, 0.0)])
    assert drives_forward(assert_differential_drive((0.2, 0.1, 0.0), (1.2, 0.1, 0.0)))


def test_base_moves_turn_in_place_the_short_way_or_not_at_all():
    assert base_moves((0.3, 0.4, 0.5), (0.3, 0.4, 0.5)) == []
    assert_moves((0.3, 0.4, 0.5), (0.3, 0.4, -1.0), [(0.3, 0.4, -1.0)])
    # 3.0 → −3.0 rad turns 0.28 rad through π (yaw 3.28), not 6 rad back through 0
    assert_moves((0.3, 0.4, 3.0), (0.3, 0.4, -3.0), [(0.3, 0.4, 2 * math.pi - 3.0)])
    assert_differential_drive((0.3, 0.4, 3.0), (0.3, 0.4, -3.0))


def test_base_moves_reverse_when_that_turns_less():
    # straight behind: backing up needs no turn at all (forward would turn π twice)
    assert_moves((0.0, 0.0, 0.0), (-1.0, 0.0, 0.0), [(-1.0, 0.0, 0.0)])
    assert not drives_forward(assert_differential_drive((0.0, 0.0, 0.0), (-1.0, 0.0, 0.0)))
    # behind and to the right: turn π/4, back up, turn back
    start, goal = (0.0, 0.0, 0.0), (-1.0, -1.0, 0.0)
    assert_moves(
        start, goal, [(0.0, 0.0, math.pi / 4), (-1.0, -1.0, math.pi / 4), (-1.0, -1.0, 0.0)]
    )
    assert not drives_forward(assert_differential_drive(start, goal))
    # the same spot, to be faced the other way: forward turns 3π/4, reverse π/4 + π
    goal = (-1.0, -1.0, -3 * math.pi / 4)
    assert_moves(start, goal, [(0.0, 0.0, -3 * math.pi / 4), (-1.0, -1.0, -3 * math.pi / 4)])
    assert drives_forward(assert_differential_drive(start, goal))


def test_base_moves_keep_the_yaw_unwrapped():
    """After whole turns the yaw goes on from where it is, never jumping by 2π."""
    start = (0.0, 0.0, 4 * math.pi + 3.0)
    poses = assert_differential_drive(start, (-1.0, 0.2, -3.0))
    assert np.all(np.abs(poses[:, 2] - start[2]) <= math.pi + 1e-12)
    assert poses[-1, 2] == pytest.approx(4 * math.pi + 2 * math.pi - 3.0)


@settings(max_examples=200, deadline=None)
@given(
    st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-10, 10)),
    st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-math.pi, math.pi)),
)
def test_base_moves_never_slide_sideways_and_take_the_smaller_turn(start, goal):
    poses = assert_differential_drive(start, goal)
    distance = math.hypot(goal[0] - start[0], goal[1] - start[1])
    if distance < 1e-6:
        expected = abs(math.remainder(goal[2] - start[2], 2 * math.pi))
    else:
        # forward or in reverse, whichever turns less in all
        heading = math.atan2(goal[1] - start[1], goal[0] - start[0])
        expected = min(
            abs(math.remainder(h - start[2], 2 * math.pi))
            + abs(math.remainder(goal[2] - h, 2 * math.pi))
            for h in (heading, heading + math.pi)
        )
        drives_forward(poses)  # exactly one straight drive
    assert total_turn(poses) == pytest.approx(expected, abs=1e-9)


def test_the_arm_is_stowed_for_a_drive_it_blocks_and_the_stow_is_planned_once(board, monkeypatch):
    """A clearance that only a stowed arm passes: every drive stows first, and placement's
    many candidate drives from one start share one planned stow."""
    from wipecli.motion import base_drive

    ctx, _, _ = board
    start = ctx.robot.home()
    stowed = ctx.robot.stowed()
    arm = slice(3, None)

    def only_stowed(q):  # noqa: ANN001, ANN202
        return bool(np.allclose(q[arm], stowed[arm]))

    planned = []

    def stow(ctx_, q_from, q_to, clear=None):  # noqa: ANN001, ANN202
        planned.append(q_to)
        return [np.array(q_to)]

    monkeypatch.setattr(base_drive, "transit", stow)
    stowing: dict = {}
    for goal in ((-0.3, 0.2, 0.5), (0.2, -0.3, -0.4)):
        drive = plan_drive(ctx, start, goal, clear=only_stowed, stowing=stowing)
        assert [kind for kind, _ in drive] == ["transit", "base"]
        assert np.allclose(drive[-1][1][-1][:3], goal)
    assert len(planned) == 1


# --- routes: several legs around the furniture ---------------------------------------------


def assert_legs(start, moves) -> np.ndarray:
    """Each move a turn in place or a straight drive along the heading; yaw continuous."""
    poses = np.array([start, *moves], dtype=float)
    step = np.diff(poses, axis=0)
    moved = np.hypot(step[:, 0], step[:, 1]) > 0.0
    turned = np.abs(step[:, 2]) > 1e-9
    assert not np.any(moved & turned), "a move both drives and turns"
    assert np.all(np.abs(step[:, 2]) <= math.pi + 1e-12), "a turn of more than π"
    times = np.arange(len(poses), dtype=float)
    np.testing.assert_allclose(sideways_speed(poses, times, NAMES), 0.0, atol=1e-8)
    return poses


ROUTE = (
    st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-10, 10)),
    st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=1, max_size=4),
    st.floats(-math.pi, math.pi),
)
"""A start pose, the points of a route and the final yaw."""


def leg_headings(start, points) -> list[float]:  # noqa: ANN001
    """The direction of each leg of a route, legs shorter than 1 µm skipped [rad]."""
    legs, position = [], start[:2]
    for p in points:
        if math.hypot(p[0] - position[0], p[1] - position[1]) >= 1e-6:
            legs.append(math.atan2(p[1] - position[1], p[0] - position[0]))
            position = p
    return legs


@settings(max_examples=100, deadline=None)
@given(*ROUTE)
def test_route_moves_pass_every_point_and_turn_least(start, points, final_yaw):
    moves = route_moves(start, points, final_yaw)
    poses = assert_legs(start, moves)
    visited = [tuple(p[:2]) for p in poses]
    position = start[:2]
    for p in points:
        if math.hypot(p[0] - position[0], p[1] - position[1]) >= 1e-6:
            assert p in visited
            position = p
    np.testing.assert_allclose(poses[-1, :2], position, atol=1e-12)
    # a turn of at most 1e-9 rad is not driven (route_moves skips it), so the yaws and the
    # turning may fall short by that much per turn: a final yaw 1e-9 off ended at 0 once
    slack = 1e-9 * (len(points) + 2)
    assert math.remainder(poses[-1, 2] - final_yaw, 2 * math.pi) == pytest.approx(0.0, abs=slack)
    # no way of driving the legs, each forward or in reverse, turns less
    best = min(every_ways_turning(start, points, final_yaw))
    assert total_turn(poses) == pytest.approx(best, abs=slack)


def every_ways_turning(start, points, final_yaw) -> list[float]:  # noqa: ANN001
    """How much each way of driving the route's legs, each forward or in reverse, turns in
    all [rad], by brute force."""
    legs = leg_headings(start, points)
    totals = []
    for ways in itertools.product((0.0, math.pi), repeat=len(legs)):
        yaw, turned = start[2], 0.0
        for angle, way in zip(legs, ways, strict=True):
            turn = math.remainder(angle + way - yaw, 2 * math.pi)
            turned, yaw = turned + abs(turn), yaw + turn
        totals.append(turned + abs(math.remainder(final_yaw - yaw, 2 * math.pi)))
    return totals


@settings(max_examples=60, deadline=None)
@given(*ROUTE)
def test_route_alternatives_drive_the_same_legs_other_ways_turning_more(start, points, final_yaw):
    ways = route_alternatives(start, points, final_yaw)
    assert ways[0] == route_moves(start, points, final_yaw)
    assert len(ways) == min(WAYS_TRIED, 2 ** len(leg_headings(start, points)))
    stops = None
    turning = []
    for moves in ways:
        poses = assert_legs(start, moves)
        drives = np.hypot(*np.diff(poses[:, :2], axis=0).T) > 0.0
        ends = [tuple(p) for p in poses[1:, :2][drives]]  # the same places, in order
        assert stops is None or np.allclose(ends, stops)
        stops = ends
        assert math.remainder(poses[-1, 2] - final_yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
        turning.append(total_turn(poses))
    # the ways that turn least, in that order
    least = sorted(every_ways_turning(start, points, final_yaw))[: len(ways)]
    np.testing.assert_allclose(turning, least, atol=1e-9)
    assert len({tuple(np.round(np.array(m).ravel(), 9)) for m in ways}) == len(ways)


class _ArmOut:
    """A base whose arm reaches 0.4 m out to its left, and a post the arm can hit."""

    def __init__(self, post, radius):  # noqa: ANN001
        self.post, self.radius = np.asarray(post, dtype=float), radius

    def free(self, q, allowed=frozenset()):  # noqa: ANN001, ANN201
        hand = np.asarray(q[:2]) + 0.4 * np.array([-math.sin(q[2]), math.cos(q[2])])
        return float(np.linalg.norm(hand - self.post)) > self.radius

    def segment_free(self, a, b, allowed=frozenset()):  # noqa: ANN001, ANN201
        return all(self.free(a + (b - a) * t) for t in np.linspace(0.0, 1.0, 401))


def test_a_drive_the_held_arm_blocks_one_way_is_driven_the_other_way():
    """Forward along +x the arm, out to the left, meets a post; in reverse it passes on
    the right of the base, clear of it. The drive takes the reverse way, every move free,
    and the arm is not stowed."""
    ctx = _ArmOut(post=(1.0, 0.4), radius=0.1)
    q = np.array([0.0, 0.0, 0.0, 0.3])
    goal = (2.0, 0.0, 0.0)
    forward = base_moves(tuple(q[:3]), goal)
    assert [m[2] for m in forward] == [0.0]  # the way that turns least: straight ahead
    drive = plan_drive(ctx, q, goal)  # type: ignore[arg-type]
    assert [kind for kind, _ in drive] == ["base"]
    configurations = drive[0][1]
    assert any(abs(abs(c[2]) - math.pi) < 1e-9 for c in configurations)  # in reverse
    np.testing.assert_allclose(configurations[-1][:2], goal[:2])
    previous = q
    for c in configurations:
        assert c[3] == 0.3 and ctx.free(c) and ctx.segment_free(previous, c)
        previous = c


class _TwoRoutes:
    """A route map of two routes that share their first leg: A, start → (2, 2) → goal,
    and B, on through (3.5, 2.5)."""

    waypoints = np.array([[2.0, 2.0], [3.5, 2.5]])  # nodes 2 and 3
    routes = ([0, 2, 1], [0, 2, 3, 1])

    def shortest(self, start, goal, blocked=()):  # noqa: ANN001, ANN201
        for route in self.routes:
            if not any((a, b) in blocked for a, b in zip(route, route[1:], strict=False)):
                return list(route)
        return None

    def points(self, start, goal, route):  # noqa: ANN001, ANN201
        return np.vstack([start, goal, self.waypoints])[list(route)]


class _PostAndPillar(_ArmOut):
    """The arm out to the left meets a post beside the shared leg driven forward; a
    pillar on route A's second leg stops the base whichever way it drives."""

    pillar = np.array([3.0, 1.0])

    def __init__(self):  # noqa: ANN204
        super().__init__(post=np.array([1.0, 1.0]) + 0.4 * np.array([-1.0, 1.0]) / math.sqrt(2),
                         radius=0.1)  # fmt: skip

    def free(self, q, allowed=frozenset()):  # noqa: ANN001, ANN201
        hand = np.asarray(q[:2]) + 0.4 * np.array([-math.sin(q[2]), math.cos(q[2])])
        clear = min(np.linalg.norm(hand - self.pillar), np.linalg.norm(q[:2] - self.pillar))
        return super().free(q) and float(clear) > 0.3


def test_a_route_none_of_whose_ways_is_free_loses_the_furthest_leg_a_way_failed_on():
    """Route A's shared leg fails driven forward and is free in reverse; its second leg
    fails every way. Leaving out the second leg, not the first (where the way that turns
    least failed), finds route B, driving the shared leg in reverse."""
    from wipecli.motion.base_drive import _route

    ctx, routes = _PostAndPillar(), _TwoRoutes()
    start, goal = (0.0, 0.0, 0.0), (4.0, 0.0, 0.0)
    q = np.array([*start, 0.3])
    points = routes.points(np.array(start[:2]), np.array(goal[:2]), routes.routes[0])
    first = route_alternatives(start, points[1:], goal[2])[0]
    assert first[0][2] == pytest.approx(math.pi / 4)  # the shared leg forward, hand at the post
    configurations = _route(ctx, q, start, goal, None, routes)  # type: ignore[arg-type]
    assert configurations is not None
    assert any(np.allclose(c[:2], (3.5, 2.5)) for c in configurations)  # route B
    previous = q
    for c in configurations:
        assert ctx.free(c) and ctx.segment_free(previous, c)
        previous = c
    np.testing.assert_allclose(configurations[-1][:2], goal[:2])


def test_a_drive_the_table_blocks_goes_around_it(board):
    """Across the table's corner no turn-drive-turn is free; a route of legs is, and
    every configuration it stores and passes through is free."""
    from conftest import TASKS

    from wipecli.motion.base_route import RouteMap, floor_footprints
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    ctx, _, _ = board
    start = ctx.robot.home()
    goal = (0.95, 0.95, math.pi)
    assert plan_drive(ctx, start, goal) is None
    scene = build_scene(load_task(TASKS / "chopping_board.yaml"))
    routes = RouteMap(floor_footprints(scene.objects.values()), 0.27, 0.5)
    drive = plan_drive(ctx, start, goal, routes=routes)
    assert drive is not None and drive[-1][0] == "base"
    configurations = drive[-1][1]
    assert np.allclose(configurations[-1][:2], goal[:2])
    assert math.remainder(configurations[-1][2] - goal[2], 2 * math.pi) == pytest.approx(0.0)
    poses = assert_legs(tuple(start[:3]), [tuple(q[:3]) for q in configurations])
    assert np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T) > 0.0) >= 2  # two legs or more
    q_prev = drive[0][1][-1] if drive[0][0] == "transit" else start
    for q in configurations:
        assert ctx.free(q) and ctx.segment_free(q_prev, q)
        q_prev = q


class _HiddenPost:
    """A motion context whose robot collides with a post the route map does not know of."""

    def __init__(self, centre, radius):  # noqa: ANN001
        self.centre, self.radius = np.asarray(centre, dtype=float), radius

    def free(self, q, allowed=frozenset()):  # noqa: ANN001, ANN201
        return float(np.linalg.norm(np.asarray(q[:2]) - self.centre)) > self.radius

    def segment_free(self, a, b, allowed=frozenset()):  # noqa: ANN001, ANN201
        return all(self.free(a + (b - a) * t) for t in np.linspace(0.0, 1.0, 201))


def test_a_route_whose_leg_collides_is_replaced_by_one_without_that_leg():
    """The route map knows a box; the robot also meets a post beside its shorter way round.
    The first route's leg past the post fails the full check and is left out: the drive
    returned goes round the other side, and every move of it is free."""
    from wipecli.motion.base_drive import _route
    from wipecli.motion.base_route import RouteMap, footprint

    box = footprint("box", np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    routes = RouteMap([box], radius=0.3, speed=0.5)
    start, goal = (-1.0, 0.4, 0.0), (2.0, 0.4, 0.0)
    first = routes.points(np.array(start[:2]), np.array(goal[:2]),
                          routes.shortest(np.array(start[:2]), np.array(goal[:2])))  # fmt: skip
    side = np.sign(first[1][1] - 0.5)  # the side of the box the quickest route passes
    ctx = _HiddenPost(centre=(0.5, 0.5 + side * 0.9), radius=0.3)
    q = np.array([*start, 0.0])
    configurations = _route(ctx, q, start, goal, None, routes)  # type: ignore[arg-type]
    assert configurations is not None
    passed = [c[:2] for c in configurations]
    assert all(np.sign(p[1] - 0.5) != side for p in passed if 0.0 <= p[0] <= 1.0)
    previous = q
    for c in configurations:
        assert ctx.free(c) and ctx.segment_free(previous, c)
        previous = c
    np.testing.assert_allclose(configurations[-1][:2], goal[:2])


class _Limits:
    """The joint names and limits _timing_pieces reads from a robot model."""

    joint_names = ("base_x", "base_y", "base_yaw", "arm_1_joint")
    velocity = np.array([0.5, 0.5, 1.0, 1.0])
    acceleration = np.array([1.0, 1.0, 2.0, 2.0])


def _pieces(poses):  # noqa: ANN001, ANN202
    from wipecli.motion.joint_path import JointPath
    from wipecli.planning.wholebody import _timing_pieces
    from wipecli.toolpath.path import Segment

    q = np.column_stack([np.asarray(poses, dtype=float), np.zeros(len(poses))])
    path = JointPath(q, np.full((len(q), 3), np.nan), (Segment("base", 0, len(q) - 1),))
    return _timing_pieces(_Limits(), path)  # type: ignore[arg-type]


def test_each_drive_heading_is_a_piece_with_its_share_of_the_forward_limits():
    # drive along +x, turn, drive along +y, turn: cut where the second drive's turn starts
    poses = [(0, 0, 0), (0.5, 0, 0), (1.0, 0, 0), (1.0, 0, 1.57), (1.0, 0.5, 1.57), (1.0, 0.5, 0)]
    (end_x, v_x, a_x), (end_y, v_y, a_y) = _pieces(poses)
    assert (end_x, end_y) == (2, 5)
    np.testing.assert_allclose(v_x[:2], [0.5, 0.5e-6])
    np.testing.assert_allclose(v_y[:2], [0.5e-6, 0.5])
    np.testing.assert_allclose(a_y[:2], [1e-6, 1.0])
    assert v_x[2:].tolist() == [1.0, 1.0] and a_x[2:].tolist() == [2.0, 2.0]
    # out and back along one line is one heading, and one piece
    (only,) = _pieces([(0, 0, 0.4), (0.3, 0.2, 0.4), (0.0, 0.0, 0.4)])
    assert only[0] == 2
    np.testing.assert_allclose(only[1][:2], 0.5 * np.abs([0.3, 0.2]) / math.hypot(0.3, 0.2))
    # a base that never drives keeps the plain limits
    (still,) = _pieces([(0, 0, 0), (0, 0, 1.0), (0, 0, 2.0)])
    assert still[0] == 2 and still[1].tolist() == _Limits.velocity.tolist()


def test_a_failed_move_is_charged_to_its_leg():
    from wipecli.motion.base_drive import leg_of_move

    start = (0.0, 0.0, 0.0)
    # turn, drive to (1, 1), turn, drive to (2, 1), turn at the goal
    moves = route_moves(start, [(1.0, 1.0), (2.0, 1.0)], math.pi / 2)
    assert [leg_of_move(start, moves, i) for i in range(len(moves))] == [1, 1, 2, 2, 3]
    # a first leg driven without a turn
    moves = route_moves(start, [(1.0, 0.0), (1.0, 1.0)], math.pi / 2)
    assert [leg_of_move(start, moves, i) for i in range(len(moves))] == [1, 2, 2]
