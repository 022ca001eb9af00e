"""Which of several shortest plans to return: the tie-break that makes plans deterministic.

A goal often has many shortest plans (which capable tool, which wipe first).
The planner's pick among them depends on Python's set order, so the stage
fixes its own preference, step by step (see
:func:`wipecli.symbolic.engine.shortest_plan`):

1. steps that serve the goal's facts in the order the goal lists them — a
   wiping step by the fact it achieves, a ``grasp`` by the first fact its tool
   can achieve (from the initial ``can-absorb`` / ``can-push`` facts);
2. then the domain's action order (``grasp``, ``release``, ``absorb``, ...);
3. then the task's object order, so the first capable tool in the file wins;
4. then the names, so the order is total.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from wipecli.symbolic.problem import Atom, TaskObjects

if TYPE_CHECKING:
    from wipecli.symbolic.domain import DomainInfo
    from wipecli.symbolic.engine import Step

#: wiping action → (the goal predicate it makes true, the ability it needs).
_WIPES = {
    "absorb": ("absorbed", "can-absorb"),
    "collect": ("collected", "can-push"),
    "skim": ("skimmed", "can-push"),
}
_NEEDS = dict(_WIPES.values())


def step_order(
    goal: tuple[Atom, ...], init: tuple[Atom, ...], domain: DomainInfo, objects: TaskObjects
) -> Callable[[Step], tuple[Any, ...]]:
    """A sort key for steps ``(action, (object, ...))``, lower-case: smaller is preferred.

    Args:
        goal: The goal's facts, lower-case, in the order written.
        init: The true initial facts, lower-case.
        domain: The domain, for its action order.
        objects: The task's objects, for their file order.
    """
    last = len(goal)
    goal_rank = {atom: i for i, atom in enumerate(goal)}
    facts = set(init)
    tool_rank: dict[str, int] = {}
    for i, atom in enumerate(goal):
        ability = _NEEDS.get(atom[0])
        for tool in objects.of_type("tool"):
            if ability and len(atom) == 3 and (ability, tool.lower(), atom[1]) in facts:
                tool_rank.setdefault(tool.lower(), i)
    action_rank = {name: i for i, name in enumerate(domain.actions)}
    object_rank = {name.lower(): i for i, name in enumerate(objects.names)}

    def key(step: Step) -> tuple[Any, ...]:
        name, args = step
        if name in _WIPES and len(args) == 3:
            rank = goal_rank.get((_WIPES[name][0], *args[1:]), last)
        elif name == "grasp" and len(args) == 1:
            rank = tool_rank.get(args[0], last)
        else:
            rank = last
        return (
            rank,
            action_rank.get(name, len(action_rank)),
            tuple(object_rank.get(a, len(object_rank)) for a in args),
            step,
        )

    return key
