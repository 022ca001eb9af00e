"""YAML read with YAML 1.2 (core schema) scalar rules, keeping the line of every key.

PyYAML implements YAML 1.1: it reads ``1e-3`` as a string and ``on``/``no``
as booleans. Task files are read with the 1.2 core schema instead: only
``true``/``false`` are booleans, ``null``/``~``/empty are null, and any
decimal or exponent number is a number. Duplicate keys are an error rather
than a silent overwrite.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml

from wipecli.errors import InputError, KeyPath, TaskFileError, nearest_line

_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")
_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)

_TAG_BOOL = "tag:yaml.org,2002:bool"
_TAG_NULL = "tag:yaml.org,2002:null"
_TAG_INT = "tag:yaml.org,2002:int"
_TAG_FLOAT = "tag:yaml.org,2002:float"


class _Loader(yaml.SafeLoader):
    """SafeLoader whose implicit scalar resolution follows the YAML 1.2 core schema."""

    yaml_implicit_resolvers: dict = {}


for _tag, _pattern, _first in (
    (_TAG_BOOL, _BOOL, "tTfF"),
    (_TAG_NULL, _NULL, ["~", "n", "N", ""]),
    (_TAG_INT, _INT, "-+0123456789"),
    (_TAG_FLOAT, _FLOAT, "-+.0123456789"),
):
    _Loader.add_implicit_resolver(_tag, _pattern, list(_first))


def _convert(value: str, tag: str) -> Any:
    """The value of a scalar whose tag is resolved."""
    if tag == _TAG_BOOL:
        return value.lower() == "true"
    if tag == _TAG_NULL:
        return None
    if tag == _TAG_INT:
        if value.startswith("0o"):
            return int(value[2:], 8)
        if value.startswith("0x"):
            return int(value[2:], 16)
        return int(value)
    if tag == _TAG_FLOAT:
        lowered = value.lower()
        if lowered.endswith(".inf"):
            return -math.inf if lowered.startswith("-") else math.inf
        if lowered == ".nan":
            return math.nan
        return float(value)
    return value


def resolve_plain(text: str) -> Any:
    """A plain (unquoted, untagged) scalar's value by the YAML 1.2 core schema."""
    for tag, pattern in (
        (_TAG_NULL, _NULL),
        (_TAG_BOOL, _BOOL),
        (_TAG_INT, _INT),
        (_TAG_FLOAT, _FLOAT),
    ):
        if pattern.match(text):
            return _convert(text, tag)
    return text


def _scalar(node: yaml.ScalarNode) -> Any:
    return _convert(node.value, node.tag)


class YamlDocument:
    """A parsed YAML document and the 1-based line of each key path in it."""

    def __init__(self, data: Any, lines: dict[KeyPath, int]) -> None:
        self.data = data
        self.lines = lines

    def line_of(self, key_path: KeyPath) -> int | None:
        """The line of ``key_path``, or of its nearest ancestor that has one."""
        return nearest_line(self.lines, key_path)


ALIAS_ALLOWANCE = 100_000
"""Values a document may hold beyond one per character of its text: YAML aliases repeat
what they point at, and nested ones (a "billion laughs" file) would expand without end."""


_TOO_DEEP = "the document nests its lists and mappings too deeply to read"


class _Builder:
    """Builds the Python value of a node tree, noting each key path's line.

    It refuses a document that expands to more than ``left`` values (aliases repeat
    what they point at) and an alias inside the collection it names (which would hold
    itself): ``open`` holds the collections being built.
    """

    def __init__(self, file: Path, error: type[InputError], left: int) -> None:
        self.file = file
        self.error = error
        self.left = left
        self.lines: dict[KeyPath, int] = {}
        self.open: set[int] = set()

    def _fail(self, message: str, path: KeyPath, node: yaml.Node) -> InputError:
        return self.error(message, file=self.file, key_path=path, line=node.start_mark.line + 1)

    def build(self, node: yaml.Node, path: KeyPath) -> Any:
        self.left -= 1
        if self.left < 0:
            raise self._fail(
                "the document expands to more values than its text holds and "
                f"{ALIAS_ALLOWANCE} more: its aliases (*name) repeat too much; write the "
                "values out",
                path,
                node,
            )
        if isinstance(node, yaml.MappingNode | yaml.SequenceNode):
            if id(node) in self.open:
                raise self._fail(
                    "an alias (*name) inside the value it names: the value would hold itself",
                    path,
                    node,
                )
            self.open.add(id(node))
            try:
                return self._collection(node, path)
            finally:
                self.open.discard(id(node))
        if node.tag not in (_TAG_BOOL, _TAG_NULL, _TAG_INT, _TAG_FLOAT, "tag:yaml.org,2002:str"):
            raise self._fail(f"unsupported YAML tag '{node.tag}'", path, node)
        try:
            return _scalar(node)
        except ValueError as e:  # an integer beyond Python's digit limit for conversion
            raise self._fail(
                f"the number is too long to read ({len(node.value)} characters)", path, node
            ) from e

    def _collection(self, node: yaml.MappingNode | yaml.SequenceNode, path: KeyPath) -> Any:
        """The dict or list of a mapping or sequence node, its keys' lines noted."""
        if isinstance(node, yaml.MappingNode):
            result: dict[Any, Any] = {}
            for key_node, value_node in node.value:
                key = self.build(key_node, path)
                if not isinstance(key, str | int | float | bool) or key is None:
                    raise self._fail("a mapping key must be a plain scalar", path, key_node)
                key = str(key) if not isinstance(key, str) else key
                if key in result:
                    raise self._fail(f"duplicate key '{key}'", path + (key,), key_node)
                self.lines[path + (key,)] = key_node.start_mark.line + 1
                result[key] = self.build(value_node, path + (key,))
            return result
        items = []
        for index, item in enumerate(node.value):
            self.lines[path + (index,)] = item.start_mark.line + 1
            items.append(self.build(item, path + (index,)))
        return items


_LINE_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")
"""What YAML counts as a line break."""


def load_yaml(path: Path, error: type[InputError] = TaskFileError) -> YamlDocument:
    """Read ``path`` with YAML 1.2 scalar rules.

    Args:
        path: The file to read.
        error: The :class:`InputError` subclass to raise (robot and trajectory
            files pass their own).

    Raises:
        TaskFileError: (or ``error``) the file is unreadable, is not valid YAML,
            has duplicate keys or unsupported tags, or its aliases expand it beyond
            :data:`ALIAS_ALLOWANCE` values more than its text has characters.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise error(f"cannot read the file: {e}", file=path) from e
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as e:  # the reader refuses control characters up front
        line = len(_LINE_BREAK.findall(text, 0, e.position)) + 1
        raise error(
            f"malformed YAML: character #x{e.character:04x} is not allowed (a control "
            "character, or one YAML excludes)",
            file=path,
            line=line,
        ) from e
    try:
        node = loader.get_single_node()
    except RecursionError as e:  # PyYAML composes nested collections recursively
        raise error(_TOO_DEEP, file=path) from e
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = e.problem or e.context or "malformed YAML"
        raise error(f"malformed YAML: {problem}", file=path, line=line) from e
    except yaml.YAMLError as e:
        raise error(f"malformed YAML: {e}", file=path) from e
    finally:
        loader.dispose()
    if node is None:
        return YamlDocument(None, {})
    builder = _Builder(Path(path), error, len(text) + ALIAS_ALLOWANCE)
    try:
        data = builder.build(node, ())
    except RecursionError as e:
        raise error(_TOO_DEEP, file=path) from e
    return YamlDocument(data, builder.lines)
