"""A fast reader for the line layout trajectory files are written in.

The general YAML reader (:func:`wipecli.yaml12.load_yaml`) takes seconds for a
few thousand points. Trajectory files are written as top-level ``key: value``
lines and block sequences of one-line flow items (``  - {positions: [...], ...}``);
this module reads exactly that subset with the YAML 1.2 core scalar rules and
returns the same :class:`~wipecli.yaml12.YamlDocument`. Anything outside the
subset (multi-line flow items, anchors, tags, comments next to quotes, plain
scalars with ``:`` or ``#``, duplicate keys...) raises :class:`NotFlowLayout`, and
the caller falls back to the general reader, which also reports errors exactly.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from typing import Any

from wipecli.errors import KeyPath
from wipecli.yaml12 import YamlDocument, resolve_plain


class NotFlowLayout(Exception):
    """The text uses YAML beyond the fast subset; read it with the general reader."""


_NUMBER = r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
_NUMBER_LIST = re.compile(rf"\[[ \t]*((?:{_NUMBER})(?:[ \t]*,[ \t]*(?:{_NUMBER}))*)?[ \t]*\]")
_SPACE = re.compile(r"[ \t]*")
_KEY = re.compile(r"([A-Za-z_][A-Za-z0-9_]*):(?:[ \t]+|(?=[,}]))")
_PLAIN = re.compile(r"[^\s,\[\]{}#:'\"&*!|>%@`?-][^,\[\]{}#:]*|-(?:[^\s,\[\]{}#:][^,\[\]{}#:]*)?")
_DOUBLE = re.compile(r'"(?:[^"\\]|\\.)*"')
_SINGLE = re.compile(r"'(?:[^']|'')*'")
_TOP = re.compile(r"([A-Za-z_][A-Za-z0-9_]*):(?:[ \t]+(.*))?$")
_ITEM = re.compile(r"([ \t]*)-[ \t]+(.*)$")
_MAX_DEPTH = 32
"""Nesting beyond this is no trajectory file's (they nest three deep): the general reader
reports it."""
_LONGEST_NUMBER = 4300
"""Characters of a number beyond Python's default digit limit for integer conversion:
the general reader reports such a number."""


class _Line:
    """Recursive-descent reader of one line's flow value."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0
        self.depth = 0

    def skip(self) -> None:
        self.pos = _SPACE.match(self.text, self.pos).end()

    def peek(self) -> str:
        return self.text[self.pos] if self.pos < len(self.text) else ""

    def expect(self, char: str) -> None:
        self.skip()
        if self.peek() != char:
            raise NotFlowLayout
        self.pos += 1

    def value(self) -> Any:
        self.skip()
        char = self.peek()
        if char == "[":
            match = _NUMBER_LIST.match(self.text, self.pos)
            if match:
                self.pos = match.end()
                body = match.group(1)
                numbers = body.split(",") if body else []
                if any(len(x) > _LONGEST_NUMBER for x in numbers):
                    raise NotFlowLayout
                return [float(x) for x in numbers]
            return self.nested(self.sequence)
        if char == "{":
            return self.nested(self.mapping)
        return self.scalar()

    def nested(self, collection: Callable[[], Any]) -> Any:
        self.depth += 1
        if self.depth > _MAX_DEPTH:
            raise NotFlowLayout
        value = collection()
        self.depth -= 1
        return value

    def sequence(self) -> list[Any]:
        self.expect("[")
        items: list[Any] = []
        while True:
            self.skip()
            if self.peek() == "]":
                self.pos += 1
                return items
            items.append(self.value())
            self.skip()
            if self.peek() == ",":
                self.pos += 1
            elif self.peek() != "]":
                raise NotFlowLayout

    def mapping(self) -> dict[str, Any]:
        self.expect("{")
        result: dict[str, Any] = {}
        while True:
            self.skip()
            if self.peek() == "}":
                self.pos += 1
                return result
            match = _KEY.match(self.text, self.pos)
            if not match or match.group(1) in result:
                raise NotFlowLayout
            self.pos = match.end()
            self.skip()
            result[match.group(1)] = None if self.peek() in (",", "}") else self.value()
            self.skip()
            if self.peek() == ",":
                self.pos += 1
            elif self.peek() != "}":
                raise NotFlowLayout

    def scalar(self) -> Any:
        for pattern in (_DOUBLE, _SINGLE, _PLAIN):
            match = pattern.match(self.text, self.pos)
            if match:
                break
        else:
            raise NotFlowLayout
        self.pos = match.end()
        token = match.group(0)
        if pattern is _PLAIN:
            try:
                return resolve_plain(token.rstrip())
            except ValueError as e:  # an integer beyond Python's digit limit
                raise NotFlowLayout from e
        if pattern is _SINGLE:
            return token[1:-1].replace("''", "'")
        try:
            return json.loads(token)
        except ValueError as e:  # a YAML-only escape: let the general reader decide
            raise NotFlowLayout from e

    def whole(self) -> Any:
        value = self.value()
        self.skip()
        if self.pos != len(self.text):
            raise NotFlowLayout
        return value


def _strip_comment(line: str) -> str:
    if "#" not in line:
        return line
    if line.lstrip().startswith("#"):
        return ""
    if "'" in line or '"' in line:
        raise NotFlowLayout
    cut = re.search(r"[ \t]#", line)
    if cut is None:
        raise NotFlowLayout
    return line[: cut.start()]


_LIST = r"(\[[^\[\]{}]*\])"
_S = r"[ \t]*"
_MAX_STAMP_DIGITS = 18
"""Digits a ``sec`` or ``nanosec`` may have here (an int64 has 19)."""
_POINT = re.compile(
    rf"\{{{_S}positions:{_S}{_LIST},{_S}velocities:{_S}{_LIST},{_S}accelerations:{_S}{_LIST},"
    rf"{_S}time_from_start:{_S}\{{{_S}sec:{_S}([0-9]+),{_S}nanosec:{_S}([0-9]+){_S}\}}{_S}\}}"
)
_TOOL = re.compile(
    rf"\{{{_S}xyz:{_S}{_LIST},{_S}quat_xyzw:{_S}{_LIST},{_S}contact:{_S}(true|false)"
    rf"(?:,{_S}ref:{_S}(?:{_LIST}|null))?{_S}\}}"
)


def _no_constants(name: str) -> Any:
    raise ValueError(name)  # JSON's NaN/Infinity are plain strings in YAML


class _Items:
    """One-line items in the layout we write; their number lists are decoded in one go."""

    def __init__(self) -> None:
        self.lists: list[str] = []
        self.slots: list[tuple[dict, str]] = []

    def _later(self, item: dict[str, Any], key: str, body: str) -> None:
        item[key] = None
        self.lists.append(body)
        self.slots.append((item, key))

    def match(self, text: str) -> dict[str, Any] | None:
        m = _POINT.fullmatch(text)
        if m is not None:
            item: dict[str, Any] = {}
            for key, body in zip(
                ("positions", "velocities", "accelerations"), m.groups()[:3], strict=True
            ):
                self._later(item, key, body)
            if max(len(m.group(4)), len(m.group(5))) > _MAX_STAMP_DIGITS:
                raise NotFlowLayout  # far beyond a ROS time: the general reader reports it
            item["time_from_start"] = {"sec": int(m.group(4)), "nanosec": int(m.group(5))}
            return item
        m = _TOOL.fullmatch(text)
        if m is not None:
            item = {}
            self._later(item, "xyz", m.group(1))
            self._later(item, "quat_xyzw", m.group(2))
            item["contact"] = m.group(3) == "true"
            if m.group(4) is not None:
                self._later(item, "ref", m.group(4))
            return item
        return None

    def decode(self) -> None:
        """Fill in the number lists: as JSON where they are JSON, else by the flow rules."""
        if not self.lists:
            return
        try:
            values = json.loads("[" + ",".join(self.lists) + "]", parse_constant=_no_constants)
        except ValueError:
            values = [_Line(body).whole() for body in self.lists]
        for (item, key), value in zip(self.slots, values, strict=True):
            item[key] = value


def parse_flow_layout(text: str) -> YamlDocument:
    """Read a document in the one-line-per-item layout; see the module docstring.

    Keys inside a one-line value share its line, so only top-level keys and items
    get an entry in ``lines``; ``YamlDocument.line_of`` finds the rest via them.

    Raises:
        NotFlowLayout: the text is outside the subset (not necessarily invalid YAML).
    """
    data: dict[str, Any] = {}
    lines: dict[KeyPath, int] = {}
    items = _Items()
    block: str | None = None
    indent: str | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).rstrip()
        if not line.strip():
            continue
        item = _ITEM.match(line)
        if item is not None:
            if block is None or (indent is not None and item.group(1) != indent):
                raise NotFlowLayout
            indent = item.group(1)
            lines[(block, len(data[block]))] = number
            value = items.match(item.group(2))
            data[block].append(_Line(item.group(2)).whole() if value is None else value)
            continue
        top = _TOP.match(line)
        if top is None or top.group(1) in data:
            raise NotFlowLayout
        key, rest = top.group(1), top.group(2)
        lines[(key,)] = number
        if rest is None or not rest.strip():
            data[key], block, indent = [], key, None
            continue
        block = None
        data[key] = _Line(rest).whole()
    items.decode()
    for key, value in data.items():
        if value == [] and (key, 0) not in lines and _empty_block(text, key):
            data[key] = None  # ``key:`` with nothing under it is null, not an empty list
    return YamlDocument(data, lines)


def _empty_block(text: str, key: str) -> bool:
    return re.search(rf"^{re.escape(key)}:[ \t]*(?:#.*)?$", text, re.MULTILINE) is not None
