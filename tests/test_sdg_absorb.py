"""The absorb SDG (Eq. 4): an open tour over all valid nodes, cut only where an obstacle blocks."""

from __future__ import annotations

import time

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from test_sdg_scenes import (
    D_S,
    FOOTPRINT,
    R_S,
    assert_same,
    assert_swept_edges_free,
    grid,
    make_surface,
    scenes,
    walled_scenes,
)

from wipecli.sdg import SDG_BUILDERS, build_absorb
from wipecli.sdg.absorb import two_opt


@settings(max_examples=30, deadline=None)
@given(scenes())
def test_tour_visits_every_valid_node_exactly_once(scene):
    """The branches, concatenated, are a permutation of the nodes; no node is dropped."""
    surface, sphere, nodes, start = scene
    sdg = build_absorb(nodes, surface, sphere, start)
    order = [i for b in sdg.branches for i in b.node_ids]
    assert sorted(order) == list(range(len(nodes)))
    assert sdg.tree is None and sdg.disconnected == ()
    assert set(sdg.node_kind) <= {"coverage"}


@settings(max_examples=30, deadline=None)
@given(st.one_of(scenes(), walled_scenes()))
def test_no_swept_edge_crosses_an_obstacle_and_cuts_are_blocked(scene):
    """Swept edges are free; the tour is cut only where the move is blocked."""
    surface, sphere, nodes, start = scene
    sdg = build_absorb(nodes, surface, sphere, start)
    assert_swept_edges_free(sdg, sphere)
    for one, two in zip(sdg.branches[:-1], sdg.branches[1:], strict=True):
        a, b = sdg.nodes[one.node_ids[-1]], sdg.nodes[two.node_ids[0]]
        assert sphere.edge_blocking(a, b) is not None
    for a, b in sdg.long_edges:
        assert np.linalg.norm(sdg.nodes[a] - sdg.nodes[b]) > D_S
        assert (a, b) in sdg.edges


@settings(max_examples=15, deadline=None)
@given(walled_scenes())
def test_a_wall_cuts_the_tour_into_one_run_per_side(scene):
    """No run crosses a wall taller than the sphere: the tour is cut where it must be."""
    surface, sphere, nodes, start = scene
    wall_y = float(surface.footprints["o0"][:, 1].mean())
    sdg = build_absorb(nodes, surface, sphere, start)
    sides = {bool(sdg.nodes[i][1] < wall_y) for b in sdg.branches for i in b.node_ids}
    assert sides == {bool(y < wall_y) for y in nodes[:, 1]}
    for b in sdg.branches:
        assert len({bool(sdg.nodes[i][1] < wall_y) for i in b.node_ids}) == 1
    assert len(sdg.branches) >= len(sides)


@settings(max_examples=15, deadline=None)
@given(scenes())
def test_absorb_is_deterministic(scene):
    """The same input gives the identical SDG."""
    surface, sphere, nodes, start = scene
    assert_same(
        build_absorb(nodes, surface, sphere, start), build_absorb(nodes, surface, sphere, start)
    )


def test_tour_starts_at_the_node_nearest_the_start():
    surface, sphere = make_surface((0.5, 0.4), [])
    nodes = grid(surface.size, R_S)
    start = np.array([0.49, 0.39])
    sdg = build_absorb(nodes, surface, sphere, start)
    first = sdg.branches[0].node_ids[0]
    assert first == int(np.argmin(np.linalg.norm(nodes - start, axis=1)))
    assert len(sdg.branches) == 1


def test_free_surface_tour_is_short():
    """On an open grid 2-opt leaves a tour close to the K-1 steps lower bound."""
    surface, sphere = make_surface((0.6, 0.5), [])
    nodes = grid(surface.size, 0.05)
    sdg = build_absorb(nodes, surface, sphere, np.zeros(2))
    assert sdg.length_m <= 1.15 * 0.05 * (len(nodes) - 1)


def test_wall_splits_the_tour_into_branches():
    """A wall across the surface forces a lift-off: two branches, none crossing it."""
    obstacles = [("box", 0.4, y, 0.03, 0.3) for y in np.arange(0.0, 0.45, 0.05)]
    surface, sphere = make_surface((0.8, 0.4), obstacles)
    nodes = grid(surface.size, R_S)
    nodes = nodes[sphere.valid(nodes)]
    sdg = build_absorb(nodes, surface, sphere, np.zeros(2))
    assert len(sdg.branches) == 2
    sides = [set(np.sign(sdg.branch_points(b)[:, 0] - 0.4)) for b in sdg.branches]
    assert sides[0] != sides[1] and all(len(s) == 1 for s in sides)
    assert_swept_edges_free(sdg, sphere)


def test_two_opt_removes_a_crossing():
    """An open path with a crossing gets uncrossed."""
    pts = np.array([[0, 0], [1, 1], [1, 0], [2, 1], [2, 0]], dtype=float)
    cost = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    tour = two_opt(cost, np.array([0, 1, 2, 3, 4]))
    assert tour[0] == 0
    length = cost[tour[:-1], tour[1:]].sum()
    assert length < cost[[0, 1, 2, 3], [1, 2, 3, 4]].sum() - 1e-9


def test_absorb_builds_200_nodes_quickly():
    """A loose speed guard (the budget is 50 ms; benchmarks/ holds the figures)."""
    surface, sphere = make_surface((1.0, 0.6), [("cylinder", 0.5, 0.3, 0.1, 0.1)])
    nodes = grid(surface.size, 0.05)
    nodes = nodes[sphere.valid(nodes)][:200]
    build_absorb(nodes, surface, sphere, np.zeros(2))
    t0 = time.perf_counter()
    sdg = SDG_BUILDERS["absorb"](nodes, surface, sphere, np.zeros(2), footprint=FOOTPRINT)
    assert time.perf_counter() - t0 < 0.5
    assert sum(len(b.node_ids) for b in sdg.branches) == len(nodes)
