"""The exceptions wipecli raises.

Every failure a user can act on is a :class:`WipeError`. Subclasses carry the
data needed to act on them (file, key path, line, valid names) and format a
message that names them; the CLI prints that message and maps the exception's
``exit_code`` to the process exit code. Backend exceptions (yaml, pydantic,
unified-planning, fcl) are re-raised as one of these with ``from e``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

KeyPath = tuple[str | int, ...]

NOT_REGULAR = "is no regular file (a device, pipe or socket)"
"""What is said of an input path that exists but is no file to read (a pipe would block)."""
IS_FOLDER = "is a folder"
"""What is said of an input path that is a folder."""
NOT_FOUND = "not found"
"""What is said of an input path where nothing is."""


def unreadable(path: Path) -> str | None:
    """Why ``path`` is no file to read — :data:`NOT_FOUND`, :data:`IS_FOLDER` or
    :data:`NOT_REGULAR` — or None when it is a regular file (a symlink to one counts)."""
    if path.is_file():
        return None
    if path.is_dir():
        return IS_FOLDER
    return NOT_REGULAR if path.exists() else NOT_FOUND


def format_key_path(key_path: KeyPath) -> str:
    """Render a key path the way a user reads it: ``media[0].particles.count``."""
    text = ""
    for part in key_path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


def nearest_line(lines: Mapping[KeyPath, int], key_path: KeyPath) -> int | None:
    """The line ``lines`` records for ``key_path``, or for its nearest ancestor that has one."""
    path = tuple(key_path)
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return None


class WipeError(Exception):
    """Root of all wipecli errors. ``exit_code`` is what the CLI exits with."""

    exit_code: int = 2


class InputError(WipeError):
    """Bad input in a file: names the file, the key path, the line and valid choices.

    Args:
        message: What is wrong, in one sentence.
        file: The offending file, if there is one.
        key_path: Where in the file, e.g. ``("media", 0, "surface")``.
        line: 1-based line of the offending key, where the parser knows it.
        valid: For an unknown name, the names that would have been accepted.
    """

    kind = "input"

    def __init__(
        self,
        message: str,
        *,
        file: Path | str | None = None,
        key_path: KeyPath = (),
        line: int | None = None,
        valid: Sequence[str] = (),
    ) -> None:
        self.message = message
        self.file = Path(file) if file is not None else None
        self.key_path = tuple(key_path)
        self.line = line
        self.valid = tuple(valid)
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = []
        if self.file is not None:
            where.append(str(self.file) + (f":{self.line}" if self.line else ""))
        if self.key_path:
            where.append(f"key '{format_key_path(self.key_path)}'")
        text = (", ".join(where) + ": " if where else "") + self.message
        if self.valid:
            text += ("" if text.endswith(".") else ".") + " Valid choices: "
            text += ", ".join(self.valid) + "."
        return text


class TaskFileError(InputError):
    """A task file that cannot be read or is invalid."""


class RobotFileError(InputError):
    """A robot file (``robots/<name>.yaml``) that cannot be read or is invalid."""


class TrajectoryFileError(InputError):
    """A trajectory file that cannot be read or does not match its task."""


class GoalError(InputError):
    """A symbolic goal that does not parse, names unknown things, or cannot be achieved."""


class PlanningError(WipeError):
    """Planning could not produce a result for a well-formed task."""

    exit_code = 1
