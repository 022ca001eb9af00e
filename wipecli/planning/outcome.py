"""Stage 10 for a plan: replay each action's part of the tool path over its medium."""

from __future__ import annotations

import numpy as np

from wipecli.actions import GroundedAction
from wipecli.medium import Particles
from wipecli.outcome.replay import replay_action, tool_samples
from wipecli.planning.reasoning import Reasoned
from wipecli.planning.result import ActionPlan
from wipecli.sdg.graph import Sdg
from wipecli.toolpath.path import ToolPath


def untouched(grounded: GroundedAction) -> str:
    """The problem of a wiping action whose tool never came into contact."""
    return (
        f"{grounded.name} {grounded.medium.name} on {grounded.surface}: the tool never touches "
        "the surface"
    )


def _no_branch(sdg: Sdg | None) -> str:
    """Why an SDG gave the tool nothing to sweep, if it did not: its goal is blocked, or
    no node connects to a goal."""
    if sdg is None or sdg.branches:
        return ""
    if sdg.blocked_goals:
        (_, obstacle), *_ = sdg.blocked_goals
        return f"; the goal's collision sphere touches '{obstacle}', so no edge reaches it"
    if sdg.disconnected:
        return (
            f"; the SDG has no branch: none of its {len(sdg.disconnected)} nodes connects to "
            "a goal by an edge that is free and keeps the pushed medium on the surface"
        )
    return ""


def below_minimum(performance: float, minimum: float | None) -> str | None:
    """The problem of a performance below the task's ``min_performance``, if it is."""
    if minimum is None or performance >= minimum:
        return None
    digits = 3  # as many as it takes to tell them apart (0.9775 against 0.97750001)
    while digits < 17 and f"{performance:.{digits}f}" == f"{minimum:.{digits}f}":
        digits += 1
    return f"performance {performance:.{digits}f} is below min_performance {minimum:.{digits}f}"


def predict(
    reasoned: Reasoned,
    tool_path: ToolPath,
    ranges: list[tuple[int, int] | None],
    abandoned: list[str] | None = None,
) -> tuple[tuple[ActionPlan, ...], dict[str, Particles], list[str]]:
    """The outcome of every wiping action, in plan order.

    Args:
        reasoned: The reasoned task (initial media, actions).
        tool_path: The TCP path in the world frame (ideal, or FK of a trajectory).
        ranges: Per action the [start, end] samples of ``tool_path`` it executes,
            or None for an action that has no motion at all.
        abandoned: Per action what whole-body resolution abandoned of its nodes and why
            (:meth:`~wipecli.motion.action_motion.ActionMotion.abandon_note`; "" for none);
            None at the Cartesian level.

    Returns:
        The action plans, the final media by name, and the problems that make the
        plan fail (an action that never brings the tool into contact).
    """
    media = dict(reasoned.initial)
    exit_edges = {name: np.full(len(p), -1, dtype=np.int8) for name, p in media.items()}
    actions = []
    problems: list[str] = []
    for k, (action, span) in enumerate(zip(reasoned.actions, ranges, strict=True)):
        g = action.grounded
        name = g.medium.name
        before = media[name]
        start, end = span if span is not None else (0, -1)
        samples = tool_samples(tool_path, action.surface, start, end)
        outcome = replay_action(
            g, action.surface, before, samples, action.sphere.radius, exit_edges[name]
        )
        media[name] = outcome.particles
        exit_edges[name] = np.array(outcome.exit_edges)
        if outcome.contact_samples == 0:
            nodes = action.nodes
            why = f"{len(nodes.valid)} valid of {nodes.generated} coverage nodes"
            if abandoned is not None and abandoned[k]:
                why += f", {abandoned[k]}"
            problems.append(f"{untouched(g)} ({why}{_no_branch(action.sdg)})")
        actions.append(
            ActionPlan(
                g, action.nodes, action.sdg, action.sphere.radius, start, end, before, outcome
            )
        )
    return tuple(actions), media, problems
