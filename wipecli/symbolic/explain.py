"""Why a goal cannot be achieved, in a user's words.

When the planner proves a goal unreachable, "no plan" helps nobody. These
checks look for the usual causes in the initial state: the medium lies on
another surface, no tool's kinds fit the medium, two end states of one medium
are asked for, or a fact nothing can make true.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import TYPE_CHECKING

from wipecli.symbolic.problem import Atom, TaskObjects, render_atom

if TYPE_CHECKING:
    from wipecli.symbolic.domain import DomainInfo
    from wipecli.task.schema import TaskSpec, ToolSpec

#: goal predicate → (the ability it needs, the verb, the tool attribute that grants it).
_NEEDS = {
    "absorbed": ("can-absorb", "absorb", "can_absorb"),
    "collected": ("can-push", "push", "can_push"),
    "skimmed": ("can-push", "push", "can_push"),
}


def unreachable_reasons(
    goal: tuple[Atom, ...],
    init: tuple[Atom, ...],
    spec: TaskSpec,
    objects: TaskObjects,
    domain: DomainInfo,
    present: Collection[str] | None = None,
) -> list[str]:
    """The causes found for ``goal`` being unreachable from ``init`` (may be empty).

    Args:
        goal: The goal's facts, lower-case.
        init: The true initial facts, lower-case.
        spec: The task, for the tools' kinds and the media's kinds.
        objects: The task's objects, for spelling.
        domain: The domain; the wiping checks run only where it has the
            shipped predicates (``on``, ``can-absorb``, ``can-push``).
        present: The lower-case objects of the problem, if not all of the task's.
    """
    facts = set(init)
    reasons: list[str] = []
    wiping = all(p in domain.predicates for p in ("on", "can-absorb", "can-push"))
    tools = [t for t in spec.tools if present is None or t.name.lower() in present]
    for atom in goal:
        name = atom[0]
        if wiping and name in _NEEDS and len(atom) == 3:
            reasons += _wiping_reasons(atom, facts, spec, objects, tools)
        elif name not in domain.added and atom not in facts:
            reasons.append(
                f"nothing makes {render_atom(atom, objects)} true: no action of the domain "
                f"adds '{name}' and the initial state does not state it"
            )
    if wiping:
        reasons += _exclusive_end_states(goal, objects)
    return list(dict.fromkeys(reasons))


def _wiping_reasons(
    atom: Atom, facts: set[Atom], spec: TaskSpec, objects: TaskObjects, tools: list[ToolSpec]
) -> list[str]:
    name, medium, surface = atom
    reasons = []
    on = [f[2] for f in sorted(facts) if f[0] == "on" and f[1] == medium]
    if surface not in on:
        where = "surface " + ", ".join(f"'{objects.spell(s)}'" for s in on) if on else "no surface"
        reasons.append(
            f"medium '{objects.spell(medium)}' is on {where}, not '{objects.spell(surface)}'"
        )
    ability, verb, attribute = _NEEDS[name]
    if not any(f[0] == ability and f[2] == medium for f in facts):
        kind = _kind(medium, spec)
        described = "; ".join(
            f"tool '{t.name}' can {verb} {' and '.join(getattr(t, attribute)) or 'nothing'}"
            for t in tools
        )
        action = {"absorbed": "absorb", "collected": "collect", "skimmed": "skim"}[name]
        reasons.append(
            f"no tool in the task can {verb} '{objects.spell(medium)}'"
            + (f" ({kind})" if kind else "")
            + (f", which {action} needs" if verb != action else "")
            + (f": {described}" if described else "")
        )
    return reasons


def _exclusive_end_states(goal: tuple[Atom, ...], objects: TaskObjects) -> list[str]:
    by_medium: dict[str, list[Atom]] = {}
    for atom in goal:
        if atom[0] in _NEEDS and len(atom) == 3:
            by_medium.setdefault(atom[1], []).append(atom)
    reasons = []
    for medium, atoms in by_medium.items():
        if len({a[0] for a in atoms}) > 1:
            shown = " and ".join(render_atom(a, objects) for a in atoms)
            reasons.append(
                f"{shown} exclude each other: medium '{objects.spell(medium)}' ends up either "
                "absorbed (in the tool), collected (at the goal node) or skimmed (off the "
                "surface), and absorbing or skimming removes it from the surface; ask for one"
            )
    return reasons


def _kind(medium: str, spec: TaskSpec) -> str | None:
    return next((m.kind for m in spec.media if m.name.lower() == medium), None)
