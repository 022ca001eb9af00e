"""The order a collect SDG's branches are swept in, chosen by simulating it.

Each subtree of the goal brings its pile to the goal from its own side, and the
sweep of a later one passes through the goal and pushes what lies there on, b/2
ahead of the tool (DESIGN §3). So the order matters: a tray collected from the
side of its start ended at 62.8 % in one order and 93.6 % in the other. The
builder's order (:mod:`wipecli.sdg.branches`: around the goal, from the side
nearer the tool) is the first root order, the same cycle the other way round the
second.

Within a root order, the branches of different subtrees may alternate
(:func:`~wipecli.sdg.sequence.interleave`), which shortens the moves between
them. The outcome may change: where subtrees lie close, a branch swept earlier
than in post-order sweeps over what another subtree has piled up, or not yet.
Over the 45 collect plans of ``benchmarks/cartesian.py`` the alternating order
collected more than its post-order in 12 of 88 comparisons, as much in 62 and
less in 14 (by up to 1 pp; more by up to 5 pp). So each root order is a candidate
twice, alternating and in post-order, the alternating first. Each candidate is
executed with the ideal tool pose over the medium (at most
:data:`SAMPLE_PARTICLES` of it, every k-th, so a large surface stays quick) and
the first that collects the most is kept, so the result is deterministic.
"""

from __future__ import annotations

import math

import numpy as np

from wipecli.actions.library import GroundedAction
from wipecli.medium.particles import Particles
from wipecli.outcome.replay import replay_action, tool_samples
from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Branch, Sdg, make_sdg
from wipecli.sdg.sequence import interleave
from wipecli.toolpath.ideal import ideal_tool_path

SAMPLE_PARTICLES = 400
"""Particles the candidate orders are simulated with, at most."""


def subtrees(branches: tuple[Branch, ...]) -> list[tuple[Branch, ...]]:
    """The branches grouped by the subtree of the goal they sweep, in order: each
    group ends with the branch that reaches the goal."""
    groups: list[tuple[Branch, ...]] = []
    current: list[Branch] = []
    for branch in branches:
        current.append(branch)
        if branch.goal is not None:
            groups.append(tuple(current))
            current = []
    if current:
        groups.append(tuple(current))
    return groups


def candidate_orders(count: int) -> list[tuple[int, ...]]:
    """The builder's order of ``count`` subtrees, then the same cycle the other way."""
    forward = tuple(range(count))
    return [forward] if count < 2 else [forward, forward[::-1]]


def best_sweep_order(
    sdg: Sdg,
    grounded: GroundedAction,
    surface: Surface,
    particles: Particles,
    r_s: float,
    initial_yaw: float,
    start_xy: np.ndarray,
) -> Sdg:
    """``sdg`` with its branches in the candidate order whose ideal execution collects
    the most of ``particles``, the first such (see the module docstring).

    Args:
        sdg: A collect SDG (any other is returned as it is).
        grounded: The collect action, its tool and medium.
        surface: The surface it works on.
        particles: The medium the order is simulated over (the caller's: the
            medium as the task gives it).
        r_s: The collision sphere's radius, the collect goal's (Eq. 5).
        initial_yaw: The footprint yaw the tool starts with [rad].
        start_xy: Where the tool starts, surface frame (x, y) [m].
    """
    groups = subtrees(sdg.branches)
    if sdg.action != "collect" or not groups or groups[-1][-1].goal is None:
        return sdg
    heading = initial_yaw + 0.5 * math.pi  # TCP +y along the motion (DESIGN §3)
    candidates: list[Sdg] = []
    for order in candidate_orders(len(groups)):
        post_order = make_sdg(
            sdg.action, sdg.nodes, sdg.node_kind, [b for k in order for b in groups[k]],
            disconnected=sdg.disconnected, long_edges=sdg.long_edges, tree=sdg.tree,
            blocked_goals=sdg.blocked_goals,
        )  # fmt: skip
        interleaved = interleave(post_order, start_xy, heading)
        if interleaved.branches != post_order.branches:
            candidates.append(interleaved)
        candidates.append(post_order)
    if len(candidates) == 1:
        return candidates[0]
    footprint = tuple(float(v) for v in grounded.tool.area_of_effect)
    step = max(1, -(-len(particles.xy) // SAMPLE_PARTICLES))
    sample = Particles(particles.xy0[::step], particles.xy[::step], particles.state[::step])
    best, chosen = -np.inf, candidates[0]
    for candidate in candidates:
        path = ideal_tool_path(
            candidate, surface, footprint, action=grounded.name, medium=grounded.medium.name,
            initial_yaw=initial_yaw,
        )  # fmt: skip
        outcome = replay_action(grounded, surface, sample, tool_samples(path, surface), r_s)
        if outcome.performance > best + 1e-12:
            best, chosen = outcome.performance, candidate
    return chosen
