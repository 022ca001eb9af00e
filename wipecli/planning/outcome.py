"""Stage 10 for a plan: replay each action's part of the tool path over its medium."""

from __future__ import annotations

import numpy as np

from wipecli.medium import Particles
from wipecli.outcome.replay import replay_action, tool_samples
from wipecli.planning.reasoning import Reasoned
from wipecli.planning.result import ActionPlan
from wipecli.toolpath.path import ToolPath


def predict(
    reasoned: Reasoned, tool_path: ToolPath, ranges: list[tuple[int, int] | None]
) -> tuple[tuple[ActionPlan, ...], dict[str, Particles], list[str]]:
    """The outcome of every wiping action, in plan order.

    Args:
        reasoned: The reasoned task (initial media, actions).
        tool_path: The TCP path in the world frame (ideal, or FK of a trajectory).
        ranges: Per action the [start, end] samples of ``tool_path`` it executes,
            or None for an action that has no motion at all.

    Returns:
        The action plans, the final media by name, and the problems that make the
        plan fail (an action that never brings the tool into contact).
    """
    media = dict(reasoned.initial)
    exit_edges = {name: np.full(len(p), -1, dtype=np.int8) for name, p in media.items()}
    actions = []
    problems: list[str] = []
    for action, span in zip(reasoned.actions, ranges, strict=True):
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
            problems.append(
                f"{g.name} {name} on {action.surface.name}: the tool never touches the surface "
                f"({len(action.nodes.valid)} valid of {action.nodes.generated} coverage nodes)"
            )
        actions.append(
            ActionPlan(
                g, action.nodes, action.sdg, action.sphere.radius, start, end, before, outcome
            )
        )
    return tuple(actions), media, problems
