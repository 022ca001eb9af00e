"""``trajectory.csv`` (DESIGN §2.4): one row per point, floats bit for bit.

Columns: ``time,<joint names...>,tcp_x,tcp_y,tcp_z,tcp_qx,tcp_qy,tcp_qz,tcp_qw,
contact,segment,action``. The CSV carries less than the YAML file: reading it
gives velocities and accelerations by finite differences of the positions,
segments rebuilt from consecutive runs of equal ``segment``/``action`` (kind and
action only; medium, surface and branch are lost), no refs, and no metadata
(robot, task, goal, seed None; locked positions empty) — the caller fills those
in from the task. ``Trajectory.derived`` names what was not read.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from wipecli.errors import TrajectoryFileError
from wipecli.toolpath.path import SEGMENT_KINDS
from wipecli.trajectory.trajectory import (
    MAX_POSITION,
    MAX_SECONDS,
    Trajectory,
    TrajectoryToolPath,
    finite_differences,
    segments_from_labels,
)

TCP_COLUMNS = ("tcp_x", "tcp_y", "tcp_z", "tcp_qx", "tcp_qy", "tcp_qz", "tcp_qw")
LABEL_COLUMNS = ("contact", "segment", "action")
_NUMBER = re.compile(
    r"[ \t]*[-+]?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|inf|infinity|nan)[ \t]*",
    re.IGNORECASE,
)
"""A cell's number: decimal digits (Python's ``float`` also reads ``1_0`` and digits of
other scripts) or an infinity or NaN, which are refused as not finite."""


def _number(cell: str) -> float:
    """The number a cell holds; ValueError if it holds none."""
    if not _NUMBER.fullmatch(cell):
        raise ValueError(cell)
    return float(cell)


def write_csv(traj: Trajectory) -> str:
    """The trajectory as ``trajectory.csv`` text; tcp cells empty if it has no tool path."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(("time", *traj.joint_names, *TCP_COLUMNS, *LABEL_COLUMNS))
    tool_path = traj.tool_path
    kinds = [""] * len(traj)
    actions = [""] * len(traj)
    for s in traj.segments:
        kinds[s.start : s.end + 1] = [s.kind] * (s.end - s.start + 1)
        if s.kind == "contact":
            actions[s.start : s.end + 1] = [s.action or ""] * (s.end - s.start + 1)
    for i, (t, q) in enumerate(zip(traj.times.tolist(), traj.positions.tolist(), strict=True)):
        if tool_path is None:
            tcp: list[str] = [""] * (len(TCP_COLUMNS) + 1)
        else:
            pose = [*tool_path.xyz[i].tolist(), *tool_path.quat_xyzw[i].tolist()]
            tcp = [*map(repr, pose), "1" if tool_path.contact[i] else "0"]
        writer.writerow((repr(t), *map(repr, q), *tcp, kinds[i], actions[i]))
    return out.getvalue()


def read_csv(path: Path | str) -> Trajectory:
    """Read a ``trajectory.csv``; see the module docstring for what it cannot carry.

    Raises:
        TrajectoryFileError: unreadable file, bad header, or a bad cell; the error
            names the column and the line.
    """
    path = Path(path)
    try:
        # utf-8-sig: a byte-order mark (spreadsheet exports write one) is no part of the header
        with path.open(encoding="utf-8-sig", newline="") as handle:
            # a space after a comma (", ") is no part of the cell
            rows = list(csv.reader(handle, skipinitialspace=True))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise TrajectoryFileError(f"cannot read the CSV file: {e}", file=path) from e

    def fail(message: str, column: str | None, line: int) -> TrajectoryFileError:
        key_path = (column,) if column else ()
        return TrajectoryFileError(message, file=path, key_path=key_path, line=line)

    while rows and not any(cell.strip() for cell in rows[-1]):
        rows.pop()  # blank lines at the end, as editors and exports leave them
    if not rows or not rows[0] or rows[0][0] != "time":
        raise fail("the header must start with 'time'", None, 1)
    header = rows[0]
    optional = TCP_COLUMNS + LABEL_COLUMNS
    # the joints run up to the first of the optional columns, which end the header
    end = next((i for i, c in enumerate(header) if i > 0 and c in optional), len(header))
    names, known = header[1:end], header[end:]
    stray = [c for c in known if c not in optional]
    if stray:
        after = header[end + known.index(stray[0]) - 1]
        raise fail(
            f"unknown column '{stray[0]}' after '{after}': the joints come right after "
            f"'time', and after them only {', '.join(optional)} may follow",
            None,
            1,
        )
    if known != [c for c in optional if c in known] or not names:
        expected = ",".join(("time", "<joint names...>", *TCP_COLUMNS, *LABEL_COLUMNS))
        raise fail(f"unexpected header; expected {expected}", None, 1)
    if len(set(header)) != len(header):
        raise fail("duplicate column names in the header", None, 1)
    if len(rows) < 2:
        raise fail("a trajectory needs at least one point", None, 1)
    column = {name: i for i, name in enumerate(header)}
    numeric = ["time", *names]
    values = np.empty((len(rows) - 1, len(numeric)))
    for r, row in enumerate(rows[1:]):
        line = r + 2
        if len(row) != len(header):
            raise fail(f"has {len(row)} cells, expected {len(header)}", None, line)
        for c, name in enumerate(numeric):
            cell = row[column[name]]
            try:
                values[r, c] = _number(cell)
            except ValueError:
                raise fail(f"expected a number, got {cell!r}", name, line) from None
            if not math.isfinite(values[r, c]):
                raise fail(f"must be finite, got {cell!r}", name, line)
            if c == 0 and not 0.0 <= values[r, c] <= MAX_SECONDS:
                raise fail(f"must be between 0 and {MAX_SECONDS} s, got {cell!r}", name, line)
            if c > 0 and abs(values[r, c]) > MAX_POSITION:
                raise fail(f"must be within ±{MAX_POSITION:g}, got {cell!r}", name, line)
    times = values[:, 0]
    steps = np.flatnonzero(np.diff(times) <= 0.0)
    if len(steps):
        raise fail("time is not after the previous row's; times must increase",
                   "time", int(steps[0]) + 3)  # fmt: skip
    positions = values[:, 1 : 1 + len(names)]
    derived = {"velocities", "accelerations", "metadata"}
    tool_path = _tool_path(rows[1:], column, fail)
    if tool_path is None:
        derived.add("tool_path")
    kinds = [row[column["segment"]] for row in rows[1:]] if "segment" in column else []
    segments = ()
    if any(kinds):
        for r, kind in enumerate(kinds):
            if kind not in SEGMENT_KINDS:
                raise TrajectoryFileError(
                    f"unknown segment kind {kind!r}",
                    file=path, key_path=("segment",), line=r + 2, valid=SEGMENT_KINDS,
                )  # fmt: skip
        actions = [row[column["action"]] or None for row in rows[1:]] if "action" in column else []
        segments = segments_from_labels(kinds, actions or [None] * len(kinds))
    else:
        derived.add("segments")
    velocities, accelerations = finite_differences(positions, times)
    lines = {("joint_names",): 1} | {("segments", i): s.start + 2 for i, s in enumerate(segments)}
    lines |= {("points", i): i + 2 for i in range(len(positions))}  # a point is its row
    return Trajectory(
        robot=None, task=None, goal=None, seed=None,
        joint_names=tuple(names), locked_positions={},
        positions=positions, velocities=velocities, accelerations=accelerations, times=times,
        segments=segments, tool_path=tool_path, derived=frozenset(derived), key_lines=lines,
    )  # fmt: skip


def _tool_path(
    rows: list[list[str]], column: dict[str, int], fail: Callable[..., TrajectoryFileError]
) -> TrajectoryToolPath | None:
    """The tool path of the tcp and contact columns; None if they are absent or all empty."""
    present = [c for c in TCP_COLUMNS if c in column]
    if not present and "contact" in column:
        expected = ",".join((*TCP_COLUMNS, "contact"))
        raise fail(f"a contact column needs the tool path's columns {expected}", "contact", 1)
    if not present or all(not row[column[c]] for row in rows for c in present):
        if "contact" in column and any(row[column["contact"]].strip() for row in rows):
            raise fail("contact flags without the tool path's tcp values", "contact", 1)
        return None
    if len(present) != len(TCP_COLUMNS) or "contact" not in column:
        expected = ",".join((*TCP_COLUMNS, "contact"))
        raise fail(f"the tool path needs all of the columns {expected}", None, 1)
    tcp = np.empty((len(rows), len(TCP_COLUMNS)))
    contact = np.empty(len(rows), dtype=bool)
    for r, row in enumerate(rows):
        for c, name in enumerate(TCP_COLUMNS):
            try:
                tcp[r, c] = _number(row[column[name]])
            except ValueError:
                raise fail(f"expected a number, got {row[column[name]]!r}", name, r + 2) from None
            if not math.isfinite(tcp[r, c]):
                raise fail(f"must be finite, got {row[column[name]]!r}", name, r + 2)
        cell = row[column["contact"]].strip().lower()
        if cell not in ("0", "1", "true", "false"):
            raise fail(f"expected 0 or 1, got {cell!r}", "contact", r + 2)
        contact[r] = cell in ("1", "true")
    norms = np.linalg.norm(tcp[:, 3:], axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > 1e-6)
    if len(bad):
        raise fail("the tcp quaternion is not a unit quaternion", "tcp_qw", int(bad[0]) + 2)
    return TrajectoryToolPath(tcp[:, :3], tcp[:, 3:], contact, np.full((len(tcp), 3), np.nan))
