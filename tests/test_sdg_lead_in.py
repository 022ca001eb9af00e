"""Lead-ins: a pushing branch touches down behind its leaf, as far as a particle there needs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import given, settings
from test_sdg_scenes import FOOTPRINT, R_S, make_surface, scenes

from wipecli import load_task, plan
from wipecli.sdg import build_absorb, build_collect, build_skim
from wipecli.sdg.graph import Branch, make_sdg
from wipecli.sdg.lead_in import MIN_LEAD_IN_M, lead_in_length, with_lead_ins

A, B = FOOTPRINT
LEAD = R_S - B / 2.0
NODES = [(0.3, 0.2), (0.3, 0.1), (0.3, 0.05)]  # swept towards −y: "behind" the leaf is +y


def one_branch(nodes=NODES):
    """A collect SDG of one branch over ``nodes``, the last of them the goal."""
    nodes = np.asarray(nodes, dtype=float)
    kinds = ("coverage",) * (len(nodes) - 1) + ("goal",)
    return make_sdg("collect", nodes, kinds, [Branch(tuple(range(len(nodes))), len(nodes) - 1)])


def behind(leaf, gap, side=0.0):
    """A particle ``gap`` behind the trailing edge of the footprint at ``leaf``."""
    return np.array([[leaf[0] + side, leaf[1] + B / 2.0 + gap]])


def start_of(sdg):
    return sdg.nodes[sdg.branches[0].node_ids[0]]


def test_the_longest_puts_the_trailing_edge_r_s_behind_the_leaf():
    _, sphere = make_surface((0.6, 0.4), [])
    assert np.isclose(lead_in_length(sphere, FOOTPRINT), LEAD)
    assert np.isclose(LEAD + B / 2.0, sphere.radius)


def test_a_particle_behind_the_leaf_gets_a_lead_in_just_long_enough():
    surface, sphere = make_surface((0.6, 0.4), [])
    sdg = with_lead_ins(one_branch(), surface, sphere, FOOTPRINT, behind(NODES[0], 0.015))
    (branch,) = sdg.branches
    start = branch.node_ids[0]
    assert sdg.node_kind[start] == "lead_in" and start == len(sdg.nodes) - 1
    assert branch.node_ids[1:] == (0, 1, 2) and branch.goal == 2
    np.testing.assert_allclose(sdg.nodes[start], (0.3, 0.2 + 0.015))
    assert sdg.edges[0] == (start, 0)
    assert sdg.goal_ids == (2,) and sdg.coverage_ids == (0, 1)
    # the farthest one within r_s decides, up to r_s − b/2
    far = np.vstack([behind(NODES[0], 0.01), behind(NODES[0], LEAD - 1e-4, side=A / 2.0 - 1e-3)])
    sdg = with_lead_ins(one_branch(), surface, sphere, FOOTPRINT, far)
    np.testing.assert_allclose(start_of(sdg), (0.3, 0.2 + LEAD - 1e-4))


def test_no_particle_behind_the_leaf_no_lead_in():
    surface, sphere = make_surface((0.6, 0.4), [])
    plain = one_branch()
    elsewhere = np.vstack([
        behind(NODES[0], -0.01),  # under the footprint at the leaf: swept anyway
        behind(NODES[0], LEAD + 0.005),  # beyond r_s
        behind(NODES[0], 0.01, side=A / 2.0 + 0.005),  # beside the footprint's width
        behind(NODES[0], MIN_LEAD_IN_M / 2.0),  # too close for a lead-in
    ])  # fmt: skip
    assert with_lead_ins(plain, surface, sphere, FOOTPRINT, elsewhere) is plain
    assert with_lead_ins(plain, surface, sphere, FOOTPRINT, np.zeros((0, 2))) is plain


def test_a_lead_in_stops_at_the_surface_bounds():
    """A diagonal branch near the top edge: the particle is on the surface, the lead-in's
    full length would put the TCP beyond it."""
    surface, sphere = make_surface((0.6, 0.312), [])
    leaf, ahead = np.array([0.5, 0.3]), np.array([0.45, 0.25])
    back, side = np.array([1.0, 1.0]) / np.sqrt(2.0), np.array([1.0, -1.0]) / np.sqrt(2.0)
    particle = leaf + (B / 2.0 + 0.02) * back + 0.04 * side
    assert particle[1] < 0.312 < (leaf + 0.02 * back)[1]
    sdg = with_lead_ins(one_branch([leaf, ahead]), surface, sphere, FOOTPRINT, particle[None])
    np.testing.assert_allclose(start_of(sdg), leaf + (0.012 * np.sqrt(2.0)) * back)


def test_a_lead_in_stops_where_its_swept_sphere_would_touch_an_obstacle():
    # a tall box whose near face is 1 cm further than the leaf's sphere reaches: part fits
    face = 0.2 + R_S + 0.01
    surface, sphere = make_surface((0.6, 0.4), [("box", 0.3, face + 0.03, 0.03, 0.2)])
    sdg = with_lead_ins(one_branch(), surface, sphere, FOOTPRINT, behind(NODES[0], LEAD - 1e-3))
    gained = start_of(sdg)[1] - 0.2
    assert 0.01 - LEAD / 2**6 <= gained <= 0.01
    assert sphere.edge_blocking(start_of(sdg), sdg.nodes[0]) is None
    # with the face closer than the shortest lead-in, none
    close = 0.2 + R_S + MIN_LEAD_IN_M / 2
    surface, sphere = make_surface((0.6, 0.4), [("box", 0.3, close + 0.03, 0.03, 0.2)])
    plain = one_branch()
    assert with_lead_ins(plain, surface, sphere, FOOTPRINT, behind(NODES[0], 0.02)) is plain


@settings(max_examples=25, deadline=None)
@given(scenes())
def test_lead_ins_start_branches_and_change_nothing_else(scene):
    surface, sphere, nodes, start = scene
    particles = np.random.default_rng(0).uniform((0.0, 0.0), surface.size, (300, 2))
    for build in (build_collect, build_skim):
        plain = build(nodes, surface, sphere, start, footprint=FOOTPRINT)
        sdg = with_lead_ins(plain, surface, sphere, FOOTPRINT, particles)
        leads = [i for i, kind in enumerate(sdg.node_kind) if kind == "lead_in"]
        firsts = [b.node_ids[0] for b in sdg.branches]
        assert set(leads) <= set(firsts) and len(firsts) == len(set(firsts))
        for branch in sdg.branches:
            ids = branch.node_ids
            if sdg.node_kind[ids[0]] != "lead_in":
                continue
            a, leaf, b = sdg.nodes[ids[0]], sdg.nodes[ids[1]], sdg.nodes[ids[2]]
            back, ahead = a - leaf, b - leaf
            assert MIN_LEAD_IN_M - 1e-12 <= np.linalg.norm(back) <= LEAD + 1e-12
            # straight on into the first edge
            assert np.isclose(back[0] * ahead[1] - back[1] * ahead[0], 0.0, atol=1e-12)
            assert np.dot(back, ahead) < 0.0
            assert np.all(a >= -1e-12) and np.all(a <= np.asarray(surface.size) + 1e-12)
            assert sphere.edge_blocking(a, leaf) is None
        # the rest of the graph is the graph without lead-ins
        assert sdg.nodes[: len(plain.nodes)].tolist() == plain.nodes.tolist()
        trimmed = [b.node_ids[1:] if b.node_ids[0] in leads else b.node_ids for b in sdg.branches]
        assert trimmed == [b.node_ids for b in plain.branches]
        assert [b.goal for b in sdg.branches] == [b.goal for b in plain.branches]


def test_absorb_tours_get_none():
    surface, sphere = make_surface((0.6, 0.4), [])
    tour = build_absorb(np.array(NODES), surface, sphere, np.zeros(2), footprint=FOOTPRINT)
    assert with_lead_ins(tour, surface, sphere, FOOTPRINT, behind(NODES[0], 0.01)) is tour


def test_a_plans_contact_runs_start_at_their_lead_ins():
    """Through the pipeline: the chopping board's collect (KDE, seed 0) gets lead-ins, and
    each branch that has one touches down there, on the surface."""
    task = load_task(Path(__file__).resolve().parents[1] / "tasks" / "chopping_board.yaml")
    result = plan(task.with_strategy("kde").with_seed(0), cartesian=True)
    (action,) = result.actions
    sdg, surface = action.sdg, result.scene.surfaces[action.grounded.surface]
    led = [k for k, b in enumerate(sdg.branches) if sdg.node_kind[b.node_ids[0]] == "lead_in"]
    assert led
    contact = [s for s in result.tool_path.segments if s.kind == "contact"]
    assert len(contact) == len(sdg.branches)
    for k in led:
        start = surface.to_surface(result.tool_path.positions[contact[k].start])[0]
        np.testing.assert_allclose(start[:2], sdg.nodes[sdg.branches[k].node_ids[0]], atol=1e-9)
        assert abs(start[2]) < 1e-9
