"""The skim SDG (Eq. 6): trees rooted at virtual goals on the allowed edges, swept tree by tree."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from test_sdg_scenes import (
    D_S,
    FOOTPRINT,
    R_S,
    assert_no_node_dropped,
    assert_same,
    assert_swept_edges_free,
    assert_tree_sweep,
    grid,
    make_surface,
    root_of,
    scenes,
)

from wipecli.sdg import TREES, build_skim
from wipecli.sdg.skim import goal_stations, virtual_goals
from wipecli.sdg.sweep_rule import keeps_medium_on

trees = st.sampled_from(TREES)
LINE = {"-y": (1, 0.0), "+y": (1, None), "-x": (0, 0.0), "+x": (0, None)}


def on_allowed_edge(xy, surface) -> bool:
    """Whether a point lies on the boundary line of one of the surface's allowed edges."""
    for edge in surface.skim_edges:
        axis, value = LINE[edge]
        line = surface.size[axis] if value is None else value
        if xy[axis] == line and 0.0 <= xy[1 - axis] <= surface.size[1 - axis]:
            return True
    return False


def check_skim(sdg, surface, sphere):
    """The invariants every skim SDG holds."""
    goals = set(sdg.goal_ids)
    assert all(sdg.node_kind[g] == "virtual_goal" for g in goals)
    assert all(on_allowed_edge(sdg.nodes[g], surface) for g in goals)
    parent = assert_tree_sweep(sdg)
    assert_swept_edges_free(sdg, sphere)
    assert_no_node_dropped(sdg)
    for b in sdg.branches:
        end = b.node_ids[-1]
        assert (b.goal == end) == (end in goals)
        if end in goals:
            assert on_allowed_edge(sdg.nodes[end], surface)
        else:
            assert b.goal is None
            assert sum(1 for _, up in sdg.edges if up == end) >= 2
    # a tree's branches are swept together and its final branch ends at its virtual goal
    tree_of = [root_of(parent, b.node_ids[0]) for b in sdg.branches]
    assert all(r in goals for r in tree_of)
    for k, root in enumerate(tree_of):
        last = k == len(tree_of) - 1 or tree_of[k + 1] != root
        if last:
            assert sdg.branches[k].node_ids[-1] == root
            assert root not in tree_of[k + 1 :]
    for child, up in sdg.edges:
        long = np.linalg.norm(sdg.nodes[child] - sdg.nodes[up]) > D_S + 1e-9
        assert long == ((child, up) in sdg.long_edges)


@settings(max_examples=40, deadline=None)
@given(scenes(), trees)
def test_skim_forest_invariants(scene, tree):
    """Branches end on an allowed edge or at a junction, trees are swept together, edges free."""
    surface, sphere, nodes, start = scene
    sdg = build_skim(nodes, surface, sphere, start, tree, footprint=FOOTPRINT)
    assert sdg.tree == tree
    check_skim(sdg, surface, sphere)


@settings(max_examples=15, deadline=None)
@given(scenes(), trees)
def test_skim_is_deterministic(scene, tree):
    surface, sphere, nodes, start = scene
    one = build_skim(nodes, surface, sphere, start, tree, footprint=FOOTPRINT)
    assert_same(one, build_skim(nodes, surface, sphere, start, tree, footprint=FOOTPRINT))


def test_virtual_goals_cover_the_edge_and_blocked_ones_are_dropped():
    """Goals on −y at the nodes' feet, at most the long side apart; one under an obstacle goes."""
    surface, sphere = make_surface((0.6, 0.3), [("cylinder", 0.3, 0.0, 0.04, 0.1)])
    nodes = grid(surface.size, R_S)
    nodes = nodes[sphere.valid(nodes)]
    sdg = build_skim(nodes, surface, sphere, np.zeros(2), footprint=FOOTPRINT)
    xs = np.sort(sdg.nodes[list(sdg.goal_ids), 0])
    dropped = [xy for xy, _ in sdg.blocked_goals]
    all_x = np.sort(np.concatenate([xs, [x for x, _ in dropped]]))
    long_side = max(FOOTPRINT)
    assert np.all(np.diff(all_x) <= long_side + 1e-9)
    assert all_x[0] <= long_side / 2 + 1e-9 and all_x[-1] >= 0.6 - long_side / 2 - 1e-9
    # every node of the row nearest the edge has a goal within half the long side of its foot
    front = nodes[np.isclose(nodes[:, 1], nodes[:, 1].min())]
    assert all(np.min(np.abs(all_x - x)) <= long_side / 2 + 1e-9 for x in front[:, 0])
    assert dropped and all(abs(x - 0.3) < 0.1 for x, _ in dropped)
    check_skim(sdg, surface, sphere)


def test_goal_stations_take_the_feet_merge_close_ones_and_fill_the_gaps():
    # no feet: evenly spaced, as many as the spacing needs
    assert np.allclose(goal_stations(0.4, np.array([]), 0.1, 0.05), [0.05, 0.15, 0.25, 0.35])
    # feet farther apart than the merge distance each get a goal
    feet = np.array([0.03, 0.09, 0.15, 0.21])
    assert np.allclose(goal_stations(0.24, feet, 0.1, 0.05), feet)
    # a foot within the merge distance of an earlier (nearer) node's goal shares it
    assert np.allclose(goal_stations(0.1, np.array([0.05, 0.08]), 0.1, 0.05), [0.05])
    # one foot in the middle of a long edge: filled to the corners, gaps ≤ spacing
    stations = goal_stations(0.4, np.array([0.2]), 0.1, 0.05)
    assert 0.2 in stations
    assert np.all(np.diff(stations) <= 0.1 + 1e-12)
    assert stations[0] <= 0.05 + 1e-12 and stations[-1] >= 0.35 - 1e-12


def test_a_column_beside_an_allowed_edge_runs_straight_off_it():
    """On a grid the root paths run straight across the edge, one branch per column."""
    surface, sphere = make_surface((0.3, 0.25), [], skim_edges=("-y",))
    nodes = grid(surface.size, 0.06, margin=0.03)
    sdg = build_skim(nodes, surface, sphere, np.zeros(2), footprint=FOOTPRINT)
    columns = np.unique(np.round(nodes[:, 0], 9))
    assert len(sdg.branches) == len(columns)
    for b in sdg.branches:
        xs = sdg.nodes[list(b.node_ids), 0]
        assert np.allclose(xs, xs[0]) and b.goal == b.node_ids[-1]
    check_skim(sdg, surface, sphere)


def test_each_node_joins_the_tree_of_its_nearest_goal():
    """On an open surface every node's tree root is its nearest virtual goal (by path length).

    Nearest along the free edges (``goal_weighted_forest``): every pair within l_max = d_s
    is free here, except goal-goal pairs, which no tree uses."""
    surface, sphere = make_surface((0.5, 0.2), [], skim_edges=("-y",))
    nodes = grid(surface.size, R_S)
    sdg = build_skim(nodes, surface, sphere, np.zeros(2), footprint=FOOTPRINT)
    parent = dict(sdg.edges)
    goals = np.array(sdg.goal_ids)
    points = sdg.nodes
    is_goal = np.isin(np.arange(len(points)), goals)
    length = np.linalg.norm(points[:, None] - points[None, :], axis=2)
    usable = (length <= sphere.diameter + 1e-12) & ~(is_goal[:, None] & is_goal[None, :])
    graph = csr_matrix(np.where(usable, length, 0.0))
    along_edges = dijkstra(graph, directed=False, indices=goals)  # (G, M) path lengths
    for i in sdg.coverage_ids:
        root = root_of(parent, i)
        to_goals = np.sort(along_edges[:, i])
        assert to_goals[1] - to_goals[0] > 0.01  # the nearest goal is clearly the nearest
        assert along_edges[list(goals).index(root), i] == pytest.approx(to_goals[0], abs=1e-9)
    check_skim(sdg, surface, sphere)


def test_last_child_of_a_virtual_goal_pushes_straight_across_the_edge():
    """Into a virtual goal the final branch arrives most nearly along the outward normal."""
    surface, sphere = make_surface((0.3, 0.3), [], skim_edges=("-y",))
    nodes = grid(surface.size, 0.05, margin=0.05)
    sdg = build_skim(nodes, surface, sphere, np.zeros(2), footprint=FOOTPRINT)
    parent = dict(sdg.edges)
    for b in sdg.branches:
        if b.goal is None:
            continue
        into = [c for c, up in sdg.edges if up == b.goal]
        arrive = sdg.nodes[b.goal] - sdg.nodes[into]
        straightness = list(-arrive[:, 1] / np.linalg.norm(arrive, axis=1))  # · outward (0, −1)
        final = [br for br in sdg.branches if br.goal == b.goal][-1]
        assert straightness[into.index(final.node_ids[-2])] == max(straightness)
    assert all(root_of(parent, i) in sdg.goal_ids for i in sdg.coverage_ids)


def test_trees_are_ordered_along_the_edge_from_the_start():
    """Trees follow their goals along the edge, starting at the end nearer the tool."""
    surface, sphere = make_surface((0.8, 0.2), [], skim_edges=("-y",))
    nodes = grid(surface.size, R_S)
    for start, increasing in ((np.array([0.0, 0.0]), True), (np.array([0.8, 0.0]), False)):
        sdg = build_skim(nodes, surface, sphere, start, footprint=FOOTPRINT)
        xs = [sdg.nodes[b.goal, 0] for b in sdg.branches if b.goal is not None]
        assert xs == sorted(xs, reverse=not increasing)


def test_the_sweep_rule_lets_a_push_reach_over_an_allowed_edge_only():
    """Into a node 3 cm from −y the leading face reaches over the edge: fine when −y is open."""
    points = np.array([[0.20, 0.09], [0.20, 0.03], [0.03, 0.15], [0.09, 0.15]])
    child, parent = np.array([0, 3]), np.array([1, 2])  # down towards −y; left towards −x
    closed = keeps_medium_on(points, (0.4, 0.3), FOOTPRINT)
    assert not closed(child, parent).any()
    open_y = keeps_medium_on(points, (0.4, 0.3), FOOTPRINT, ("-y",))
    assert open_y(child, parent).tolist() == [True, False]


def test_the_sweep_rule_holds_on_the_way_into_a_skim_goal_too():
    """An edge into a goal on the open +x edge that runs 35 cm along the closed +y edge
    pushed what it picked up off +y (edges into a goal were exempt from the rule); one
    straight at the goal is fine."""
    points = np.array([[0.255, 0.355], [0.60, 0.385], [0.45, 0.20], [0.60, 0.20]])
    rule = keeps_medium_on(points, (0.6, 0.4), FOOTPRINT, ("+x",))
    assert rule(np.array([0, 2]), np.array([1, 3])).tolist() == [False, True]


@pytest.mark.parametrize("drop", [0.0, 0.06])
def test_the_sweep_rule_counts_what_the_face_picks_up_along_the_whole_edge(drop):
    """A long slanted push up-left beside +y: the part of the leading face beyond the edge
    at its end is fed only by particles picked up along the way, and the contact model
    pushes them off. The same push 6 cm lower loses nothing, and the rule allows it."""
    from wipecli.medium import ParticleState, ToolSamples, apply_tool_path
    from wipecli.medium.particles import Particles

    size = (0.45, 0.35)
    points = np.array([[0.259, 0.296 - drop], [0.093, 0.336 - drop]])
    rule = keeps_medium_on(points, size, FOOTPRINT)
    gx, gy = np.meshgrid(np.linspace(0.0, 0.45, 46), np.linspace(0.0, 0.35, 36))
    spread = Particles.from_positions(np.column_stack([gx.ravel(), gy.ravel()]))
    d = (points[1] - points[0]) / np.linalg.norm(points[1] - points[0])
    yaw = float(np.arctan2(d[1], d[0]) - np.pi / 2.0)  # TCP +y along the motion
    sweep = ToolSamples(x=points[:, 0], y=points[:, 1], yaw=[yaw, yaw], contact=[True, True])
    after, _ = apply_tool_path(spread, sweep, FOOTPRINT, "push", size)
    lost = int((after.state == ParticleState.OFF).sum())
    assert (lost > 0) == (drop == 0.0)
    assert rule(np.array([0]), np.array([1])).tolist() == [lost == 0]


def test_virtual_goals_per_edge_take_the_feet_of_the_nodes_nearest_it():
    nodes = np.array([[0.05, 0.20], [0.20, 0.03], [0.36, 0.15]])  # nearest −x, −y, +x
    goals, edges, _ = virtual_goals((0.4, 0.3), ("-y", "-x", "+x"), 0.10, nodes, merge=0.05)
    on = {e: goals[[k for k, name in enumerate(edges) if name == e]] for e in set(edges)}
    assert any(np.allclose(g, [0.0, 0.20]) for g in on["-x"])
    assert any(np.allclose(g, [0.20, 0.0]) for g in on["-y"])
    assert any(np.allclose(g, [0.4, 0.15]) for g in on["+x"])
    empty = virtual_goals((0.4, 0.3), (), 0.10, nodes, merge=0.05)
    assert empty[0].shape == (0, 2) and empty[1] == [] and len(empty[2]) == 0
