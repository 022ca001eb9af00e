"""A collect tree's branches in the order of the shortest moves the tree allows (sdg.sequence)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from test_sdg_collect import check_collect
from test_sdg_scenes import scenes

from wipecli.medium.particles import Particles
from wipecli.sdg import TREES, build_collect, sequence
from wipecli.sdg.graph import Branch, make_sdg
from wipecli.sdg.sequence import interleave, predecessors

# goal 0 at the origin; subtree A (junction 1) on the left, subtree B (junction 4) on the
# right; each subtree's second leaf lies beside the other's junction, and B's last leaf
# beside the goal: post-order goes back and forth, alternating does not
NODES = np.array(
    [[0.0, 0.0], [-0.1, 0.1], [-0.2, 0.1], [0.1, 0.2], [0.1, 0.1], [-0.1, 0.2], [0.05, -0.05]]
)
POST_ORDER = [
    Branch((2, 1)),
    Branch((3, 1, 0), goal=0),
    Branch((5, 4)),
    Branch((6, 4, 0), goal=0),
]
MIXED = ((2, 1), (5, 4), (3, 1, 0), (6, 4, 0))


def two_subtrees():
    kinds = ("goal",) + ("coverage",) * 6
    return make_sdg("collect", NODES, kinds, POST_ORDER)


def moved(sdg, start):
    """The total distance [m] from each branch's end (the start first) to the next's start."""
    ends = [np.asarray(start)] + [sdg.nodes[b.node_ids[-1]] for b in sdg.branches[:-1]]
    starts = [sdg.nodes[b.node_ids[0]] for b in sdg.branches]
    return sum(float(np.linalg.norm(s - e)) for s, e in zip(starts, ends, strict=True))


def test_a_branch_waits_for_those_ending_where_it_sweeps_and_goal_branches_keep_order():
    after = predecessors(POST_ORDER)
    assert after == [set(), {0}, set(), {1, 2}]


def test_branches_of_two_subtrees_alternate_when_that_is_nearer(monkeypatch):
    monkeypatch.setattr(sequence, "TURN_WEIGHT_M_PER_RAD", 0.0)
    sdg = two_subtrees()
    start = NODES[2]
    out = interleave(sdg, start, 0.0)
    # after A's first branch ends at its junction, B's first leaf is the nearest ready
    # start; B's last branch waits for A's, which reaches the goal first
    assert tuple(b.node_ids for b in out.branches) == MIXED
    assert moved(out, start) < moved(sdg, start) - 0.3
    assert [e for b in out.branches for e in b.edges] == list(out.edges)


def test_the_post_order_is_kept_where_nearest_next_moves_more(monkeypatch):
    monkeypatch.setattr(sequence, "TURN_WEIGHT_M_PER_RAD", 0.0)
    # B's second leaf far beyond the goal: after alternating, the last move is long
    nodes = NODES.copy()
    nodes[6] = [0.6, -0.3]
    nodes[3] = [-0.2, 0.2]
    kinds = ("goal",) + ("coverage",) * 6
    sdg = make_sdg("collect", nodes, kinds, POST_ORDER)
    assert interleave(sdg, nodes[2], 0.0) is sdg


def test_insertion_moves_mend_what_nearest_next_gets_wrong(monkeypatch):
    monkeypatch.setattr(sequence, "TURN_WEIGHT_M_PER_RAD", 0.0)
    # two leaves end at junction 1, then a third branch carries their pile to goal 0; the
    # tool starts a little nearer leaf 2, which lies beside the junction: nearest next
    # takes it first (0.19 m) and must then go out to leaf 3 (0.5 m); leaf 3 first
    # (0.21 m) leaves 0.1 m back to leaf 2
    nodes = np.array([[0.0, -0.1], [0.0, 0.0], [0.1, 0.0], [0.5, 0.05], [-0.1, 0.0]])
    kinds = ("goal",) + ("coverage",) * 4
    branches = [Branch((2, 1)), Branch((3, 1)), Branch((4, 1, 0), goal=0)]
    sdg = make_sdg("collect", nodes, kinds, branches)
    start = np.array([0.29, 0.0])
    out = interleave(sdg, start, 0.0)
    assert [b.node_ids for b in out.branches] == [(3, 1), (2, 1), (4, 1, 0)]
    assert moved(out, start) < moved(sdg, start) - 0.3


def test_the_turn_to_a_branch_counts_modulo_a_half_turn():
    # two ready leaves at the same distance from the tool: the one swept along the
    # tool's heading (or against it: the same footprint) wins over a quarter turn
    nodes = np.array([[0.0, 0.0], [0.1, 0.1], [0.1, 0.0], [0.2, 0.1], [0.1, 0.2]])
    kinds = ("goal",) + ("coverage",) * 4
    branches = [Branch((4, 1)), Branch((3, 1)), Branch((2, 1, 0), goal=0)]
    sdg = make_sdg("collect", nodes, kinds, branches)
    start = np.array([0.1, 0.1])
    along_y = interleave(sdg, start, 0.5 * math.pi)  # branch (4, 1) runs along -y
    along_x = interleave(sdg, start, math.pi)  # branch (3, 1) runs along -x
    assert along_y.branches[0].node_ids == (4, 1)
    assert along_x.branches[0].node_ids == (3, 1)


def test_only_collect_is_reordered():
    sdg = two_subtrees()
    for action in ("skim", "absorb"):
        other = make_sdg(action, sdg.nodes, sdg.node_kind, sdg.branches)
        assert interleave(other, NODES[2], 0.0) is other


@settings(max_examples=30, deadline=None)
@given(scenes(), st.sampled_from(TREES), st.floats(-math.pi, math.pi))
def test_interleaving_keeps_every_collect_invariant(scene, tree, heading):
    """Same branches, each after every edge of its subtree; goal branches in order; the
    last ends at the goal; deterministic."""
    surface, sphere, nodes, start = scene
    sdg = build_collect(nodes, surface, sphere, start, tree)
    out = interleave(sdg, start, heading)
    assert sorted(out.branches, key=lambda b: b.node_ids) == sorted(
        sdg.branches, key=lambda b: b.node_ids
    )
    check_collect(out, sphere)
    goals = [b for b in sdg.branches if b.goal is not None]
    assert [b for b in out.branches if b.goal is not None] == goals
    assert interleave(sdg, start, heading).branches == out.branches


def test_the_sweep_order_keeps_the_interleaved_order_unless_post_order_collects_more(
    monkeypatch,
):
    import wipecli.planning.sweep_order as sweep_order

    monkeypatch.setattr(sequence, "TURN_WEIGHT_M_PER_RAD", 0.0)
    sdg = two_subtrees()
    grounded = SimpleNamespace(
        name="collect", tool=SimpleNamespace(area_of_effect=(0.1, 0.07)),
        medium=SimpleNamespace(name="crumbs"),
    )  # fmt: skip
    particles = Particles(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros(3, dtype=np.int8))
    tried: list[tuple] = []
    scores: dict[tuple, float] = {}

    def path(candidate, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        tried.append(tuple(b.node_ids for b in candidate.branches))
        return None

    def replay(grounded, surface, sample, samples, r_s):  # noqa: ANN001, ANN202
        # the reverse root order's candidates collect nothing here
        return SimpleNamespace(performance=scores.get(tried[-1], 0.0))

    monkeypatch.setattr(sweep_order, "replay_action", replay)
    monkeypatch.setattr(sweep_order, "ideal_tool_path", path)
    monkeypatch.setattr(sweep_order, "tool_samples", lambda path, surface: None)
    post = tuple(b.node_ids for b in POST_ORDER)
    mixed = MIXED
    for post_score, chosen in ((0.5, mixed), (0.6, post)):
        tried.clear()
        scores.update({mixed: 0.5, post: post_score})
        out = sweep_order.best_sweep_order(
            sdg, grounded, None, particles, 0.06, -0.5 * math.pi, NODES[2]
        )
        assert tried[:2] == [mixed, post]  # the interleaved first, then its post-order
        assert len(tried) == 4  # and the same two for the reverse root order
        assert tuple(b.node_ids for b in out.branches) == chosen
