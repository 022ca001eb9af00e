"""The time-parameterised whole-body trajectory (DESIGN §2.4), as a plain frozen value.

Times are stored as whole nanoseconds (``time_from_start: {sec, nanosec}``), so a
:class:`Trajectory` rounds its times to whole nanoseconds when it is built
(:func:`quantize_times`): what a plan computes from ``Trajectory.times`` is exactly
what a reader of its file gets back.
"""

from __future__ import annotations

import bisect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike

from wipecli.errors import KeyPath, nearest_line
from wipecli.spatial import quat_xyzw_to_matrix
from wipecli.toolpath.path import SEGMENT_KINDS, Segment

NANOSECONDS_PER_SECOND = 1_000_000_000
MAX_SECONDS = 2**31 - 1
"""Latest time [s] of a point: ``time_from_start.sec`` is an int32 in ROS's
builtin_interfaces/Duration."""
MAX_POSITION = 1e4
"""Largest magnitude of a joint position [m or rad] a trajectory may hold: beyond any
pose of a wiping robot (10 km, 1600 turns), and far-off values lose the precision that
forward kinematics and collision checks need."""

DERIVABLE: tuple[str, ...] = ("velocities", "accelerations", "segments", "tool_path", "metadata")
"""What a reader may have computed or left empty because the file did not carry it."""


def split_times(times: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Whole seconds and nanoseconds of times [s], rounded to the nearest nanosecond.

    Returns:
        ``(sec, nanosec)`` as int64 arrays, ``0 <= nanosec < 10**9``.
    """
    ns = np.rint(np.asarray(times, dtype=np.float64) * 1e9).astype(np.int64)
    return np.divmod(ns, NANOSECONDS_PER_SECOND)


def join_times(sec: ArrayLike, nanosec: ArrayLike) -> np.ndarray:
    """Times [s] of ``time_from_start`` fields: ``sec + nanosec / 1e9`` in float64."""
    return np.asarray(sec, dtype=np.int64) + np.asarray(nanosec, dtype=np.int64) / 1e9


def quantize_times(times: ArrayLike) -> np.ndarray:
    """Times [s] rounded to whole nanoseconds, exactly as a trajectory file stores them.

    Idempotent (for times below ~10^6 s): ``quantize_times(quantize_times(t)) ==
    quantize_times(t)`` bit for bit, and ``join_times(*split_times(q)) == q`` for
    quantised ``q``. The timing stage applies it so the plan's own outcome and
    checks use the values as written.
    """
    return join_times(*split_times(times))


def finite_differences(positions: ArrayLike, times: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Velocities and accelerations of sampled positions by finite differences.

    Second-order central differences inside, first-order at the ends
    (``numpy.gradient`` with non-uniform spacing); zeros for a single point.

    Args:
        positions: (P, n) positions [rad or m].
        times: (P,) strictly increasing times [s].

    Returns:
        (P, n) velocities [/s] and (P, n) accelerations [/s²].
    """
    q = np.asarray(positions, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64)
    if len(q) < 2:
        return np.zeros_like(q), np.zeros_like(q)
    velocities = np.gradient(q, t, axis=0)
    return velocities, np.gradient(velocities, t, axis=0)


def segments_from_labels(
    kinds: Sequence[str], actions: Sequence[str | None]
) -> tuple[Segment, ...]:
    """Segments rebuilt from per-point labels: one segment per run of equal (kind, action)."""
    segments: list[Segment] = []
    start = 0
    for i in range(1, len(kinds) + 1):
        if i == len(kinds) or (kinds[i], actions[i]) != (kinds[start], actions[start]):
            segments.append(Segment(kinds[start], start, i - 1, action=actions[start] or None))
            start = i
    return tuple(segments)


def _frozen(value: ArrayLike, dtype: type = np.float64) -> np.ndarray:
    array = np.array(value, dtype=dtype, copy=True)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class TrajectoryToolPath:
    """Per trajectory point: the TCP pose in the world frame, contact, and the SDG point.

    Attributes:
        xyz: (P, 3) TCP positions [m].
        quat_xyzw: (P, 4) TCP orientations, unit quaternions (x, y, z, w).
        contact: (P,) bool, whether the point is in contact (DESIGN §3).
        ref: (P, 3) the SDG point a contact point follows [m]; NaN where absent.
    """

    xyz: np.ndarray
    quat_xyzw: np.ndarray
    contact: np.ndarray
    ref: np.ndarray

    def __post_init__(self) -> None:
        xyz = _frozen(self.xyz).reshape(-1, 3)
        count = len(xyz)
        shapes = {"quat_xyzw": (count, 4), "contact": (count,), "ref": (count, 3)}
        values = {
            "xyz": xyz,
            "quat_xyzw": _frozen(self.quat_xyzw),
            "contact": _frozen(self.contact, bool),
            "ref": _frozen(self.ref),
        }
        for name, shape in shapes.items():
            if values[name].shape != shape:
                raise ValueError(f"tool_path.{name} has shape {values[name].shape}, not {shape}")
        if not (np.isfinite(xyz).all() and np.isfinite(values["quat_xyzw"]).all()):
            raise ValueError("tool_path xyz and quat_xyzw must be finite")
        partial = np.isnan(values["ref"]).any(axis=1) & ~np.isnan(values["ref"]).all(axis=1)
        if partial.any() or np.isinf(values["ref"]).any():
            raise ValueError("a tool_path ref must be three finite numbers or absent (all NaN)")
        for name, value in values.items():
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.xyz)

    def rotations(self) -> np.ndarray:
        """(P, 3, 3) TCP orientations (columns: TCP x, y, z axes) of the quaternions."""
        return quat_xyzw_to_matrix(self.quat_xyzw).reshape(-1, 3, 3)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A whole-body joint trajectory, linear in joint space between points (DESIGN §2.4).

    Arrays are read-only; ``times`` are rounded to whole nanoseconds on construction.

    Attributes:
        robot: Robot name (``robots/<name>.yaml``), or None where the file did not say.
        task: Task name, or None.
        goal: The PDDL goal it was planned for, or None.
        seed: The seed it was planned with, or None.
        joint_names: Names of the configuration's entries (planar base first).
        locked_positions: URDF joints held fixed throughout [rad or m].
        positions: (P, n) positions [rad or m].
        velocities: (P, n) velocities [rad/s or m/s].
        accelerations: (P, n) accelerations [rad/s² or m/s²].
        times: (P,) time from start [s], strictly increasing for a valid trajectory.
        segments: Consecutive labelled index ranges (inclusive); empty if unknown.
        tool_path: Per point TCP pose, contact flag and SDG reference; None if unknown.
        derived: Which of :data:`DERIVABLE` a reader computed or left empty because
            the file lacked them (empty for a planned trajectory).
        key_lines: The line of each key path of the file it was read from (for error
            messages); empty for a planned trajectory.
    """

    robot: str | None
    task: str | None
    goal: str | None
    seed: int | None
    joint_names: tuple[str, ...]
    locked_positions: Mapping[str, float]
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    times: np.ndarray
    segments: tuple[Segment, ...] = ()
    tool_path: TrajectoryToolPath | None = None
    derived: frozenset[str] = field(default_factory=frozenset)
    key_lines: Mapping[KeyPath, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.joint_names)
        if len(set(names)) != len(names):
            raise ValueError(f"joint_names must be unique: {list(names)}")
        positions = _frozen(self.positions)
        shape = (len(positions), len(names))
        if positions.ndim != 2 or positions.shape != shape or not len(positions):
            raise ValueError(f"positions must be (P >= 1, {len(names)}), got {positions.shape}")
        arrays = {
            "positions": positions,
            "velocities": _frozen(self.velocities),
            "accelerations": _frozen(self.accelerations),
        }
        for name, array in arrays.items():
            if array.shape != shape or not np.isfinite(array).all():
                raise ValueError(f"{name} must be finite with shape {shape}, got {array.shape}")
        times = _frozen(quantize_times(self.times))
        if times.shape != shape[:1] or not np.isfinite(times).all():
            raise ValueError(f"times must be finite with shape {shape[:1]}, got {times.shape}")
        if self.tool_path is not None and len(self.tool_path) != shape[0]:
            raise ValueError(f"tool_path has {len(self.tool_path)} entries, not {shape[0]}")
        segments = tuple(self.segments)
        for s in segments:
            if s.kind not in SEGMENT_KINDS or not 0 <= s.start <= s.end < shape[0]:
                raise ValueError(f"invalid segment {s} for {shape[0]} points")
        unknown = set(self.derived) - set(DERIVABLE)
        if unknown:
            raise ValueError(f"unknown derived fields {sorted(unknown)}")
        for name, value in (
            *arrays.items(),
            ("times", times),
            ("joint_names", names),
            ("segments", segments),
            ("derived", frozenset(self.derived)),
            ("locked_positions", MappingProxyType(dict(self.locked_positions))),
            ("key_lines", MappingProxyType(dict(self.key_lines))),
        ):
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.positions)

    def line_of(self, key_path: KeyPath) -> int | None:
        """The line of a key path in the file it was read from (or of its nearest
        ancestor there), where the reader recorded it."""
        return nearest_line(self.key_lines, key_path)

    @property
    def duration(self) -> float:
        """Time from the first point to the last [s]."""
        return float(self.times[-1] - self.times[0])

    def segment_of(self, index: int) -> Segment | None:
        """The segment that holds point ``index``, or None if no segment does."""
        starts = [s.start for s in self.segments]
        k = bisect.bisect_right(starts, index) - 1
        if k >= 0 and self.segments[k].start <= index <= self.segments[k].end:
            return self.segments[k]
        return None

    def contact_ranges(self) -> tuple[tuple[int, int], ...]:
        """Inclusive index ranges of consecutive points in contact.

        From the tool path's contact flags; without a tool path, the ranges of the
        ``contact`` segments.
        """
        if self.tool_path is None:
            return tuple((s.start, s.end) for s in self.segments if s.kind == "contact")
        flags = np.concatenate(([False], self.tool_path.contact, [False])).astype(np.int8)
        edges = np.flatnonzero(np.diff(flags))
        return tuple((int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True))
