"""A joint path: configurations labelled by segment, before timing (DESIGN §1 stage 7 → 8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wipecli.toolpath.path import Segment


@dataclass(frozen=True)
class JointPath:
    """Configurations of the robot along a plan, linear in joint space between them.

    Attributes:
        positions: (P, n) configurations over the robot's joint names [m, rad].
        ref: (P, 3) the SDG point (world) a contact point follows; NaN elsewhere.
        segments: Consecutive segments covering every point (DESIGN §2.4 kinds).
    """

    positions: np.ndarray
    ref: np.ndarray
    segments: tuple[Segment, ...]

    def __post_init__(self) -> None:
        self.positions.setflags(write=False)
        self.ref.setflags(write=False)

    def __len__(self) -> int:
        return len(self.positions)


class JointPathBuilder:
    """Appends runs of configurations as labelled segments."""

    def __init__(self, q_start: np.ndarray) -> None:
        self._q: list[np.ndarray] = [np.array(q_start, dtype=float)]
        self._ref: list[np.ndarray] = [np.full(3, np.nan)]
        self._segments: list[Segment] = []

    @property
    def last(self) -> np.ndarray:
        """The configuration the path ends at so far."""
        return self._q[-1]

    def add(
        self,
        kind: str,
        configurations: list[np.ndarray],
        refs: list[np.ndarray] | None = None,
        **labels: object,
    ) -> None:
        """Append ``configurations`` as one segment of ``kind`` (labels: action, medium, ...).

        Segments run back to back: the first also owns the start point 0.
        """
        if not configurations:
            return
        start = len(self._q) if self._segments else 0
        for i, q in enumerate(configurations):
            self._q.append(np.array(q, dtype=float))
            ref = refs[i] if refs is not None else None
            self._ref.append(np.full(3, np.nan) if ref is None else np.asarray(ref, dtype=float))
        self._segments.append(Segment(kind, start, len(self._q) - 1, **labels))  # type: ignore[arg-type]

    def build(self) -> JointPath:
        """The joint path; a path of only its start point gets one ``transit`` segment."""
        segments = tuple(self._segments) or (Segment("transit", 0, 0),)
        return JointPath(np.array(self._q), np.array(self._ref), segments)
