"""Symbolic goals: parse a PDDL goal expression and check it against the domain and the task.

A goal is a fact such as ``(collected breadcrumbs chopping_board)`` or an
``(and ...)`` of facts. These checks run before unified-planning sees the
goal, so that a typo gets a message naming the bad word and the valid ones
instead of a parser trace.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from wipecli.errors import GoalError, KeyPath
from wipecli.symbolic.plan import GoalSource
from wipecli.symbolic.problem import Atom, TaskObjects, render_atom

if TYPE_CHECKING:
    from wipecli.symbolic.domain import DomainInfo

_TOKEN = re.compile(r"[()]|[^\s()]+")
_UNSUPPORTED = ("not", "or", "imply", "exists", "forall", "when", "=", "preference")

Expr = str | list["Expr"]


@dataclass(frozen=True)
class GoalOrigin:
    """Where a goal came from, so errors about it point there.

    Attributes:
        source: ``--goal``, ``trajectory``, ``problem`` or ``goal``.
        file: The file that holds it (the task file, the ``problem:`` file or the
            trajectory file).
        key_path: The key in that file (``("goal",)``), if any.
        line: The key's line in that file, where known.
    """

    source: GoalSource
    file: Path | None = None
    key_path: KeyPath = ()
    line: int | None = None

    def error(
        self, message: str, valid: tuple[str, ...] = (), line: int | None = None
    ) -> GoalError:
        """A :class:`GoalError` located at this origin."""
        prefix = "--goal: " if self.source == "--goal" else ""
        return GoalError(
            prefix + message,
            file=self.file,
            key_path=self.key_path,
            line=line if line is not None else self.line,
            valid=valid,
        )


def parse_goal(text: str, origin: GoalOrigin) -> tuple[Atom, ...]:
    """Parse a goal into its facts, lower-case, duplicates dropped.

    Raises:
        GoalError: the text is not a fact or an ``(and ...)`` of facts.
    """
    code = "\n".join(line.split(";", 1)[0] for line in text.splitlines())
    tokens = _TOKEN.findall(code)
    if not tokens:
        raise origin.error("the goal is empty; write a fact such as (absorbed water table).")
    if "(" not in tokens and ")" not in tokens:
        raise origin.error(
            f"goal '{text.strip()}' does not parse: a fact is written in parentheses, "
            f"e.g. ({' '.join(tokens)})."
        )
    expr, end = _read(tokens, 0, text, origin)
    if end != len(tokens):
        hint = (
            "there is one ')' too many"
            if tokens[end] == ")"
            else "join several facts with (and ...)"
        )
        raise origin.error(
            f"goal '{text.strip()}' does not parse: unexpected '{tokens[end]}' after the "
            f"goal; {hint}."
        )
    return tuple(dict.fromkeys(_atoms(expr, text, origin)))


def check_goal(
    atoms: tuple[Atom, ...], domain: DomainInfo, objects: TaskObjects, origin: GoalOrigin
) -> tuple[Atom, ...]:
    """Check the goal's predicates, arities, objects and types; returns ``atoms``.

    Raises:
        GoalError: an unknown predicate (valid: the domain's predicates), an
            unknown object (valid: the task's objects), a wrong number of
            objects, or an object of the wrong type (valid: those of the right type).
    """
    for atom in atoms:
        shown = render_atom(atom, objects)
        name, args = atom[0], atom[1:]
        if name not in domain.predicates:
            raise origin.error(
                f"unknown predicate '{name}' in {shown}.", valid=tuple(domain.predicates)
            )
        signature = domain.predicates[name]
        if len(args) != len(signature):
            wanted = ", ".join(signature) if signature else "no objects"
            raise origin.error(
                f"'{name}' takes {len(signature)} object(s) ({wanted}), got {len(args)} in {shown}."
            )
        for position, (arg, wanted_type) in enumerate(zip(args, signature, strict=True), 1):
            actual = objects.types.get(arg)
            if actual is None:
                raise origin.error(
                    f"unknown object '{arg}' in {shown}; the task's objects are its tools, "
                    "surfaces and media.",
                    valid=objects.names,
                )
            if not domain.is_a(actual, wanted_type):
                raise origin.error(
                    f"object {position} of '{name}' must be a {wanted_type}, but "
                    f"'{objects.spell(arg)}' is a {actual}, in {shown}.",
                    valid=tuple(
                        n
                        for n in objects.names
                        if domain.is_a(objects.types[n.lower()], wanted_type)
                    ),
                )
    return atoms


def _read(tokens: list[str], i: int, text: str, origin: GoalOrigin) -> tuple[Expr, int]:
    """The expression starting at token ``i`` and the index after it (no recursion: a
    goal may nest as deep as it likes)."""
    token = tokens[i]
    if token == ")":
        raise origin.error(f"goal '{text.strip()}' does not parse: unexpected ')'.")
    if token != "(":
        return token, i + 1
    open_lists: list[list[Expr]] = [[]]
    i += 1
    while i < len(tokens):
        token = tokens[i]
        i += 1
        if token == "(":
            open_lists.append([])
        elif token == ")":
            closed = open_lists.pop()
            if not open_lists:
                return closed, i
            open_lists[-1].append(closed)
        else:
            open_lists[-1].append(token)
    raise origin.error(f"goal '{text.strip()}' does not parse: a ')' is missing.")


def _atoms(expr: Expr, text: str, origin: GoalOrigin) -> list[Atom]:
    """The facts of ``expr`` from left to right, ``(and ...)`` flattened at any depth."""
    atoms: list[Atom] = []
    pending = [expr]
    while pending:
        atom = _fact(pending.pop(), text, origin)
        if isinstance(atom, list):
            pending.extend(reversed(atom))  # an (and ...): its parts, first one next
        else:
            atoms.append(atom)
    return atoms


def _fact(expr: Expr, text: str, origin: GoalOrigin) -> Atom | list[Expr]:
    """The fact ``expr`` is, or the parts of the ``(and ...)`` it is."""
    if isinstance(expr, str):
        raise origin.error(
            f"goal '{text.strip()}' does not parse: '{expr}' is not in parentheses; "
            "write a fact such as (absorbed water table)."
        )
    if not expr or not isinstance(expr[0], str):
        raise origin.error(
            f"goal '{text.strip()}' does not parse: each fact starts with a predicate name, "
            "as in (absorbed water table)."
        )
    head = expr[0].lower()
    if head == "and":
        if len(expr) == 1:
            raise origin.error("the goal (and) is empty; list the facts to achieve inside it.")
        return list(expr[1:])
    if head in _UNSUPPORTED:
        raise origin.error(
            f"'{head}' is not supported in a goal: give a fact, or (and ...) of facts "
            "(the planner solves plain STRIPS)."
        )
    args = expr[1:]
    for arg in args:
        if not isinstance(arg, str):
            raise origin.error(
                f"goal '{text.strip()}' does not parse: the objects of '{head}' must be names, "
                "not nested expressions."
            )
        if arg.startswith("?"):
            raise origin.error(
                f"goal '{text.strip()}' names variable '{arg}'; a goal names objects of the task."
            )
    return (head, *(a.lower() for a in args))
