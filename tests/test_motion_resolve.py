"""Resolving an action's branches: touch-down, sweep, lift-off, and the moves between."""

from __future__ import annotations

import math

import numpy as np

from wipecli.collision.model import Contact
from wipecli.motion.action_motion import ActionMotion
from wipecli.motion.joint_path import FREE_STEP, JointPathBuilder
from wipecli.motion.node_search import NodeSearch
from wipecli.motion.resolve import ActionResolver
from wipecli.motion.retract import Retracts
from wipecli.sdg.graph import Branch, make_sdg
from wipecli.toolpath.ideal import branch_yaws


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


def _contact_yaws(board, path) -> list[float]:  # noqa: ANN001
    """The footprint yaw [rad] each contact run starts with."""
    ctx, surface, _ = board
    inverse = surface.transform[:3, :3].T
    yaws = []
    for contact in (s for s in path.segments if s.kind == "contact"):
        x_axis = inverse @ ctx.robot.tcp_pose(path.positions[contact.start])[:3, 0]
        yaws.append(math.atan2(x_axis[1], x_axis[0]))
    return yaws


def _same_yaw(a: float, b: float) -> bool:
    return abs(math.remainder(a - b, 2.0 * math.pi)) < 1e-3


def test_each_branch_is_held_in_the_yaws_the_twin_choice_costed(board, monkeypatch):
    """Two branches, the first held in its twin: the second's own yaws are then worked
    out from the twin's end, and each branch comes down at the first yaw the choice was
    given for the state it picked."""
    from wipecli.motion import resolve

    points = np.array([[0.15, 0.12], [0.15, 0.06], [0.30, 0.12], [0.30, 0.06], [0.24, 0.06]])
    costed = []

    def twin_choices(ctx, surface, branches, q):  # noqa: ANN001, ANN202
        flag = len(costed) == 0  # the first branch takes its twin, the second its own
        costed.append(branches[0][1][0] + (math.pi if flag else 0.0))
        return [flag] + [False] * (len(branches) - 1)

    monkeypatch.setattr(resolve, "twin_choices", twin_choices)
    _, path = _resolve(board, "collect", points, [(0, 1), (2, 3, 4)])
    yaws = _contact_yaws(board, path)
    assert len(costed) == 2 and len(yaws) == 2
    assert all(_same_yaw(y, c) for y, c in zip(yaws, costed, strict=True))
    # the first branch's own default yaw, from the action's start at 225°, turned by π
    own = branch_yaws(points[:2], 0.10, math.radians(225.0))[0]
    assert _same_yaw(yaws[0], own + math.pi)


def test_without_a_twin_choice_each_branch_is_decided_by_itself(board, monkeypatch):
    from wipecli.motion import resolve

    kept = []
    monkeypatch.setattr(resolve, "twin_choices", lambda ctx, surface, branches, q: None)
    monkeypatch.setattr(
        resolve, "branch_twin", lambda ctx, surface, points, yaws, q: kept.append(yaws) or yaws
    )
    points = np.array([[0.15, 0.12], [0.15, 0.06]])
    _, path = _resolve(board, "collect", points, [(0, 1)])
    own = branch_yaws(points, 0.10, math.radians(225.0))
    assert kept == [own] and _same_yaw(_contact_yaws(board, path)[0], own[0])


def test_a_run_the_arm_cannot_rise_from_is_cut_back_to_the_last_node_it_can(board, monkeypatch):
    ctx, surface, _ = board
    points = np.array([[0.10, 0.12], [0.16, 0.12], [0.22, 0.12], [0.28, 0.12], [0.20, 0.05]])
    rise = Retracts.rise

    def nowhere_past_node_1(self, last, xy, yaw):  # noqa: ANN001, ANN202
        # as if the arm were boxed in on the surface past node 1 (x = 0.16) on that line
        tcp = surface.to_surface(ctx.robot.tcp_pose(last)[:3, 3][None, :])[0, :2]
        if tcp[0] > 0.19 and abs(tcp[1] - 0.12) < 1e-3:
            return None, 0.0
        return rise(self, last, xy, yaw)

    monkeypatch.setattr(Retracts, "rise", nowhere_past_node_1)
    motion, path = _resolve(board, "collect", points, [(0, 1, 2, 3), (4, 1)])
    assert motion.unswept_edges == [(1, 2), (2, 3)]
    assert motion.cut_edges == [(1, 2), (2, 3)]  # not swept, and not carried on after either
    assert motion.reached == {0, 1, 4}
    kinds = [s.kind for s in path.segments]
    assert kinds == ["transit", "approach", "contact", "retract"] * 2
    first = path.segments[2]
    tcp = surface.to_surface(ctx.robot.tcp_pose(path.positions[first.end])[:3, 3][None, :])[0]
    assert np.linalg.norm(tcp[:2] - points[1]) < 1e-3  # lifted off at node 1


def test_the_report_counts_the_nodes_a_cut_left_unreached(monkeypatch):
    """Reached, abandoned, disconnected and unreached nodes add up to the valid ones."""
    from conftest import TASKS

    from wipecli.planning import plan
    from wipecli.report.markdown import markdown_report
    from wipecli.report.summary import report
    from wipecli.task import load_task

    rise = Retracts.rise
    calls: list[int] = []

    def not_from_the_tour_end(self, last, xy, yaw):  # noqa: ANN001, ANN202
        # as if the arm were boxed in where the absorb tour ends (its first lift-off)
        calls.append(1)
        return (None, 0.0) if len(calls) == 1 else rise(self, last, xy, yaw)

    monkeypatch.setattr(Retracts, "rise", not_from_the_tour_end)
    goal = "(absorbed breadcrumbs chopping_board)"
    data = report(plan(load_task(TASKS / "chopping_board.yaml", goal=goal)))
    action = data["actions"][0]
    nodes = action["nodes"]
    assert len(action["unreached_nodes"]) == 1  # the tour lifts off one node early
    counted = nodes["reached"] + nodes["abandoned"] + len(action["disconnected_nodes"])
    assert counted + len(action["unreached_nodes"]) == nodes["valid"]
    text = markdown_report(data)
    assert f"could not rise from): {action['unreached_nodes']}." in text


def test_the_abandoned_nodes_that_ik_reached_in_collision_say_what_collides():
    """A Panda holding its sponge too deep touches the board with a finger wherever the
    sponge does: every node was "abandoned: no IK solution from the base pose", and a
    user moved the base instead of the tool."""
    finger = Contact("panda_leftfinger", "scene:board")
    motion = ActionMotion(
        reached={4},
        abandoned={1, 2, 3, 4, 9},
        collided={1: finger, 2: finger, 3: Contact("panda_hand", "scene:board"), 9: finger},
    )
    assert motion.abandon_note([1, 2, 3, 4, 5]) == (
        "3 abandoned where every IK solution found collides (most often panda_leftfinger "
        "with scene:board: at 2)"
    )
    assert ActionMotion(abandoned={1}).abandon_note([1, 2]) == (
        "1 abandoned with no IK solution from the base pose"
    )
    assert ActionMotion(abandoned={1}).abandon_note([2]) == ""


def test_the_abandoned_nodes_are_told_apart_by_why():
    """A windshield node with a collision-free IK solution at every yaw, which no approach
    reached, read "abandoned (no IK solution from the base pose)"."""
    motion = ActionMotion(
        reached={7},
        abandoned={1, 2, 3, 5, 7},
        collided={2: Contact("arm_4_link", "scene:glass")},
        unapproached={3, 5, 7},
    )
    assert motion.abandoned_why([1, 2, 3, 4, 5, 7]) == {
        "no_ik": [1], "in_collision": [2], "no_approach": [3, 5],
    }  # fmt: skip
    assert motion.abandon_note([1, 2, 3, 5]) == (
        "4 abandoned: 1 with no IK solution from the base pose, 1 where every IK solution "
        "found collides (most often arm_4_link with scene:glass: at 1), 2 with a "
        "collision-free IK solution no approach reaches"
    )


def test_a_node_no_approach_reaches_is_reported_as_such(monkeypatch):
    """A node IK solves free of collisions, which no approach reaches, is abandoned with
    that reason in report.json and report.md (it read "no IK solution from the base pose")."""
    from conftest import TASKS

    from wipecli.planning import plan
    from wipecli.report.markdown import markdown_report
    from wipecli.report.summary import report
    from wipecli.task import load_task

    refused: list[np.ndarray] = []

    def not_to_the_first_node(move):  # noqa: ANN001, ANN202
        def blocked(self, q_contact, xy, yaw):  # noqa: ANN001, ANN202
            # as if every way onto the tour's first node were blocked
            if not refused:
                refused.append(np.array(xy))
            if np.array_equal(xy, refused[0]):
                return None
            return move(self, q_contact, xy, yaw)

        return blocked

    for move in ("_approach", "_approach_as_retract"):  # along the normal, or down a retract
        monkeypatch.setattr(
            ActionResolver, move, not_to_the_first_node(getattr(ActionResolver, move))
        )
    goal = "(absorbed breadcrumbs chopping_board)"
    result = plan(load_task(TASKS / "chopping_board.yaml", goal=goal))
    data = report(result)
    action = data["actions"][0]
    first = int(np.argmin(np.linalg.norm(result.actions[0].sdg.nodes - refused[0], axis=1)))
    assert action["abandoned_nodes"] == [first]
    assert action["abandoned_why"] == {"no_approach": [first]}
    # no base pose serves an unreachable node: the cluster has every other coverage node
    served = action["clusters"][0]["nodes"]
    assert sorted([*served, first]) == sorted(result.actions[0].sdg.coverage_ids)
    text = markdown_report(data)
    assert (
        f"Nodes of absorb abandoned with a collision-free IK solution no approach reaches: "
        f"[{first}]." in text
    )


def test_a_node_ik_reaches_only_from_random_starts_in_collision_is_in_collision(board, monkeypatch):
    """No warm solution at any yaw, but random restarts find some, and all collide: the
    node read "no IK solution from the base pose" (only a warm solution was checked)."""
    from wipecli.motion.context import MotionContext

    ctx, _, _ = board
    real_ik = MotionContext.ik

    def warm_fails(self, target, q_init):  # noqa: ANN001, ANN202
        return real_ik(self, target, q_init)._replace(success=False)

    elbow = Contact("arm_4_link", "scene:board")
    monkeypatch.setattr(MotionContext, "ik", warm_fails)
    monkeypatch.setattr(ctx.collision, "check", lambda q, allowed=frozenset(): [elbow])
    motion, _ = _resolve(board, "collect", np.array([[0.20, 0.14]]), [(0,)])
    assert motion.abandoned_why([0]) == {"in_collision": [0]}
    assert motion.collided[0] == elbow


def test_a_node_no_normal_approach_reaches_is_approached_down_its_retract(board, monkeypatch):
    """Windshield node 30 had a collision-free IK solution at every yaw, and no approach
    along the normal from any: it is now approached down the path a retract from it
    would rise by, and reached (the approach owns the move onto the surface)."""
    import wipecli.motion.resolve as resolve

    monkeypatch.setattr(resolve, "fastest_change", lambda *_args, **_kwargs: None)
    motion, path = _resolve(board, "collect", np.array([[0.20, 0.14]]), [(0,)])
    assert motion.reached == {0} and not motion.abandoned
    kinds = [s.kind for s in path.segments]
    assert kinds[-3:] == ["approach", "contact", "retract"]
    assert "transit" not in kinds[kinds.index("approach") :]


def test_a_push_refuses_the_yaws_whose_turned_footprint_pushes_over_a_closed_edge(board):
    """Towards −y, ending 4.5 cm from it: the path's yaw and its twin keep the pile on;
    turned by 30° a corner leads and would push it off, unless −y is a skim edge. An
    absorb has no rule."""
    ctx, surface, offsets = board
    a, b = np.array([0.20, 0.14]), np.array([0.20, 0.045])

    def rule(action: str, exits: tuple[str, ...] = ()):  # noqa: ANN202
        resolver = ActionResolver(
            ctx, JointPathBuilder(ctx.robot.home()), surface, offsets, (0.10, 0.07),
            {"action": action}, 0.0, keep_short=action == "absorb", exits=exits,
        )  # fmt: skip
        return resolver._keeps_on(a, b, 0.0)  # the default yaw for the motion along −y

    collect = rule("collect")
    assert collect(0.0) and collect(math.pi) and collect(-math.pi)
    assert not collect(math.radians(30.0)) and not collect(math.radians(-90.0))
    assert rule("skim", ("-y",))(math.radians(30.0))
    assert rule("absorb") is None


def test_the_twin_offset_of_the_tasks_steps_is_the_paths_own_rectangle(board):
    """The sponge's twin offset is 12 steps of 0.26179939, 2.6e-8 short of π: judged as a
    footprint turned by that much, it was refused where the leading face ends exactly on
    a closed edge, which the path's own yaw may."""
    ctx, surface, offsets = board
    twin = float(offsets[1])
    assert 0.0 < abs(abs(twin) - math.pi) < 1e-6
    sx = surface.size[0]
    b_half = 0.035  # the sponge's depth along the motion, halved
    a, b = np.array([sx - b_half - 0.08, 0.15]), np.array([sx - b_half, 0.15])
    resolver = ActionResolver(
        ctx, JointPathBuilder(ctx.robot.home()), surface, offsets, (0.10, 0.07),
        {"action": "collect"}, 0.0,
    )  # fmt: skip
    keeps_on = resolver._keeps_on(a, b, math.pi / 2.0)  # the default yaw along +x
    assert keeps_on(0.0) and keeps_on(twin)
    # a turned footprint's corner leads past the edge
    assert not keeps_on(float(offsets[2]))


def _node_search(resolver: ActionResolver, left: int) -> NodeSearch:
    """The resolver's search for a node, with ``left`` branches left."""
    return NodeSearch(
        resolver.ctx, resolver.surface, resolver._approach, resolver._approach_as_retract, left
    )


def _another_family(board):  # noqa: ANN001, ANN202
    """A resolver at the arm's home, a node of the board, and the warm start's solution there."""
    from wipecli.motion.path_following import tcp_target

    ctx, surface, offsets = board
    xy, yaw = np.array([0.20, 0.14]), math.radians(225.0)
    start = ctx.robot.home()
    warm = ctx.ik(tcp_target(surface, xy, yaw), start)
    assert warm.success
    resolver = ActionResolver(ctx, JointPathBuilder(start), surface, offsets, (0.10, 0.07), {}, yaw)
    return resolver, xy, yaw, start, np.array(warm.q)


def test_free_solutions_are_distinct_collision_free_and_away_from_the_excluded_one(
    board, monkeypatch
):
    from wipecli.motion.context import DISTINCT_RAD, IK_ALTERNATIVES
    from wipecli.motion.path_following import tcp_target

    resolver, xy, yaw, start, warm = _another_family(board)
    ctx = resolver.ctx
    target = tcp_target(resolver.surface, xy, yaw)
    found = ctx.free_solutions(target, start, resolver.allowed, exclude=warm)
    assert 2 <= len(found) <= IK_ALTERNATIVES
    movable = ctx.movable
    for k, q in enumerate(found):
        assert np.abs(q - warm)[movable].max() >= DISTINCT_RAD
        assert ctx.free(q, resolver.allowed)
        assert np.allclose(ctx.robot.tcp_pose(q)[:3, 3], target[:3, 3], atol=1e-3)
        for other in found[k + 1 :]:
            assert np.abs(q - other)[movable].max() >= DISTINCT_RAD
    # those that collide are handed back as refused, not as solutions
    elbow = Contact("arm_4_link", "scene:board")
    monkeypatch.setattr(ctx.collision, "check", lambda q, allowed=frozenset(): [elbow])
    refused: list[np.ndarray] = []
    assert ctx.free_solutions(target, start, resolver.allowed, warm, refused) == []
    assert len(refused) >= 2
    for q in refused:  # solutions of the target all the same, away from the excluded one
        assert np.allclose(ctx.robot.tcp_pose(q)[:3, 3], target[:3, 3], atol=1e-3)
        assert np.abs(q - warm)[movable].max() >= DISTINCT_RAD


def test_a_touch_down_in_another_family_approaches_the_cheapest_solution_first(board, monkeypatch):
    """The solution it touches down in sets the posture of the branches after it: the one
    predicted to cost least (the move there and, per branch left, a retract and an
    approach as slow as its own) is approached first, the next if that fails."""
    from wipecli.motion.context import MotionContext
    from wipecli.motion.look_ahead import posture_cost_s

    resolver, xy, yaw, start, warm = _another_family(board)
    ctx = resolver.ctx
    real = MotionContext.free_solutions
    found: list[np.ndarray] = []

    def the_same(self, *args, **kwargs):  # noqa: ANN001, ANN202
        # the same solutions every time, the dearest (one branch left) first: taking
        # the first found would take the worst
        if not found:
            found.extend(real(self, *args, **kwargs))
            found.sort(key=lambda q: -posture_cost_s(ctx, start, q, 1))
        return list(found)

    monkeypatch.setattr(MotionContext, "free_solutions", the_same)
    for left in (0, 1, 12):
        run = _node_search(resolver, left).search(start, xy, yaw, warm)  # the first finds them
        costs = [posture_cost_s(ctx, start, q, left) for q in found]
        assert len(found) >= 2 and run is not None
        assert np.array_equal(run.configurations[0], found[int(np.argmin(costs))])
        if left == 1:
            assert np.array_equal(run.configurations[0], found[-1])
        resolver.builder = JointPathBuilder(start)
    # the cheapest cannot be approached: the next cheapest is
    approach = ActionResolver._approach
    order = np.argsort([posture_cost_s(ctx, start, q, 1) for q in found], kind="stable")

    def not_the_cheapest(self, q_contact, xy, yaw):  # noqa: ANN001, ANN202
        if np.array_equal(q_contact, found[order[0]]):
            return None
        return approach(self, q_contact, xy, yaw)

    monkeypatch.setattr(ActionResolver, "_approach", not_the_cheapest)
    search = _node_search(resolver, 1)
    run = search.search(start, xy, yaw, warm)
    assert run is not None and np.array_equal(run.configurations[0], found[order[1]])
    assert search.unapproached
