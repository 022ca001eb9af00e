"""What a base pose is worth: the particles whose whole way to the goal it reaches."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.motion.placement_value import FLOOR_TOLERANCE, placement_target, share, share_of
from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Branch, make_sdg

SURFACE = Surface(
    name="top", transform=np.eye(4), size=(1.0, 1.0), body=("table",), skim_edges=(),
    collect_goal=(0.5, 0.1), obstacles=(), footprints={},
)  # fmt: skip

# a collect tree: 0 → 1 → 3 (goal), 2 → 1; particles at nodes 0 (3 of them), 2 (1) and 1 (2)
NODES = np.array([[0.1, 0.1], [0.3, 0.1], [0.3, 0.3], [0.5, 0.1]])
TREE = make_sdg(
    "collect", NODES, ("coverage",) * 3 + ("goal",),
    [Branch((2, 1)), Branch((0, 1, 3), goal=3)],
)  # fmt: skip
PARTICLES = np.array([[0.1, 0.1], [0.11, 0.1], [0.1, 0.12], [0.3, 0.31], [0.3, 0.1], [0.31, 0.1]])


def reaching(*ids: int):
    return lambda k, i: i in ids


def test_a_particle_counts_only_when_its_whole_way_to_the_goal_is_reached():
    target = placement_target(SURFACE, TREE, PARTICLES, reach_m=0.12)
    assert target.weights.tolist() == [3.0, 2.0, 1.0, 0.0]
    assert share([target], reaching(0, 1, 2, 3)) == 1.0
    # the goal out of reach: nothing gets there
    assert share([target], reaching(0, 1, 2)) == 0.0
    # node 1 out of reach cuts every way through it, its own particles too
    assert share([target], reaching(0, 2, 3)) == 0.0
    # node 2 out of reach loses its particle alone
    assert share([target], reaching(0, 1, 3)) == pytest.approx(5 / 6)


def test_an_absorb_node_counts_on_its_own():
    tour = make_sdg("absorb", NODES[:3], ("coverage",) * 3, [Branch((0, 1, 2))])
    target = placement_target(SURFACE, tour, PARTICLES, reach_m=0.12)
    assert share([target], reaching(0)) == pytest.approx(3 / 6)
    assert share([target], reaching(1, 2)) == pytest.approx(3 / 6)


def test_each_node_is_asked_once_and_a_way_from_its_goal_end():
    target = placement_target(SURFACE, TREE, PARTICLES, reach_m=0.12)
    asked = []

    def reaches(k: int, i: int) -> bool:
        asked.append(i)
        return i != 3

    assert share([target], reaches) == 0.0
    # the goal is asked first and, out of reach, ends every way: nothing else is asked
    assert asked == [3]


def test_particles_beyond_reach_of_every_node_and_an_empty_medium():
    far = placement_target(SURFACE, TREE, np.array([[0.9, 0.9]]), reach_m=0.12)
    # no particle near a node: the coverage nodes count alike
    assert far.weights.tolist() == [1.0, 1.0, 1.0, 0.0]
    assert share([far], reaching(0, 1, 3)) == pytest.approx(2 / 3)
    empty = placement_target(SURFACE, TREE, np.zeros((0, 2)), reach_m=0.12)
    assert empty.weights.tolist() == [1.0, 1.0, 1.0, 0.0]


def test_a_node_no_branch_sweeps_is_worth_nothing():
    """Node 4 is disconnected: its particles count for no pose, and nearer nodes do not
    inherit them (they lie beyond reach of the swept ones)."""
    nodes = np.vstack([NODES, [[0.9, 0.9]]])
    sdg = make_sdg(
        "collect", nodes, ("coverage",) * 3 + ("goal", "coverage"), TREE.branches,
        disconnected=(4,),
    )  # fmt: skip
    target = placement_target(SURFACE, sdg, np.vstack([PARTICLES, [[0.9, 0.9]]]), 0.12)
    assert target.weights.tolist() == [3.0, 2.0, 1.0, 0.0, 0.0]
    assert share([target], reaching(4)) == 0.0


def test_every_action_counts_alike_whatever_its_particles():
    a = placement_target(SURFACE, TREE, PARTICLES, reach_m=0.12)  # 6 particles
    b = placement_target(SURFACE, TREE, PARTICLES[:3], reach_m=0.12)  # 3, all at node 0
    assert share([a, b], lambda k, i: k == 1) == pytest.approx(0.5)
    assert share([a, b], lambda k, i: k == 0) == pytest.approx(0.5)
    # node 2 out of reach loses a sixth of a and nothing of b
    assert share([a, b], reaching(0, 1, 3)) == pytest.approx((5 / 6 + 1.0) / 2)


def test_a_known_reach_counts_exactly_as_asking_node_by_node():
    """share_of, given each node's reachability as arrays (a reach band), gives the very
    number share gives asking node by node, for ways and for nodes alone, on a tree
    with random particles and random bands, and an absorb tour beside it."""
    rng = np.random.default_rng(3)
    nodes = rng.uniform(0.0, 1.0, (30, 2))
    parents = [int(rng.integers(0, i)) for i in range(1, 29)]  # a tree rooted at node 0
    branches = [Branch((i + 1, p)) for i, p in enumerate(parents)] + [Branch((0, 29), goal=29)]
    tree = make_sdg("collect", nodes, ("coverage",) * 29 + ("goal",), branches)
    tour = make_sdg("absorb", nodes[:29], ("coverage",) * 29, [Branch(tuple(range(29)))])
    particles = rng.uniform(0.0, 1.0, (400, 2))
    targets = [
        placement_target(SURFACE, tree, particles, reach_m=0.2),
        placement_target(SURFACE, tour, particles[:150], reach_m=0.2),
    ]
    for _ in range(50):
        band = [rng.random(len(t.nodes)) < rng.uniform(0.3, 1.0) for t in targets]
        for ways in (True, False):
            asked = share(targets, lambda k, i, band=band: band[k][i], ways)
            assert share_of(targets, band, ways) == asked
    assert share_of(targets, [np.zeros(len(t.nodes), bool) for t in targets]) == 0.0


def test_a_floor_stops_the_count_once_the_share_cannot_reach_it():
    """With a floor, a pose that cannot reach it is not asked to the end and comes out
    below it; a pose that can, or one that ties it, is counted as without a floor."""
    a = placement_target(SURFACE, TREE, PARTICLES, reach_m=0.12)
    b = placement_target(SURFACE, TREE, PARTICLES[:3], reach_m=0.12)
    rng = np.random.default_rng(7)
    for _ in range(200):
        reachable = {(k, i) for k in (0, 1) for i in range(4) if rng.random() < 0.8}
        asked_full, asked_cut = [], []

        def asking(log, reachable=reachable):
            return lambda t, n: log.append((t, n)) or (t, n) in reachable

        full = share([a, b], asking(asked_full))
        floor = float(rng.choice([0.0, 0.25, 0.5, 5 / 12, 11 / 12, 1.0, full]))
        beat = bool(rng.random() < 0.5)
        cut = share([a, b], asking(asked_cut), floor=floor, beat=beat)
        # shares within the tolerance of the floor count as equal to it
        if full > floor + FLOOR_TOLERANCE or (full >= floor - FLOOR_TOLERANCE and not beat):
            assert cut == full and asked_cut == asked_full
        else:
            assert cut < floor
            assert asked_cut == asked_full[: len(asked_cut)]
    # a tie that would lose is not measured at all when nothing can beat the floor
    asked = []
    assert share([a, b], lambda k, i: asked.append(i) or True, floor=1.0, beat=True) < 1.0
    assert asked == []
    # node 0's way is lost first (3 of a's 6 particles): a floor above 3/4 is out of reach
    asked = []
    assert share([a, b], lambda k, i: asked.append((k, i)) or i != 0, floor=0.8) < 0.8
    assert asked == [(0, 3), (0, 1), (0, 0)]


def test_measuring_against_the_best_so_far_picks_the_winner_a_full_measure_picks():
    """Base placement's loop: each candidate measured with the best share as its floor
    (a tie losing when its drive is no shorter) ends with the same winner as measuring
    every candidate fully, ties within the tolerance included (shares one ulp apart)."""
    from wipecli.motion.base_placement import _better

    a = placement_target(SURFACE, TREE, PARTICLES, reach_m=0.12)
    b = placement_target(SURFACE, TREE, PARTICLES[:3], reach_m=0.12)
    rng = np.random.default_rng(11)
    for _ in range(300):
        poses = [
            ({(k, i) for k in (0, 1) for i in range(4) if rng.random() < 0.85},
             float(rng.choice([1.0, 2.0, 3.0])))
            for _ in range(5)
        ]  # fmt: skip
        winners = []
        for floored in (False, True):
            best = None
            for index, (reachable, seconds) in enumerate(poses):

                def reaches(k, i, reachable=reachable):  # noqa: ANN001, ANN202
                    return (k, i) in reachable

                if best is None or not floored:
                    value = share([a, b], reaches)
                else:
                    value = share([a, b], reaches, floor=best[0][0], beat=seconds >= best[0][1])
                if best is None or _better((value, seconds), best[0]):
                    best = ((value, seconds), index)
            winners.append(best[1])
        assert winners[0] == winners[1]
    # one ulp apart counts as a tie: the shorter drive wins, the longer one loses
    assert _better((0.028333333333333332, 1.0), (0.028333333333333335, 2.0))
    assert not _better((0.028333333333333335, 2.0), (0.028333333333333332, 1.0))


def test_the_best_ranked_base_pose_reaches_the_whole_way_not_only_the_medium():
    """A collect whose crumbs lie at one end of a 1.2 m surface and whose goal at the other:
    poses that reach every crumby node abound, and the nearest to the start reaches no
    goal; the best-ranked pose reaches the crumbs' whole way to it."""
    from wipecli.motion.base_placement import _in_band, ranked_poses

    surface = Surface(
        name="long", transform=np.eye(4), size=(1.3, 0.2), body=("table",), skim_edges=(),
        collect_goal=(1.2, 0.1), obstacles=(), footprints={},
    )  # fmt: skip
    xs = np.arange(0.0, 1.21, 0.1)
    nodes = np.column_stack([xs, np.full(len(xs), 0.1)])
    goal = len(xs) - 1
    sdg = make_sdg(
        "collect", nodes, ("coverage",) * goal + ("goal",), [Branch(tuple(range(len(xs))), goal)]
    )
    crumbs = np.repeat(nodes[:5], 4, axis=0)  # 4 crumbs on each of the first five nodes
    target = placement_target(surface, sdg, crumbs, reach_m=0.12)
    start, shoulder = (-1.5, 0.1, 0.0), np.zeros(3)
    ranked = ranked_poses([target], start, shoulder, (0.5, 1.0))
    world = surface.to_world(nodes)
    assert _in_band(ranked[0], shoulder, world).all()
    # a ranking by crumby nodes alone would have taken a nearer pose that misses the goal
    crumby = [p for p in ranked if _in_band(p, shoulder, world[:5]).all()]
    nearest = min(crumby, key=lambda p: np.hypot(p[0] - start[0], p[1] - start[1]))
    assert not _in_band(nearest, shoulder, world[goal : goal + 1]).any()


def test_the_ik_share_checks_each_action_with_its_own_tool():
    """A goal of two actions with two tools: the robot at an action's nodes is checked
    holding that action's tool, and the held tool is back afterwards."""
    from types import SimpleNamespace

    from wipecli.motion.base_placement import ik_share

    seen = []
    sponge, brush = object(), object()

    def free(q, allowed=frozenset()):
        seen.append(ctx.collision)
        return ctx.collision is brush  # only the brush fits at these nodes

    ctx = SimpleNamespace(
        collision=sponge,
        collisions={"sponge": sponge, "brush": brush},
        ik_cold=lambda pose, q, restarts, rng: SimpleNamespace(success=True, q=q),
        rng=np.random.default_rng(0),
        free=free,
        out_of_reach=lambda q, position, normal=None: False,
    )
    nodes = np.array([[0.1, 0.1], [0.2, 0.1]])
    sdg = make_sdg("absorb", nodes, ("coverage",) * 2, [Branch((0, 1))])
    target = placement_target(SURFACE, sdg, nodes, reach_m=0.1, tool="brush")
    assert ik_share(ctx, np.zeros(3), [target]) == 1.0
    assert seen and all(model is brush for model in seen)
    assert ctx.collision is sponge
    held = placement_target(SURFACE, sdg, nodes, reach_m=0.1)  # no tool: the one held
    assert ik_share(ctx, np.zeros(3), [held]) == 0.0


def test_the_ik_share_searches_no_ik_for_a_node_beyond_the_arms_reach():
    """A node beyond the arm's reach counts as unreached, as path following
    abandons it, and costs no IK: on the windshield 336 of placement's 1814 cold IK
    searches were for such nodes, and none succeeded."""
    from types import SimpleNamespace

    from wipecli.motion.base_placement import ik_share

    asked = []

    def ik_cold(pose, q, restarts, rng):
        asked.append(pose[0, 3])
        return SimpleNamespace(success=True, q=q)

    ctx = SimpleNamespace(
        collision=None, collisions={}, ik_cold=ik_cold, rng=np.random.default_rng(0),
        free=lambda q, allowed=frozenset(): True,
        out_of_reach=lambda q, position, normal=None: position[0] > 0.25,  # surface frame = world
    )  # fmt: skip
    nodes = np.array([[0.1, 0.1], [0.2, 0.1], [0.3, 0.1]])
    sdg = make_sdg("absorb", nodes, ("coverage",) * 3, [Branch((0, 1, 2))])
    target = placement_target(SURFACE, sdg, nodes, reach_m=0.01)
    assert np.isclose(ik_share(ctx, np.zeros(3), [target]), 2.0 / 3.0)
    assert asked and max(asked) < 0.25  # the third node was never searched


def test_the_base_stays_when_ik_reaches_nothing_from_any_candidate(board, monkeypatch):
    """Driving to the least bad of poses that reach nothing only costs time: breakfast's
    milk out of reach from every side sent the base 17.7 s behind the wall and back."""
    import wipecli.motion.base_placement as base_placement

    ctx, surface, _ = board
    nodes = np.array([[0.1, 0.1], [0.2, 0.1], [0.3, 0.15]])
    sdg = make_sdg("absorb", nodes, ("coverage",) * 3, [Branch((0, 1, 2))])
    target = placement_target(surface, sdg, nodes, reach_m=0.1)
    start = ctx.robot.home()
    monkeypatch.setattr(base_placement, "ik_share", lambda *args, **kwargs: 0.0)
    placed = base_placement.choose_base_pose(ctx, [target], start)
    assert placed.drive == [] and placed.share == 0.0
    assert np.allclose(placed.pose, start[:3])
    assert "IK reaches none of the medium's ways" in placed.problem
    # where IK reaches some of it, the base drives
    monkeypatch.setattr(base_placement, "ik_share", lambda *args, **kwargs: 0.5)
    moved = base_placement.choose_base_pose(ctx, [target], start)
    assert moved.problem is None and moved.drive and moved.share == 0.5
