"""A joint path: configurations labelled by segment, before timing (DESIGN §1 stage 7 → 8)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from wipecli.toolpath.path import Segment

FREE_STEP = 0.02
"""Largest joint step between points off the surface [rad or m].

Between points the trajectory is linear in joint space and validation checks the
divided differences of the points (DESIGN §2.4, §3). A long straight move stored
as one step would pass those checks while its velocity jumps at both ends; split
into short steps, the time law has to ramp its velocity up and down within the
acceleration limits, as the robot will."""


def straight_fill(q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
    """The points a path off the surface stores strictly between ``q_from`` and ``q_to``:
    the straight move in steps of at most :data:`FREE_STEP` (none when it is one step)."""
    q_from, q_to = np.asarray(q_from, dtype=float), np.asarray(q_to, dtype=float)
    move = q_to - q_from
    # Python's max: on a handful of joints quicker than a numpy reduction, and most
    # moves a path checks are one step
    largest = max(map(abs, move.tolist()), default=0.0)
    n = math.ceil(largest / FREE_STEP - 1e-9)
    if n <= 1:
        return np.empty((0, len(q_from)))
    t = np.arange(1, n) / n
    return q_from + move * t[:, None]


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

        Segments run back to back: the first also owns the start point 0. Off the
        surface (every kind but ``contact``) straight moves are split into steps of
        at most :data:`FREE_STEP`, and so is the step from the move before a contact
        segment onto its first point (the points go to that move: the touch-down).
        """
        if not configurations:
            return
        if kind == "contact" and self._segments and self._segments[-1].kind != "contact":
            self._fill_towards(np.asarray(configurations[0], dtype=float))
            self._segments[-1] = replace(self._segments[-1], end=len(self._q) - 1)
        start = len(self._q) if self._segments else 0
        for i, q in enumerate(configurations):
            q = np.array(q, dtype=float)
            if kind != "contact":
                self._fill_towards(q)
            self._q.append(q)
            ref = refs[i] if refs is not None else None
            self._ref.append(np.full(3, np.nan) if ref is None else np.asarray(ref, dtype=float))
        self._segments.append(Segment(kind, start, len(self._q) - 1, **labels))  # type: ignore[arg-type]

    def arrival(self) -> list[np.ndarray]:
        """The points the path arrives at :attr:`last` by: when the last segment is a
        retract, its points from the one before it (the contact's end); else only
        :attr:`last`."""
        if self._segments and self._segments[-1].kind == "retract" and len(self._q) > 1:
            return [np.array(q) for q in self._q[self._segments[-1].start - 1 :]]
        return [np.array(self._q[-1])]

    def replace_last(self, kind: str, configurations: list[np.ndarray], **labels: object) -> None:
        """Replace the last segment by ``configurations`` as one segment of ``kind``
        (a retract planned again once the move after it is known).

        Raises:
            ValueError: Nothing to replace: no segment, or the last one owns the start point.
        """
        if not self._segments or self._segments[-1].start == 0:
            raise ValueError("only a segment after the first can be replaced")
        start = self._segments.pop().start
        del self._q[start:], self._ref[start:]
        self.add(kind, configurations, **labels)

    def _fill_towards(self, q: np.ndarray) -> None:
        """Points on the straight move from the last point to ``q``, ≤ FREE_STEP apart."""
        for point in straight_fill(self._q[-1], q):
            self._q.append(point)
            self._ref.append(np.full(3, np.nan))

    def build(self) -> JointPath:
        """The joint path; a path of only its start point gets one ``transit`` segment."""
        segments = tuple(self._segments) or (Segment("transit", 0, 0),)
        return JointPath(np.array(self._q), np.array(self._ref), segments)
