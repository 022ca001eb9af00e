"""The content of a ``trajectory.yaml`` (DESIGN §2.4), checked key by key.

Every problem raises :class:`~wipecli.errors.TrajectoryFileError` naming the file,
the key path (``points[12].positions``) and the line.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from wipecli.errors import KeyPath, TrajectoryFileError
from wipecli.toolpath.path import SEGMENT_KINDS, Segment
from wipecli.trajectory.trajectory import (
    MAX_POSITION,
    MAX_SECONDS,
    NANOSECONDS_PER_SECOND,
    Trajectory,
    TrajectoryToolPath,
    finite_differences,
    join_times,
)
from wipecli.yaml12 import YamlDocument

FORMAT = "wipecli-trajectory/1"
TOP_KEYS = (
    "format", "robot", "task", "goal", "seed", "joint_names", "locked_positions",
    "points", "segments", "tool_path", "header",
)  # fmt: skip
POINT_KEYS = ("positions", "velocities", "accelerations", "effort", "time_from_start")
SEGMENT_KEYS = ("kind", "start", "end", "action", "medium", "surface", "branch")
TOOL_PATH_KEYS = ("xyz", "quat_xyzw", "contact", "ref")
HEADER_KEYS = ("seq", "stamp", "frame_id")
"""std_msgs/Header's fields (ROS 1 has seq, ROS 2 not); a header is accepted and not used."""
_NUMERIC = {float, int}


class _Reader:
    """Checks one document; ``fail`` raises the error with file, key path and line."""

    def __init__(self, document: YamlDocument, file: Path) -> None:
        self.document = document
        self.file = file

    def fail(self, message: str, key_path: KeyPath, valid: tuple[str, ...] = ()) -> NoReturn:
        line = self.document.line_of(key_path)
        raise TrajectoryFileError(
            message, file=self.file, key_path=key_path, line=line, valid=valid
        )

    def mapping(self, value: Any, key_path: KeyPath, keys: tuple[str, ...]) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(f"expected a mapping, got {_kind(value)}", key_path)
        for key in value:
            if key not in keys:
                self.fail(f"unknown key '{key}'", key_path + (key,), valid=keys)
        return value

    def list(self, value: Any, key_path: KeyPath) -> list[Any]:
        if not isinstance(value, list):
            self.fail(f"expected a list, got {_kind(value)}", key_path)
        return value

    def text(self, value: Any, key_path: KeyPath) -> str | None:
        if value is not None and not isinstance(value, str):
            self.fail(f"expected a string, got {_kind(value)}", key_path)
        return value

    def integer(
        self,
        value: Any,
        key_path: KeyPath,
        minimum: int | None = None,
        maximum: int | None = None,
    ) -> int:
        if type(value) is not int:
            self.fail(f"expected an integer, got {_kind(value)}", key_path)
        if minimum is not None and value < minimum:
            self.fail(f"must be at least {minimum}, got {_shown(value)}", key_path)
        if maximum is not None and value > maximum:
            self.fail(f"must be at most {maximum}, got {_shown(value)}", key_path)
        return value

    def numbers(self, value: Any, key_path: KeyPath, count: int) -> list[float]:
        if not isinstance(value, list):
            self.fail(f"expected a list of {count} numbers, got {_kind(value)}", key_path)
        if len(value) != count:
            self.fail(f"has {len(value)} values, expected {count}", key_path)
        if not set(map(type, value)) <= _NUMERIC or not all(map(_finite, value)):
            for i, x in enumerate(value):
                if type(x) not in _NUMERIC:
                    self.fail(f"expected a number, got {_kind(x)}", key_path + (i,))
                if not _finite(x):
                    self.fail(f"must be a finite float, got {_shown(x)}", key_path + (i,))
        return value


def _shown(x: float) -> str:
    """``x`` for a message; an integer too long to read by its number of digits."""
    if isinstance(x, int) and abs(x) >= 10**30:
        # str() of a long enough integer raises: count its digits from its bits
        return f"an integer of about {int(abs(x).bit_length() * math.log10(2)) + 1} digits"
    return str(x)


def _finite(x: float) -> bool:
    """Whether ``x`` is finite as a float (an integer too large for one is not)."""
    try:
        return math.isfinite(x)
    except OverflowError:
        return False


def _kind(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return f"{type(value).__name__} {value!r}"


def trajectory_from_document(document: YamlDocument, file: Path) -> Trajectory:
    """The :class:`Trajectory` a parsed trajectory file describes.

    Raises:
        TrajectoryFileError: the content does not follow DESIGN §2.4.
    """
    r = _Reader(document, file)
    if document.data is None:
        r.fail("the file is empty", ())
    data = r.mapping(document.data, (), TOP_KEYS)
    if "format" in data and data["format"] != FORMAT:
        r.fail(f"unknown format {data['format']!r}", ("format",), valid=(FORMAT,))
    if data.get("header") is not None:
        r.mapping(data["header"], ("header",), HEADER_KEYS)
    meta = {key: r.text(data.get(key), (key,)) for key in ("robot", "task", "goal")}
    seed = data.get("seed")
    if seed is not None:
        r.integer(seed, ("seed",), 0)
    if "joint_names" not in data:
        r.fail("missing key 'joint_names'", ())
    names = r.list(data["joint_names"], ("joint_names",))
    for i, name in enumerate(names):
        if not isinstance(name, str) or not name:
            r.fail(f"expected a joint name, got {_kind(name)}", ("joint_names", i))
        if name in names[:i]:
            r.fail(f"duplicate joint name '{name}'", ("joint_names", i))
    locked = _locked(r, data.get("locked_positions"), names)
    positions, velocities, accelerations, times = _points(r, data, len(names))
    derived: set[str] = set()
    if velocities is None or accelerations is None:
        fd_v, fd_a = finite_differences(positions, times)
        for name, value in (("velocities", velocities), ("accelerations", accelerations)):
            if value is None:
                derived.add(name)
        velocities = fd_v if velocities is None else velocities
        accelerations = fd_a if accelerations is None else accelerations
    segments = _segments(r, data.get("segments"), len(positions))
    if data.get("segments") is None:
        derived.add("segments")
    tool_path = _tool_path(r, data.get("tool_path"), len(positions))
    if tool_path is None:
        derived.add("tool_path")
    return Trajectory(
        robot=meta["robot"],
        task=meta["task"],
        goal=meta["goal"],
        seed=seed,
        joint_names=tuple(names),
        locked_positions=locked,
        positions=positions,
        velocities=velocities,
        accelerations=accelerations,
        times=times,
        segments=segments,
        tool_path=tool_path,
        derived=frozenset(derived),
        key_lines=document.lines,
    )


def _locked(r: _Reader, value: Any, names: list[str]) -> dict[str, float]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        r.fail(f"expected a mapping of joint positions, got {_kind(value)}", ("locked_positions",))
    for name, position in value.items():
        key_path = ("locked_positions", name)
        if name in names:
            r.fail(f"'{name}' is in joint_names; it cannot also be locked", key_path)
        r.numbers([position], key_path, 1)
    return {name: float(position) for name, position in value.items()}


def _points(r: _Reader, data: dict, n: int) -> tuple[np.ndarray, ...]:
    if "points" not in data:
        r.fail("missing key 'points'", ())
    points = r.list(data["points"], ("points",))
    if not points:
        r.fail("a trajectory needs at least one point", ("points",))
    first = r.mapping(points[0], ("points", 0), POINT_KEYS)
    has = {key: bool(first.get(key)) for key in ("velocities", "accelerations")}
    rows: dict[str, list] = {"positions": [], "velocities": [], "accelerations": []}
    sec, nanosec = [], []
    for i, point in enumerate(points):
        point = r.mapping(point, ("points", i), POINT_KEYS)
        if "positions" not in point:
            r.fail("missing key 'positions'", ("points", i))
        positions = r.numbers(point["positions"], ("points", i, "positions"), n)
        for j, x in enumerate(positions):
            if abs(x) > MAX_POSITION:
                r.fail(
                    f"must be within ±{MAX_POSITION:g}, got {_shown(x)}",
                    ("points", i, "positions", j),
                )
        rows["positions"].append(positions)
        for key, present in has.items():
            if bool(point.get(key)) != present:
                where = "missing" if present else "given"
                r.fail(f"{where} here but not for points[0]", ("points", i, key))
            if present:
                rows[key].append(r.numbers(point[key], ("points", i, key), n))
        if point.get("effort"):
            r.numbers(point["effort"], ("points", i, "effort"), n)
        s, ns = _time(r, point.get("time_from_start"), ("points", i, "time_from_start"))
        sec.append(s)
        nanosec.append(ns)
    times = join_times(sec, nanosec)
    steps = np.flatnonzero(np.diff(times) <= 0.0)
    if len(steps):
        i = int(steps[0]) + 1
        r.fail(
            f"time_from_start {float(times[i])!r} s is not after the previous point's "
            f"{float(times[i - 1])!r} s; times must be strictly increasing",
            ("points", i, "time_from_start"),
        )
    arrays = {key: np.array(rows[key], dtype=np.float64) if rows[key] else None for key in rows}
    return arrays["positions"], arrays["velocities"], arrays["accelerations"], times


def _time(r: _Reader, value: Any, key_path: KeyPath) -> tuple[int, int]:
    if value is None:
        r.fail("missing key 'time_from_start'", key_path[:-1])
    stamp = r.mapping(value, key_path, ("sec", "nanosec"))
    for key in ("sec", "nanosec"):
        if key not in stamp:
            r.fail(f"missing key '{key}'", key_path)
    nanosec = r.integer(stamp["nanosec"], key_path + ("nanosec",), 0)
    if nanosec >= NANOSECONDS_PER_SECOND:
        r.fail(f"must be below {NANOSECONDS_PER_SECOND}, got {nanosec}", key_path + ("nanosec",))
    return r.integer(stamp["sec"], key_path + ("sec",), 0, MAX_SECONDS), nanosec


def _segments(r: _Reader, value: Any, count: int) -> tuple[Segment, ...]:
    if value is None:
        return ()
    segments: list[Segment] = []
    for i, item in enumerate(r.list(value, ("segments",))):
        key_path: KeyPath = ("segments", i)
        item = r.mapping(item, key_path, SEGMENT_KEYS)
        for key in ("kind", "start", "end"):
            if key not in item:
                r.fail(f"missing key '{key}'", key_path)
        if item["kind"] not in SEGMENT_KINDS:
            r.fail(f"unknown segment kind {item['kind']!r}", key_path + ("kind",), SEGMENT_KINDS)
        start = r.integer(item["start"], key_path + ("start",), 0)
        expected = segments[-1].end + 1 if segments else 0
        if start != expected:
            r.fail(f"starts at {start}, expected {expected} (segments are consecutive)",
                   key_path + ("start",))  # fmt: skip
        end = r.integer(item["end"], key_path + ("end",), start)
        if end >= count:
            r.fail(f"ends at {end}, beyond the last point ({count - 1})", key_path + ("end",))
        labels = {key: r.text(item.get(key), key_path + (key,)) for key in SEGMENT_KEYS[3:6]}
        branch = item.get("branch")
        if branch is not None:
            r.integer(branch, key_path + ("branch",), 0)  # branches count from 0
        segments.append(Segment(item["kind"], start, end, branch=branch, **labels))
    if segments and segments[-1].end != count - 1:
        r.fail(f"segments end at point {segments[-1].end}, not the last point ({count - 1})",
               ("segments", len(segments) - 1, "end"))  # fmt: skip
    return tuple(segments)


def _tool_path(r: _Reader, value: Any, count: int) -> TrajectoryToolPath | None:
    if value is None:
        return None
    entries = r.list(value, ("tool_path",))
    if len(entries) != count:
        r.fail(f"has {len(entries)} entries, expected one per point ({count})", ("tool_path",))
    xyz, quat, contact = [], [], []
    ref = np.full((count, 3), np.nan)
    for i, entry in enumerate(entries):
        key_path: KeyPath = ("tool_path", i)
        entry = r.mapping(entry, key_path, TOOL_PATH_KEYS)
        for key in ("xyz", "quat_xyzw", "contact"):
            if key not in entry:
                r.fail(f"missing key '{key}'", key_path)
        xyz.append(r.numbers(entry["xyz"], key_path + ("xyz",), 3))
        q = r.numbers(entry["quat_xyzw"], key_path + ("quat_xyzw",), 4)
        if abs(math.sqrt(sum(x * x for x in q)) - 1.0) > 1e-6:
            r.fail("is not a unit quaternion", key_path + ("quat_xyzw",))
        quat.append(q)
        if not isinstance(entry["contact"], bool):
            r.fail(
                f"expected true or false, got {_kind(entry['contact'])}", key_path + ("contact",)
            )
        contact.append(entry["contact"])
        if entry.get("ref") is not None:
            ref[i] = r.numbers(entry["ref"], key_path + ("ref",), 3)
    return TrajectoryToolPath(np.array(xyz), np.array(quat), np.array(contact, dtype=bool), ref)
