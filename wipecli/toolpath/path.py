"""A tool path: TCP poses in the world frame, labelled by segment."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SEGMENT_KINDS: tuple[str, ...] = ("base", "approach", "contact", "retract", "transit")


@dataclass(frozen=True)
class Segment:
    """A run of tool-path samples [start, end] (inclusive) of one kind (DESIGN §2.4)."""

    kind: str
    start: int
    end: int
    action: str | None = None
    medium: str | None = None
    surface: str | None = None
    branch: int | None = None


@dataclass(frozen=True)
class ToolPath:
    """TCP poses along a plan (world frame).

    Attributes:
        positions: (S, 3) TCP positions [m].
        rotations: (S, 3, 3) TCP orientations (columns: TCP x, y, z axes).
        ref: (S, 3) the SDG point a contact sample follows [m]; NaN outside contact.
        segments: Consecutive segments covering every sample.
    """

    positions: np.ndarray
    rotations: np.ndarray
    ref: np.ndarray
    segments: tuple[Segment, ...]

    def __post_init__(self) -> None:
        for array in (self.positions, self.rotations, self.ref):
            array.setflags(write=False)

    def __len__(self) -> int:
        return len(self.positions)


def concatenate(paths: list[ToolPath]) -> ToolPath:
    """One tool path of several, in order; segment indices are shifted accordingly."""
    segments: list[Segment] = []
    offset = 0
    for path in paths:
        for s in path.segments:
            segments.append(
                Segment(
                    s.kind,
                    s.start + offset,
                    s.end + offset,
                    s.action,
                    s.medium,
                    s.surface,
                    s.branch,
                )
            )
        offset += len(path)
    if not paths:
        empty = np.zeros((0, 3))
        return ToolPath(empty, np.zeros((0, 3, 3)), empty.copy(), ())
    return ToolPath(
        np.concatenate([p.positions for p in paths]),
        np.concatenate([p.rotations for p in paths]),
        np.concatenate([p.ref for p in paths]),
        tuple(segments),
    )
