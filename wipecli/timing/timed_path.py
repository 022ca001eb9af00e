"""The timed joint path (stage 8's output) and the limit check validation reuses.

A :class:`TimedPath` holds, for each input waypoint, its time from start [s], its
stored velocity and its stored acceleration. Between waypoints the trajectory is
linear in joint space (DESIGN §2.4), so the quantities that count are the
*divided differences* of the positions:

- first divided difference on segment ``i`` (waypoints ``i`` → ``i + 1``):
  ``v_i = (q[i+1] − q[i]) / (t[i+1] − t[i])``;
- second divided difference at waypoint ``i``: the first differences differenced over
  the segments' mid-times, ``(v_i − v_{i−1}) / ((Δt_{i−1} + Δt_i) / 2)``; at the two
  ends the path is at rest, so the first and last points use a zero velocity at
  ``t[0]`` and ``t[-1]``: ``2 v_0 / Δt_0`` and ``−2 v_{P−2} / Δt_{P−2}``.

The stored velocities are the central differences (zero at both ends) and the stored
accelerations are exactly the second divided differences above, so a timing that
keeps the divided differences within the limits keeps the stored values there too.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np


class LimitKind(StrEnum):
    """What a :class:`Violation` exceeds."""

    VELOCITY = "velocity"  # a stored velocity
    ACCELERATION = "acceleration"  # a stored acceleration
    DIVIDED_VELOCITY = "divided_velocity"  # a first divided difference of positions
    DIVIDED_ACCELERATION = "divided_acceleration"  # a second divided difference
    TIME = "time"  # times not strictly increasing (joint −1)
    REST = "rest"  # the first or last stored velocity is not zero


@dataclass(frozen=True)
class Violation:
    """One limit exceeded at one point.

    Attributes:
        index: Waypoint index; for a first divided difference, the segment's first point.
        joint: Joint index into the path's columns, −1 when not joint-specific.
        kind: Which limit (a :class:`LimitKind`, which is a ``str``).
        value: The offending magnitude [rad/s, m/s, rad/s², m/s² or s].
        limit: The limit it was compared with (tolerance not included).
    """

    index: int
    joint: int
    kind: str
    value: float
    limit: float


@dataclass(frozen=True)
class TimedPath:
    """Times, velocities and accelerations of a joint path's waypoints (stage 8).

    Attributes:
        times: ``(P,)`` time from start [s], strictly increasing, ``times[0] == 0``.
        velocities: ``(P, n)`` stored joint velocities [rad/s or m/s].
        accelerations: ``(P, n)`` stored joint accelerations [rad/s² or m/s²].
    """

    times: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray

    def __post_init__(self) -> None:
        for name in ("times", "velocities", "accelerations"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(self.times[-1]) if len(self.times) else 0.0


def divided_differences(waypoints: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second divided differences of a piecewise-linear path at rest at its ends.

    Args:
        waypoints: ``(P, n)`` positions.
        times: ``(P,)`` strictly increasing times [s].

    Returns:
        ``(seg_vel, point_acc)``: ``(P−1, n)`` segment velocities and ``(P, n)`` point
        accelerations (zeros for a single point).
    """
    q = np.asarray(waypoints, dtype=float)
    t = np.asarray(times, dtype=float)
    p, n = q.shape
    if p < 2:
        return np.zeros((0, n)), np.zeros((p, n))
    dt = np.diff(t)[:, None]
    seg_vel = np.diff(q, axis=0) / dt
    padded = np.vstack([np.zeros((1, n)), seg_vel, np.zeros((1, n))])
    half = np.vstack([np.zeros((1, 1)), dt, np.zeros((1, 1))])
    spacing = (half[:-1] + half[1:]) / 2.0
    point_acc = np.diff(padded, axis=0) / spacing
    return seg_vel, point_acc


def timed_from_times(waypoints: np.ndarray, times: np.ndarray) -> TimedPath:
    """Build the :class:`TimedPath` whose stored values are the divided differences.

    Velocities are the central differences ``(q[i+1] − q[i−1]) / (t[i+1] − t[i−1])``
    (a time-weighted mean of the neighbouring segment velocities, so never above
    them) and zero at both ends; accelerations are the second divided differences.

    Args:
        waypoints: ``(P, n)`` positions.
        times: ``(P,)`` strictly increasing times [s].
    """
    q = np.asarray(waypoints, dtype=float)
    t = np.asarray(times, dtype=float)
    seg_vel, point_acc = divided_differences(q, t)
    vel = np.zeros_like(q)
    if len(q) > 2:
        vel[1:-1] = (q[2:] - q[:-2]) / (t[2:] - t[:-2])[:, None]
    return TimedPath(times=t, velocities=vel, accelerations=point_acc)


def _exceed(
    values: np.ndarray, limit: np.ndarray, tolerance: float, kind: LimitKind, offset: int = 0
) -> list[Violation]:
    bad = np.abs(values) > limit[None, :] * (1.0 + tolerance)
    return [
        Violation(int(i) + offset, int(j), kind, float(abs(values[i, j])), float(limit[j]))
        for i, j in zip(*np.nonzero(bad), strict=True)
    ]


def check_limits(
    waypoints: np.ndarray,
    timed: TimedPath,
    v_max: np.ndarray,
    a_max: np.ndarray,
    tolerance: float = 0.01,
) -> list[Violation]:
    """Check a timed path against velocity and acceleration limits (DESIGN §3 Validation).

    Checks the stored velocities and accelerations and the first and second divided
    differences of the positions (see the module docstring), that times strictly
    increase and that the path starts and ends at rest.

    Args:
        waypoints: ``(P, n)`` positions the times belong to.
        timed: The timing to check.
        v_max: ``(n,)`` velocity limits [rad/s or m/s].
        a_max: ``(n,)`` acceleration limits [rad/s² or m/s²].
        tolerance: Relative slack on every limit (0.01 = 1 %).

    Returns:
        The violations, ordered by kind then index; empty when the timing is valid.
    """
    q = np.asarray(waypoints, dtype=float)
    v_lim = np.asarray(v_max, dtype=float)
    a_lim = np.asarray(a_max, dtype=float)
    t = np.asarray(timed.times, dtype=float)
    found: list[Violation] = []
    dt = np.diff(t)
    for i in np.nonzero(~(dt > 0.0))[0]:
        found.append(Violation(int(i) + 1, -1, LimitKind.TIME, float(dt[i]), 0.0))
    found += _exceed(timed.velocities, v_lim, tolerance, LimitKind.VELOCITY)
    found += _exceed(timed.accelerations, a_lim, tolerance, LimitKind.ACCELERATION)
    if len(q):
        for i in (0, len(q) - 1):
            for j in np.nonzero(timed.velocities[i] != 0.0)[0]:
                value = float(abs(timed.velocities[i, j]))
                found.append(Violation(i, int(j), LimitKind.REST, value, 0.0))
    if found and any(v.kind == LimitKind.TIME for v in found):
        return found  # divided differences are undefined without increasing times
    seg_vel, point_acc = divided_differences(q, t)
    found += _exceed(seg_vel, v_lim, tolerance, LimitKind.DIVIDED_VELOCITY)
    found += _exceed(point_acc, a_lim, tolerance, LimitKind.DIVIDED_ACCELERATION)
    return found
