"""The PDDL problem generated from a task file (DESIGN §2.2, Sec. 3).

Objects are the task's tools, surfaces and media; the initial state says where
each medium lies and what kind it is, which tool can absorb or push which
medium (from the tools' ``can_absorb`` / ``can_push`` kinds), and that the
hand is free. Everything is emitted in file order, so the same task gives the
same bytes.

Atoms are tuples ``(predicate, arg, ...)``. PDDL is case-insensitive, so the
symbolic stage works on lower-case atoms and maps names back to the task's
spelling with :class:`TaskObjects` for display and for the plan.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from wipecli.errors import GoalError

if TYPE_CHECKING:
    from wipecli.task.schema import TaskSpec

Atom = tuple[str, ...]

#: The PDDL type of each task section's objects, in the order they are declared.
SECTION_TYPES: tuple[tuple[str, str], ...] = (
    ("tools", "tool"),
    ("surfaces", "surface"),
    ("media", "medium"),
)


@dataclass(frozen=True)
class TaskObjects:
    """The task's PDDL objects.

    Attributes:
        names: Every object as spelled in the task file: tools, surfaces, media.
        types: Lower-case name → PDDL type (``tool``, ``surface``, ``medium``).
    """

    names: tuple[str, ...]
    types: Mapping[str, str]

    def spell(self, name: str) -> str:
        """The task's spelling of ``name`` (any case); unknown names are returned unchanged."""
        return self._spelling.get(name.lower(), name)

    def of_type(self, type_name: str) -> tuple[str, ...]:
        """The objects of one PDDL type, in file order and the task's spelling."""
        return tuple(n for n in self.names if self.types[n.lower()] == type_name)

    @property
    def _spelling(self) -> dict[str, str]:
        return {n.lower(): n for n in self.names}


def task_objects(spec: TaskSpec, task_file: Path | None = None) -> TaskObjects:
    """Collect the task's objects and check that they make a valid PDDL problem.

    Raises:
        GoalError: two objects share a name (PDDL ignores case, so ``Sponge``
            and ``sponge`` collide), or a medium lies on an unknown surface.
    """
    names: list[str] = []
    types: dict[str, str] = {}
    where: dict[str, tuple[str, int, str]] = {}
    for section, type_name in SECTION_TYPES:
        for index, item in enumerate(getattr(spec, section)):
            key = item.name.lower()
            if key in where:
                other_section, other_index, other_name = where[key]
                raise GoalError(
                    f"name '{item.name}' is already used by {other_section}[{other_index}] "
                    f"('{other_name}'); the symbolic problem needs every "
                    "tool, surface and medium to have its own name (PDDL ignores case).",
                    file=task_file,
                    key_path=(section, index, "name"),
                )
            where[key] = (section, index, item.name)
            names.append(item.name)
            types[key] = type_name
    surfaces = [s.name for s in spec.surfaces]
    for index, medium in enumerate(spec.media):
        if types.get(medium.surface.lower()) != "surface":
            raise GoalError(
                f"medium '{medium.name}' lies on unknown surface '{medium.surface}'.",
                file=task_file,
                key_path=("media", index, "surface"),
                valid=surfaces,
            )
    return TaskObjects(names=tuple(names), types=types)


def initial_facts(spec: TaskSpec) -> tuple[Atom, ...]:
    """The initial state of the generated problem, lower-case, in a fixed order.

    ``(hand-free)``; per medium ``(on m s)`` and ``(liquid m)`` or
    ``(granular m)``; per tool and medium ``(can-absorb t m)`` and
    ``(can-push t m)`` where the tool's kinds include the medium's.
    """
    facts: list[Atom] = [("hand-free",)]
    for medium in spec.media:
        m = medium.name.lower()
        facts.append(("on", m, medium.surface.lower()))
        facts.append((medium.kind, m))
    for tool in spec.tools:
        t = tool.name.lower()
        for medium in spec.media:
            m = medium.name.lower()
            if medium.kind in tool.can_absorb:
                facts.append(("can-absorb", t, m))
            if medium.kind in tool.can_push:
                facts.append(("can-push", t, m))
    return tuple(facts)


def render_atom(atom: Atom, objects: TaskObjects | None = None) -> str:
    """``("absorbed", "water", "table")`` → ``(absorbed water table)``, in the task's spelling."""
    args = [objects.spell(a) if objects is not None else a for a in atom[1:]]
    return "(" + " ".join([atom[0], *args]) + ")"


def render_goal(atoms: Iterable[Atom], objects: TaskObjects | None = None) -> str:
    """One atom as itself, several as ``(and ...)``."""
    parts = [render_atom(a, objects) for a in atoms]
    return parts[0] if len(parts) == 1 else "(and " + " ".join(parts) + ")"


def problem_pddl(spec: TaskSpec, goal: str, *, domain: str = "wiping") -> str:
    """The PDDL problem for ``spec`` with ``goal`` (a PDDL goal expression, used as given).

    Args:
        spec: The task.
        goal: The goal, e.g. ``(collected breadcrumbs chopping_board)``.
        domain: The name of the domain the problem belongs to.

    Returns:
        The problem text; the same arguments always give the same text.
    """
    spelling = {n.lower(): n for _, n in _typed_names(spec)}
    lines = [
        f"; generated by wipecli from task '{spec.name}'",
        f"(define (problem {spec.name})",
        f"  (:domain {domain})",
        "  (:objects",
        *(f"    {name} - {type_name}" for type_name, name in _typed_names(spec)),
        "  )",
        "  (:init",
        *(
            "    " + render_atom((f[0], *(spelling.get(a, a) for a in f[1:])))
            for f in initial_facts(spec)
        ),
        "  )",
        f"  (:goal {goal})",
        ")",
    ]
    return "\n".join(lines) + "\n"


def _typed_names(spec: TaskSpec) -> list[tuple[str, str]]:
    return [
        (type_name, item.name)
        for section, type_name in SECTION_TYPES
        for item in getattr(spec, section)
    ]
