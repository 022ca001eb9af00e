"""The PDDL domain: which file, and what goals and problems need to know about it.

The shipped domain is ``tasks/domain.pddl`` (DESIGN §2.2); a task may name
its own with ``domain:``. unified-planning is imported only when a domain is
actually read, so importing :mod:`wipecli.symbolic` stays cheap.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wipecli.errors import GoalError, KeyPath
from wipecli.resources import data_dir
from wipecli.task.task import named_path


@dataclass(frozen=True)
class DomainInfo:
    """What the symbolic stage needs to know about a parsed domain.

    Attributes:
        name: The domain's name (``wiping``).
        file: The domain file.
        text: Its text.
        predicates: Predicate → its parameters' types, in declaration order.
        parents: Type → its parent type (``None`` at the top).
        actions: The action names, in declaration order.
        added: The predicates some action makes true; the others never change
            or only become false.
        up_domain: The domain as a unified-planning problem without objects.
    """

    name: str
    file: Path
    text: str
    predicates: Mapping[str, tuple[str, ...]]
    parents: Mapping[str, str | None]
    actions: tuple[str, ...]
    added: frozenset[str]
    up_domain: Any

    def is_a(self, type_name: str, wanted: str) -> bool:
        """True if ``type_name`` is ``wanted`` or one of its subtypes."""
        seen: str | None = type_name
        while seen is not None:
            if seen == wanted or wanted == "object":
                return True
            seen = self.parents.get(seen)
        return False


def shipped_domain_file() -> Path:
    """The shipped ``tasks/domain.pddl``."""
    return data_dir("tasks") / "domain.pddl"


def domain_file(relative: str | None, folder: Path) -> tuple[Path, KeyPath]:
    """The domain a task uses and the key that named it (``()`` for the shipped one)."""
    if relative is None:
        return shipped_domain_file(), ()
    return named_path(folder, relative), ("domain",)


def read_text(path: Path, task_file: Path | None, key_path: KeyPath, what: str) -> str:
    """Read a PDDL file the task refers to.

    Raises:
        GoalError: the file does not exist, cannot be read or is not UTF-8 text; the error
            names the task's key.
    """
    try:
        return path.read_text(encoding="utf-8-sig")
    except OSError as e:
        raise GoalError(
            f"cannot read the {what} file {path}: {e.strerror or e}.",
            file=task_file if key_path else path,
            key_path=key_path,
        ) from e
    except UnicodeDecodeError as e:
        raise GoalError(
            f"the {what} file {path} is not UTF-8 text (byte {e.start}: "
            f"{e.object[e.start : e.start + 1]!r}).",
            file=task_file if key_path else path,
            key_path=key_path,
        ) from e


def load_domain(path: Path, task_file: Path | None = None, key_path: KeyPath = ()) -> DomainInfo:
    """Read and parse a PDDL domain.

    Raises:
        GoalError: the file cannot be read or does not parse as a PDDL domain.
    """
    return _parse_domain(path, read_text(path, task_file, key_path, "PDDL domain"))


@functools.lru_cache(maxsize=8)
def _parse_domain(path: Path, text: str) -> DomainInfo:
    # Parsing with pyparsing costs ~0.1 s; the benchmarks plan the same domain
    # many times. The cached value is only ever cloned, never changed.
    from wipecli.symbolic.engine import parse_error, quiet, reader

    try:
        with quiet():
            up_domain = reader().parse_problem_string(text, None)
    except Exception as e:  # pyparsing, SyntaxError and UP's own: any means "does not parse"
        message, line = parse_error(e)
        raise GoalError(f"the PDDL domain does not parse: {message}", file=path, line=line) from e
    return DomainInfo(
        name=up_domain.name,
        file=path,
        text=text,
        predicates={f.name: tuple(p.type.name for p in f.signature) for f in up_domain.fluents},
        parents={
            t.name: (t.father.name if t.father is not None else None) for t in up_domain.user_types
        },
        actions=tuple(a.name for a in up_domain.actions),
        added=frozenset(
            e.fluent.fluent().name
            for a in up_domain.actions
            for e in a.effects
            if not e.value.is_bool_constant() or e.value.bool_constant_value()
        ),
        up_domain=up_domain,
    )
