"""The collect SDG (Eq. 5): a tree rooted at the goal node, swept leaf to root in post-order."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_sdg_scenes import (
    D_S,
    R_S,
    assert_no_node_dropped,
    assert_same,
    assert_swept_edges_free,
    assert_tree_sweep,
    grid,
    make_surface,
    root_of,
    scenes,
    walled_scenes,
)

from wipecli.sdg import TREES, build_collect
from wipecli.sdg.edges import free_edges, node_blocking

trees = st.sampled_from(TREES)


def check_collect(sdg, sphere):
    """The invariants every collect SDG holds."""
    goal = len(sdg.nodes) - 1
    assert sdg.node_kind[goal] == "goal" and sdg.goal_ids == (goal,)
    parent = assert_tree_sweep(sdg)
    assert_swept_edges_free(sdg, sphere)
    assert_no_node_dropped(sdg)
    if sdg.branches:
        assert sdg.branches[-1].node_ids[-1] == goal
    for b in sdg.branches:
        end = b.node_ids[-1]
        assert (b.goal == goal) == (end == goal)
        if end != goal:
            # a junction: another subtree enters it and its own edge is swept later
            assert sum(1 for _, up in sdg.edges if up == end) >= 2
    for child, up in sdg.edges:
        assert root_of(parent, child) == goal
        long = np.linalg.norm(sdg.nodes[child] - sdg.nodes[up]) > D_S + 1e-9
        assert long == ((child, up) in sdg.long_edges)


@settings(max_examples=40, deadline=None)
@given(scenes(), trees)
def test_collect_tree_invariants(scene, tree):
    """Branches end at junctions or the goal (last), edges respect l_max, are free, swept once."""
    surface, sphere, nodes, start = scene
    sdg = build_collect(nodes, surface, sphere, start, tree)
    assert sdg.tree == tree
    check_collect(sdg, sphere)


@settings(max_examples=15, deadline=None)
@given(st.one_of(scenes(), walled_scenes()), trees)
def test_disconnected_nodes_have_no_free_edge_to_the_tree(scene, tree):
    """A node is reported disconnected only if no free edge joins it to the connected nodes."""
    surface, sphere, nodes, start = scene
    sdg = build_collect(nodes, surface, sphere, start, tree)
    connected = sorted({i for b in sdg.branches for i in b.node_ids} or {len(sdg.nodes) - 1})
    pairs = np.array([(i, j) for i in sdg.disconnected for j in connected]).reshape(-1, 2)
    if len(pairs):
        pts = sdg.nodes
        assert not free_edges(pts, pairs, sphere, ~node_blocking(pts, sphere)).any()


@settings(max_examples=15, deadline=None)
@given(walled_scenes(), trees)
def test_the_far_side_of_a_wall_is_reported_disconnected(scene, tree):
    """Behind a wall no edge reaches: exactly the nodes there are disconnected, none dropped."""
    surface, sphere, nodes, start = scene
    wall_y = float(surface.footprints["o0"][:, 1].mean())
    goal_below = surface.collect_goal[1] < wall_y
    sdg = build_collect(nodes, surface, sphere, start, tree)
    far = {i for i in sdg.coverage_ids if (sdg.nodes[i][1] < wall_y) != goal_below}
    assert set(sdg.disconnected) == far
    assert_no_node_dropped(sdg)


@settings(max_examples=15, deadline=None)
@given(scenes(), trees)
def test_collect_is_deterministic(scene, tree):
    surface, sphere, nodes, start = scene
    one = build_collect(nodes, surface, sphere, start, tree)
    assert_same(one, build_collect(nodes, surface, sphere, start, tree))


def three_by_three():
    """A 3×3 grid 6 cm apart (8-connected within d_s), the goal diagonally off its corner."""
    surface, sphere = make_surface((0.4, 0.4), [], collect_goal=(0.04, 0.04))
    nodes = np.array([(0.10 + 0.06 * i, 0.10 + 0.06 * j) for i in range(3) for j in range(3)])
    return surface, sphere, nodes


def test_three_by_three_shortest_path_tree():
    """The shortest-path tree; ties go to the parent nearer the goal."""
    surface, sphere, nodes = three_by_three()
    sdg = build_collect(nodes, surface, sphere, np.zeros(2), "shortest_path")
    idx = {(i, j): 3 * i + j for i in range(3) for j in range(3)}
    goal = 9
    parent = dict(sdg.edges)
    want = {
        (0, 0): goal,
        (1, 0): idx[0, 0],
        (0, 1): idx[0, 0],
        (1, 1): idx[0, 0],
        (2, 0): idx[1, 0],
        (0, 2): idx[0, 1],
        (2, 1): idx[1, 0],  # ties with (1, 1); (1, 0) is nearer the goal
        (1, 2): idx[0, 1],
        (2, 2): idx[1, 1],
    }
    assert parent == {idx[k]: v for k, v in want.items()}
    # the straightest continuation through (0, 0) is the diagonal: it is swept last
    assert sdg.branches[-1].node_ids == (idx[2, 2], idx[1, 1], idx[0, 0], goal)
    assert sdg.branches[-1].goal == goal
    check_collect(sdg, sphere)


def test_three_by_three_mst_is_selectable_and_differs():
    """The paper's plain MST takes the short grid edges instead of the diagonals."""
    surface, sphere, nodes = three_by_three()
    spt = build_collect(nodes, surface, sphere, np.zeros(2), "shortest_path")
    mst = build_collect(nodes, surface, sphere, np.zeros(2), "mst")
    assert mst.tree == "mst" and spt.tree == "shortest_path"
    assert dict(mst.edges)[4] in (1, 3)  # (1, 1) hangs off (0, 1) or (1, 0)
    assert mst.length_m == pytest.approx(0.0848528 + 8 * 0.06, abs=1e-6)
    assert mst.length_m < spt.length_m
    check_collect(mst, sphere)


def test_gap_is_bridged_by_a_recorded_long_edge():
    """Nodes beyond a gap wider than l_max join by their shortest free edge, recorded as long."""
    surface, sphere = make_surface((0.8, 0.3), [], collect_goal=(0.05, 0.15))
    nodes = grid(surface.size, R_S)
    nodes = nodes[(nodes[:, 0] < 0.3) | (nodes[:, 0] > 0.45)]
    sdg = build_collect(nodes, surface, sphere, np.zeros(2))
    assert len(sdg.long_edges) == 1 and sdg.disconnected == ()
    ((child, up),) = sdg.long_edges
    assert sdg.nodes[child, 0] > 0.45 and sdg.nodes[up, 0] < 0.3
    check_collect(sdg, sphere)


def test_nodes_behind_a_wall_are_reported_disconnected():
    """A wall across the surface: the far side cannot be swept to the goal and is reported."""
    obstacles = [("box", 0.4, y, 0.03, 0.3) for y in np.arange(0.0, 0.45, 0.05)]
    surface, sphere = make_surface((0.8, 0.4), obstacles, collect_goal=(0.1, 0.2))
    nodes = grid(surface.size, R_S)
    nodes = nodes[sphere.valid(nodes)]
    sdg = build_collect(nodes, surface, sphere, np.zeros(2))
    far = {i for i in range(len(nodes)) if nodes[i, 0] > 0.4}
    assert far and set(sdg.disconnected) == far
    check_collect(sdg, sphere)


def test_blocked_goal_is_kept_and_recorded():
    """A goal under an obstacle stays a node, is recorded, and no edge reaches it."""
    surface, sphere = make_surface(
        (0.5, 0.4), [("cylinder", 0.25, 0.2, 0.05, 0.1)], collect_goal=(0.25, 0.2)
    )
    nodes = grid(surface.size, R_S)
    nodes = nodes[sphere.valid(nodes)]
    sdg = build_collect(nodes, surface, sphere, np.zeros(2))
    assert sdg.node_kind[-1] == "goal"
    assert [name for _, name in sdg.blocked_goals] == ["o0"]
    assert sdg.branches == () and set(sdg.disconnected) == set(range(len(nodes)))


def test_unknown_tree_is_rejected():
    surface, sphere, nodes = three_by_three()
    with pytest.raises(ValueError, match="goal_directed, shortest_path, mst"):
        build_collect(nodes, surface, sphere, np.zeros(2), "kruskal")


def test_to_json_is_plain():
    """sdg.json holds plain JSON types: nodes with kind, edges, branches."""
    import json

    surface, sphere, nodes = three_by_three()
    data = build_collect(nodes, surface, sphere, np.zeros(2)).to_json()
    assert json.loads(json.dumps(data)) == data
    assert data["nodes"][-1]["kind"] == "goal"
    assert data["branches"][-1]["goal"] == 9
    assert isinstance(data["nodes"][0]["xy"][0], float)


def test_a_goal_directed_tree_avoids_turning_back_at_a_parent():
    """Node 3 may join under 1, whose edge to the goal 0 heads west (3 → 1 heads east and
    south: a 117° turn back), or under 2, whose edge heads south (a 90° turn). At equal
    weights the lower index, 1, wins; the reversal term picks 2."""
    from wipecli.sdg.trees import prim_forest

    points = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [0.05, 0.1]])
    pairs = np.array([[0, 1], [0, 2], [1, 3], [2, 3]])
    same = lambda parent, child, length: np.ones_like(length)  # noqa: E731
    assert prim_forest(points, pairs, [0], weigh=same).tolist() == [-1, 0, 0, 1]
    assert prim_forest(points, pairs, [0], weigh=same, reversal=1.0).tolist() == [-1, 0, 0, 2]


@settings(max_examples=10, deadline=None)
@given(scenes(), trees)
def test_the_edges_are_checked_in_chunks_with_the_same_result(scene, tree):
    """Memory stays bounded on fine spacings: checked a few edges at a time, the SDG is
    the one checked all at once."""
    import wipecli.sdg.edges as edges
    import wipecli.sdg.sweep_rule as tree_rules

    surface, sphere, nodes, start = scene
    whole = build_collect(nodes, surface, sphere, start, tree)
    saved = (edges.CHUNK_EDGES, edges.SPANNING_CHUNK, tree_rules.RULE_CHUNK)
    try:
        edges.CHUNK_EDGES, edges.SPANNING_CHUNK, tree_rules.RULE_CHUNK = 5, 3, 7
        assert_same(whole, build_collect(nodes, surface, sphere, start, tree))
    finally:
        edges.CHUNK_EDGES, edges.SPANNING_CHUNK, tree_rules.RULE_CHUNK = saved
