"""Where a trajectory's execution time goes: seconds per segment kind, contact runs,
contact time spent turning the tool in place, and the time between contact runs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from wipecli.toolpath.path import SEGMENT_KINDS
from wipecli.trajectory.trajectory import Trajectory

TURN_STEP_M = 0.002
"""A step in contact that moves the TCP less than this [m] counts as turning the tool in
place (path points in contact are up to 1 cm apart; a turn barely moves the TCP)."""


def owned_interval(times: np.ndarray, start: int, end: int) -> tuple[float, float]:
    """The time [s] from the point before ``start`` to ``end``: points ``start..end`` with
    the motion into the first of them, as a segment counts its own time (the first
    point of a trajectory has none)."""
    return float(times[max(start - 1, 0)]), float(times[end])


@dataclass(frozen=True)
class TimeShares:
    """How a trajectory's duration divides up.

    With the seconds in no segment, the seconds per kind add up to the duration. A
    trajectory without segment labels (another tool's file) tells no kinds: then the
    counts below are None.

    Attributes:
        by_kind_s: Seconds per segment kind (:data:`~wipecli.toolpath.path.SEGMENT_KINDS`),
            each segment counted with the motion into its first point.
        unlabelled_s: Seconds in no segment (a file without segment labels has only these).
        contact_runs: The number of contact segments (one touch-down, sweep and lift-off).
        turning_s: Contact seconds spent turning the tool in place: steps between two
            points of a contact segment that move the TCP less than :data:`TURN_STEP_M`
            (not the motion into its first point, an approach's last descent); None
            without TCP positions.
        between_runs_s: Seconds from each contact segment's last point to the motion into
            the next one's first: the segments between them (retract, transit, approach
            and any base move), so nothing is counted both here and as contact.
    """

    by_kind_s: dict[str, float]
    unlabelled_s: float
    contact_runs: int | None
    turning_s: float | None
    between_runs_s: float | None

    def to_json(self) -> dict[str, Any]:
        return {
            "by_segment_kind_s": dict(self.by_kind_s),
            "unlabelled_s": self.unlabelled_s,
            "contact_runs": self.contact_runs,
            "turning_in_contact_s": self.turning_s,
            "between_contact_runs_s": self.between_runs_s,
        }


def time_shares(trajectory: Trajectory, xyz: np.ndarray | None = None) -> TimeShares:
    """The :class:`TimeShares` of ``trajectory``.

    Args:
        trajectory: The timed trajectory.
        xyz: (P, 3) TCP positions per point [m], for the turning; default the
            trajectory's own tool path (a file may have none: pass forward kinematics').
    """
    t = trajectory.times
    steps = np.diff(t)
    by_kind = dict.fromkeys(SEGMENT_KINDS, 0.0)
    labelled = np.zeros(len(steps), dtype=bool)  # step i runs from point i to i + 1
    if xyz is None and trajectory.tool_path is not None:
        xyz = trajectory.tool_path.xyz
    turning = None if xyz is None else 0.0
    runs, between, last_end = 0, 0.0, None
    for segment in trajectory.segments:
        begin, end = owned_interval(t, segment.start, segment.end)
        by_kind[segment.kind] += end - begin
        first = max(segment.start - 1, 0)
        labelled[first : segment.end] = True
        if segment.kind != "contact":
            continue
        runs += 1
        if xyz is not None:
            moved = np.linalg.norm(np.diff(xyz[segment.start : segment.end + 1], axis=0), axis=1)
            turning += float(steps[segment.start : segment.end][moved < TURN_STEP_M].sum())
        if last_end is not None:
            between += begin - float(t[last_end])
        last_end = segment.end
    told = bool(trajectory.segments)
    return TimeShares(
        by_kind_s=by_kind,
        unlabelled_s=float(steps[~labelled].sum()),
        contact_runs=runs if told else None,
        turning_s=turning if told else None,
        between_runs_s=between if told else None,
    )
