"""The smooth transit between a retract and an approach (a cubic curve in joint space)."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from conftest import board_surface

from wipecli.motion.joint_path import FREE_STEP, straight_fill
from wipecli.motion.path_following import tcp_target
from wipecli.motion.transit import (
    blend_curve,
    clear_of,
    curve_free,
    line_free,
    normal_line,
    retract_heights,
    stays_on_normal,
    transit,
)


@dataclass
class _Robot:
    lower: np.ndarray
    upper: np.ndarray

    def within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all(q >= self.lower) and np.all(q <= self.upper))


@dataclass
class _Context:
    """Just what blend_curve and curve_free ask of a MotionContext: limits and collision checks."""

    robot: _Robot
    blocked: list[tuple[np.ndarray, float]] = field(default_factory=list)  # (centre, radius)

    def free(self, q: np.ndarray, allowed: frozenset[str] = frozenset()) -> bool:
        return all(np.linalg.norm(q - c) > r for c, r in self.blocked)

    def segment_free(self, a: np.ndarray, b: np.ndarray, allowed: frozenset[str] = frozenset()):  # noqa: ANN201
        return all(self.free(a + (b - a) * t) for t in np.linspace(0.0, 1.0, 20))


WIDE = _Robot(np.full(3, -5.0), np.full(3, 5.0))
BEFORE, FROM = np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.1])  # the retract rises in q3
TO, AFTER = np.array([1.0, 0.5, 0.1]), np.array([1.0, 0.5, 0.0])  # the approach descends


def smooth_transit(ctx, before, q_from, q_to, after, clear=None):  # noqa: ANN001, ANN201
    """The blend curve, if it is free: the transit resolution tries first."""
    curve = blend_curve(ctx, before, q_from, q_to, after)
    return curve if curve is not None and curve_free(ctx, q_from, curve, clear) else None


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def test_the_curve_ends_where_asked_leaving_and_arriving_along_the_normal_moves():
    curve = np.array(smooth_transit(_Context(WIDE), BEFORE, FROM, TO, AFTER))
    assert np.array_equal(curve[-1], TO)
    steps = np.diff(np.vstack([FROM, curve]), axis=0)
    assert np.abs(steps).max() <= FREE_STEP + 1e-12
    # tangent to the retract at its start and to the approach at its end
    assert _unit(steps[0]) @ _unit(FROM - BEFORE) > 0.99
    assert _unit(steps[-1]) @ _unit(AFTER - TO) > 0.99
    # it rises above the retract's top before it turns (the corner is rounded upwards)
    assert curve[:, 2].max() > FROM[2]


def test_without_a_retract_before_it_the_curve_starts_from_rest_and_arrives_along_the_approach():
    curve = np.array(smooth_transit(_Context(WIDE), None, FROM, TO, AFTER))
    assert np.array_equal(curve[-1], TO)
    steps = np.linalg.norm(np.diff(np.vstack([FROM, curve]), axis=0), axis=1)
    assert np.abs(np.diff(np.vstack([FROM, curve]), axis=0)).max() <= FREE_STEP + 1e-12
    # no velocity to carry on at the start: the curve creeps away from FROM
    assert steps[0] < 0.25 * steps.mean()
    assert _unit(curve[-1] - curve[-2]) @ _unit(AFTER - TO) > 0.99


def test_no_curve_through_an_obstacle_beyond_the_limits_or_for_no_move():
    middle = 0.5 * (FROM + TO) + np.array([0.0, 0.0, 0.1])
    assert smooth_transit(_Context(WIDE, [(middle, 0.2)]), BEFORE, FROM, TO, AFTER) is None
    low_roof = _Robot(np.full(3, -5.0), np.array([5.0, 5.0, 0.12]))
    assert smooth_transit(_Context(low_roof), BEFORE, FROM, TO, AFTER) is None
    assert smooth_transit(_Context(WIDE), BEFORE, FROM, FROM, BEFORE) is None


def test_no_curve_whose_points_the_geometry_would_count_as_contact():
    """``clear`` stands for "not within 5 mm of a surface plane, facing it": a curve
    dipping into a forbidden band of q3 is refused, whatever its collisions."""
    curve = np.array(smooth_transit(_Context(WIDE), BEFORE, FROM, TO, AFTER))
    assert np.any((curve[:-1, 0] > 0.4) & (curve[:-1, 0] < 0.6))  # the band is mid-curve
    band = lambda q: not 0.4 < q[0] < 0.6  # noqa: E731
    assert band(TO) and smooth_transit(_Context(WIDE), BEFORE, FROM, TO, AFTER, band) is None
    kept = smooth_transit(_Context(WIDE), BEFORE, FROM, TO, AFTER, clear=lambda q: q[2] > -1.0)
    assert np.array_equal(np.array(kept), curve)


def test_transit_points_in_contact_by_the_geometry_are_refused(board):
    ctx, surface, _ = board
    clear = clear_of(ctx, [surface])
    xy = np.array([0.20, 0.14])
    q = ctx.ik_free(tcp_target(surface, xy, 3.93), ctx.robot.home(), frozenset(surface.body))
    up = normal_line(ctx, surface, frozenset(), q, xy, 3.93, retract_heights())
    assert not clear(q) and clear(up[-1])
    # no transit may end in contact (the planner does not check its own goal)
    assert transit(ctx, up[-1], q, clear) is None
    # between two tops above the board the straight move is clear; where the points it
    # would store are refused (a column around its middle), the transit goes round them
    other = ctx.ik_free(tcp_target(surface, np.array([0.30, 0.10]), 3.93, 0.05), up[-1])
    straight = transit(ctx, up[-1], other, clear)
    assert len(straight) == 1 and np.array_equal(straight[0], other)

    def tcp(q: np.ndarray) -> np.ndarray:
        return ctx.robot.tcp_pose(q)[:3, 3]

    middle = 0.5 * (tcp(up[-1]) + tcp(other))
    outside = lambda q: float(np.linalg.norm((tcp(q) - middle)[:2])) > 0.03  # noqa: E731
    assert not all(outside(p) for p in straight_fill(up[-1], other))
    path = transit(ctx, up[-1], other, outside)
    assert path is not None and len(path) > 1 and np.array_equal(path[-1], other)
    starts = [up[-1], *path[:-1]]
    stored = [p for a, b in zip(starts, path, strict=True) for p in straight_fill(a, b)]
    assert all(outside(p) for p in stored + path)


@dataclass
class _StepLimitedIk:
    """IK that only reaches heights within 6 mm of the current one (q = [height])."""

    surface: object

    def ik(self, target: np.ndarray, q: np.ndarray):  # noqa: ANN201
        height = float(self.surface.to_surface(target[:3, 3][None, :])[0, 2])
        return SimpleNamespace(success=abs(height - q[0]) <= 0.006, q=np.array([height]))

    def free(self, q: np.ndarray, allowed: frozenset[str] = frozenset()) -> bool:
        return True

    def segment_free(self, a: np.ndarray, b: np.ndarray, allowed: frozenset[str] = frozenset()):  # noqa: ANN201
        return True


def test_a_normal_line_step_the_ik_cannot_make_is_halved():
    surface = board_surface()
    ctx, xy = _StepLimitedIk(surface), np.array([0.2, 0.1])
    line = normal_line(ctx, surface, frozenset(), np.zeros(1), xy, 0.0, np.array([0.01, 0.02]))
    # through the contact band in short steps, then the 1 cm steps halved
    band = [0.0025, 0.005]
    assert [round(float(q[0]), 4) for q in line] == [*band, 0.01, 0.015, 0.02]
    # two halvings at most: a 3 cm step would need three
    assert normal_line(ctx, surface, frozenset(), np.zeros(1), xy, 0.0, np.array([0.03])) is None


@dataclass
class _CeilingIk(_StepLimitedIk):
    """As :class:`_StepLimitedIk`, with every height above ``ceiling`` in collision; it
    records the heights each check was asked about."""

    ceiling: float = 1.0
    asked: list = field(default_factory=list)

    def free(self, q: np.ndarray, allowed: frozenset[str] = frozenset()) -> bool:
        self.asked.append(("point", round(float(q[0]), 4)))
        return float(q[0]) <= self.ceiling

    def segment_free(self, a: np.ndarray, b: np.ndarray, allowed: frozenset[str] = frozenset()):  # noqa: ANN201
        self.asked.append(("move", round(float(a[0]), 4), round(float(b[0]), 4)))
        return max(float(a[0]), float(b[0])) <= self.ceiling


def test_a_normal_line_built_unchecked_and_checked_by_line_free_gets_the_same_verdict():
    """Branch changes build their turning lines unchecked and check the one a chosen move
    uses: line_free makes the checks normal_line would have made, with the same verdict."""
    surface = board_surface()
    xy, heights = np.array([0.2, 0.1]), np.array([0.01, 0.02])
    for ceiling, free in ((1.0, True), (0.012, False)):
        ctx = _CeilingIk(surface, ceiling=ceiling)
        checked = normal_line(ctx, surface, frozenset(), np.zeros(1), xy, 0.0, heights)
        made = list(ctx.asked)
        ctx.asked.clear()
        line = normal_line(ctx, surface, frozenset(), np.zeros(1), xy, 0.0, heights, checked=False)
        assert not ctx.asked  # built without a single check
        assert [round(float(q[0]), 4) for q in line] == [0.0025, 0.005, 0.01, 0.015, 0.02]
        assert line_free(ctx, frozenset(), np.zeros(1), line) is free
        assert (checked is not None) is free
        if free:
            assert all(np.array_equal(a, b) for a, b in zip(checked, line, strict=True))
            assert ctx.asked == made
        else:
            assert ctx.asked[: len(made)] == made  # up to the first collision, in order


def test_a_lift_to_a_far_ik_branch_does_not_count_as_along_the_normal(board):
    ctx, surface, _ = board
    xy = np.array([0.20, 0.14])
    q = ctx.ik_free(tcp_target(surface, xy, 3.93), ctx.robot.home(), frozenset(surface.body))
    up = normal_line(ctx, surface, frozenset(), q, xy, 3.93, retract_heights())
    assert up is not None and stays_on_normal(ctx, surface, q, up[-1], xy)
    assert not stays_on_normal(ctx, surface, q, ctx.robot.home(), xy)


def test_a_retract_may_turn_the_tool_on_the_way_up(board):
    ctx, surface, _ = board
    xy = np.array([0.20, 0.14])
    q = ctx.ik_free(tcp_target(surface, xy, 3.93), ctx.robot.home(), frozenset(surface.body))
    up = normal_line(ctx, surface, frozenset(), q, xy, 3.93, retract_heights(), turn=0.5)
    assert up is not None
    top = ctx.robot.tcp_pose(up[-1])
    expected = tcp_target(surface, xy, 3.93 + 0.5, float(retract_heights()[-1]))
    assert np.allclose(top[:3, 3], expected[:3, 3], atol=1e-3)
    assert np.allclose(top[:3, :3], expected[:3, :3], atol=1e-2)
    # the first centimetre is a pure lift: the sponge turns only once clear of the board
    first = ctx.robot.tcp_pose(up[0])
    lifted = tcp_target(surface, xy, 3.93, float(retract_heights()[0]))
    assert np.allclose(first[:3, :3], lifted[:3, :3], atol=1e-2)


def test_a_transit_leaving_from_the_surface_may_touch_it_only_where_it_lifts_off(board):
    from wipecli.motion.resolve import LIFT_OFF_M, ActionResolver

    ctx, surface, offsets = board
    resolver = ActionResolver(ctx, None, surface, offsets, (0.10, 0.07), {}, 3.93)  # type: ignore[arg-type]
    on = {}
    for xy in ((0.20, 0.14), (0.30, 0.10)):
        target = tcp_target(surface, np.array(xy), 3.93)
        on[xy] = ctx.ik_free(target, ctx.robot.home(), frozenset(surface.body))
    q, elsewhere = on[(0.20, 0.14)], on[(0.30, 0.10)]
    assert resolver._transit_clearance(q) is not resolver.clear
    clearance = resolver._transit_clearance(q)
    assert clearance(q) and not clearance(elsewhere)  # both touch the board
    nearby = ctx.ik_free(tcp_target(surface, np.array([0.20 + 0.8 * LIFT_OFF_M, 0.14]), 3.93), q)
    assert clearance(nearby) and not resolver.clear(nearby)
    top = normal_line(ctx, surface, frozenset(), q, np.array([0.20, 0.14]), 3.93, retract_heights())
    assert resolver._transit_clearance(top[-1]) is resolver.clear  # off the surface: no exemption


@dataclass
class _BoxedIn:
    """A context in which every move collides: no transit can be found from anywhere.
    With ``boxed`` only what lies within 0.4 rad of that configuration collides (and it
    is free itself): the start's tree grows, the goal there stays out of reach."""

    robot: _Robot = field(default_factory=lambda: WIDE)
    movable: np.ndarray = field(default_factory=lambda: np.ones(3, dtype=bool))
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    stats: SimpleNamespace = field(default_factory=lambda: SimpleNamespace(rrt_transits=0))
    failed_from: dict = field(default_factory=dict)
    collision: object = None
    boxed: np.ndarray | None = None

    def free(self, q: np.ndarray, allowed: frozenset[str] = frozenset()) -> bool:
        if self.boxed is None:
            return False
        return np.array_equal(q, self.boxed) or float(np.max(np.abs(q - self.boxed))) > 0.4

    def segment_free(self, a: np.ndarray, b: np.ndarray, allowed: frozenset[str] = frozenset()):  # noqa: ANN201
        inner = np.linspace(0.0, 1.0, 12)[1:-1]
        return all(self.free(a + (b - a) * t) for t in inner)


def test_a_start_every_search_fails_from_is_searched_from_no_more():
    from wipecli.motion.transit import RRT_FAILURES_PER_START

    ctx = _BoxedIn()
    for goal in range(RRT_FAILURES_PER_START + 2):
        assert transit(ctx, FROM, np.array([1.0, 0.0, float(goal)])) is None
    assert ctx.stats.rrt_transits == RRT_FAILURES_PER_START  # the last two did not search
    assert ctx.failed_from == {(id(None), FROM.tobytes()): RRT_FAILURES_PER_START}
    assert transit(ctx, TO, AFTER) is None and ctx.stats.rrt_transits == RRT_FAILURES_PER_START + 1
    # a search whose start tree grew may have failed for its goal: every search is made
    goal = np.array([1.0, 0.5, 0.1])
    boxed_goal = _BoxedIn(boxed=goal)
    for _ in range(RRT_FAILURES_PER_START + 2):
        assert transit(boxed_goal, FROM, goal) is None
    assert boxed_goal.stats.rrt_transits == RRT_FAILURES_PER_START + 2
    assert not boxed_goal.failed_from


def test_the_nearest_tree_node_is_the_first_of_the_closest_in_the_max_norm():
    from wipecli.motion.rrt_connect import _nearest

    rng = np.random.default_rng(3)
    tree = [rng.uniform(-1, 1, 7) for _ in range(300)]
    tree[120] = tree[40].copy()  # a tie: the earlier node wins
    for q in [tree[40] + 1e-3, *rng.uniform(-1, 1, (20, 7))]:
        distances = [float(np.max(np.abs(node - q))) for node in tree]
        assert _nearest(tree, q) == distances.index(min(distances))
    assert _nearest(tree, tree[40] + 1e-3) == 40


def test_a_move_is_checked_at_the_very_configurations_validation_checks_on_it():
    """Stored as the path stores it (filled off the surface, as it is in contact), a
    move's points and its interior samples are exactly those validation's dense
    resampling checks; a graze between the old samples is caught."""
    from wipecli.motion.context import MotionContext
    from wipecli.validation.dense import interior_samples, subdivisions

    robot = SimpleNamespace(tcp_pose=lambda q: np.block([[np.eye(3), q[:3, None]], [0, 0, 0, 1]]))
    checked: list[np.ndarray] = []
    collision = SimpleNamespace(check=lambda q, allowed=frozenset(): checked.append(q) or [])
    ctx = MotionContext(robot, collision, np.ones(4, dtype=bool), np.random.default_rng(0))
    rng = np.random.default_rng(1)
    for filled in (True, False):
        for _ in range(20):
            a = rng.uniform(-1.0, 1.0, 4)
            b = a + rng.uniform(-0.09, 0.09, 4) * (1.0 if not filled else rng.uniform(1, 6))
            checked.clear()
            assert ctx.segment_free(a, b, filled=filled)
            stored = np.vstack([a, straight_fill(a, b), b]) if filled else np.vstack([a, b])
            counts = subdivisions(stored, stored[:, :3])
            _, _, inside = interior_samples(stored, counts)
            expected = np.vstack([stored[1:-1], inside])
            got = np.array(checked).reshape(-1, 4)
            assert len(got) == len(expected)
            assert {p.tobytes() for p in got} == {p.tobytes() for p in expected}
    # one validation sample in collision, which the old 1/n sampling of the whole move
    # (n = 5 here) passes over
    a, b = np.zeros(4), np.array([0.05, 0.0, 0.0, 0.0])
    stored = np.vstack([a, straight_fill(a, b), b])
    _, _, inside = interior_samples(stored, subdivisions(stored, stored[:, :3]))
    old = [a + (b - a) * t for t in np.arange(1, 5) / 5]
    graze = next(q for q in inside if not any(np.allclose(q, o) for o in old))
    collision.check = lambda q, allowed=frozenset(): ["arm/table"] * np.array_equal(q, graze)
    assert not ctx.segment_free(a, b)
