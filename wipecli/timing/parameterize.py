"""Stage 8: time-optimal timing of a joint path under velocity and acceleration limits.

:func:`time_parameterize` returns, for the waypoints exactly as given (same count and
order, never resampled), times starting and ending at rest such that the stored
velocities and accelerations and the first and second divided differences of the
positions stay within the limits (DESIGN §2.4, §3, checked by
:func:`~wipecli.timing.timed_path.check_limits`).

Two methods (:class:`TimingMethod`), both finished by the same discrete post-pass
(:func:`~wipecli.timing.discrete.enforce_limits`), so both are valid by construction:

- ``DISCRETE`` (default): the discrete time-optimal parameterisation of the
  piecewise-linear path itself, starting from the velocity bounds.
- ``TOPPRA``: toppra's time law on a cubic spline through the waypoints (parameterised
  by cumulative joint-space distance), sampled at the waypoints, then stretched where
  the piecewise-linear divided differences exceed what the smooth spline respected.

``DISCRETE`` is the default because it was never slower and is ~10× faster to
compute (``python benchmarks/timing.py``, 3 000 waypoints × 11 joints, TIAGo limits,
2-CPU Linux VM, 2026-12-15): smooth path 94.11 s in ~6 ms vs toppra + post-pass
94.11 s in ~145 ms (toppra's own spline law: 93.81 s, which the piecewise-linear
checks reject by 0.3 %); path with sharp corners 129.1 s in ~13 ms vs 138.6 s in
~150 ms — the spline overshoots at corners, which the linear path does not have.
(When this was chosen, a one-off comparison on 200 random jagged walks, not kept
as a script, had the discrete timing at 2–93 %, median 67 %, of toppra's.)
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from enum import StrEnum

import numpy as np

from wipecli.errors import WipeError
from wipecli.timing.discrete import enforce_limits, meets_limits
from wipecli.timing.timed_path import TimedPath, timed_from_times

logger = logging.getLogger(__name__)

_TICKS_PER_S = 1e9  # times are whole nanoseconds, as in the trajectory file (DESIGN §2.4)
_QUANTIZE_ROUNDS = 4


class TimingMethod(StrEnum):
    """How :func:`time_parameterize` finds the time law before the discrete post-pass."""

    DISCRETE = "discrete"
    TOPPRA = "toppra"


class TimingError(WipeError):
    """The limits or waypoints cannot be timed (non-finite values, non-positive limits).

    Args:
        message: What is wrong.
    """

    kind = "timing"

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


def _checked(
    waypoints: np.ndarray, v_max: np.ndarray, a_max: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = np.asarray(waypoints, dtype=float)
    if q.ndim != 2:
        raise TimingError(f"waypoints must be a (P, n) array, got shape {q.shape}")
    v = np.asarray(v_max, dtype=float).reshape(-1)
    a = np.asarray(a_max, dtype=float).reshape(-1)
    for name, lim in (("v_max", v), ("a_max", a)):
        if lim.shape != (q.shape[1],):
            raise TimingError(f"{name} must have {q.shape[1]} entries, got {lim.shape[0]}")
        if not np.all(np.isfinite(lim) & (lim > 0.0)):
            raise TimingError(f"{name} must be positive and finite, got {lim.tolist()}")
    if not np.all(np.isfinite(q)):
        raise TimingError("waypoints contain non-finite values")
    return q, v, a


def time_parameterize(
    waypoints: np.ndarray,
    v_max: np.ndarray,
    a_max: np.ndarray,
    method: TimingMethod = TimingMethod.DISCRETE,
) -> TimedPath:
    """Time a joint path, at rest at both ends, as fast as its limits allow (Sec. 6).

    Args:
        waypoints: ``(P, n)`` joint positions [m or rad], e.g. TIAGo's base_x, base_y,
            base_yaw, torso, arm_1..7. Duplicates are allowed (they are pauses).
        v_max: ``(n,)`` velocity limits [m/s or rad/s].
        a_max: ``(n,)`` acceleration limits [m/s² or rad/s²].
        method: The time law to start from (see the module docstring).

    Returns:
        The :class:`TimedPath` of the same ``P`` waypoints: strictly increasing times
        from 0 [s] in whole nanoseconds (so ``time_from_start`` holds them exactly),
        central-difference velocities (zero at the ends) and the second divided
        differences as accelerations. A single waypoint gives duration 0.

    Raises:
        TimingError: Bad shapes, non-finite values or non-positive limits.
    """
    q, v, a = _checked(waypoints, v_max, a_max)
    method = TimingMethod(method)
    if len(q) < 2:
        return TimedPath(np.zeros(len(q)), np.zeros_like(q), np.zeros_like(q))
    deltas = np.diff(q, axis=0)
    initial = None
    if method == TimingMethod.TOPPRA:
        from wipecli.timing.toppra_law import toppra_durations

        initial = toppra_durations(q, v, a)
    durations = enforce_limits(deltas, v, a, initial)
    # the trajectory file keeps whole nanoseconds: time on that grid, so that what is
    # written is exactly what was checked (rounding a 1 µs segment moves its velocity
    # by 0.1 %, and its acceleration by far more)
    ticks = np.ceil(durations * _TICKS_PER_S - 1e-6)
    for _ in range(_QUANTIZE_ROUNDS):
        if meets_limits(deltas, ticks / _TICKS_PER_S, v, a):
            break
        again = enforce_limits(deltas, v, a, ticks / _TICKS_PER_S)
        ticks = np.maximum(np.ceil(again * _TICKS_PER_S - 1e-6), ticks)
    else:
        logger.warning(
            "nanosecond times still exceed a limit slightly after %d rounds", _QUANTIZE_ROUNDS
        )
    times = np.concatenate([[0], np.cumsum(ticks.astype(np.int64))]) / _TICKS_PER_S
    logger.debug("timed %d waypoints (%s): %.3f s", len(q), method.value, times[-1])
    return timed_from_times(q, times)


def time_in_pieces(
    waypoints: np.ndarray,
    pieces: Sequence[tuple[int, np.ndarray, np.ndarray]],
    method: TimingMethod = TimingMethod.DISCRETE,
) -> TimedPath:
    """Time a path whose limits change from piece to piece, at rest where they change.

    Each piece is timed by :func:`time_parameterize` on its own, so the path comes to
    rest at every waypoint where two pieces meet (a planar base does there anyway:
    it stops to turn in place between straight drives of other headings).

    Args:
        waypoints: ``(P, n)`` joint positions.
        pieces: ``(end, v_max, a_max)`` in order: piece k runs from the previous
            piece's end waypoint (0 for the first) to its own ``end``, the last to
            ``P − 1``, under its own ``(n,)`` limits (none needed for one waypoint:
            duration 0).
        method: As for :func:`time_parameterize`.

    Returns:
        The :class:`TimedPath` of all ``P`` waypoints.

    Raises:
        TimingError: Pieces that do not run forward from 0 to ``P − 1``, or what
            :func:`time_parameterize` refuses.
    """
    q = np.asarray(waypoints, dtype=float)
    if len(q) == 1:
        return TimedPath(np.zeros(1), np.zeros_like(q), np.zeros_like(q))
    ends = [int(end) for end, _, _ in pieces]
    starts = [0, *ends[:-1]]
    if not ends or ends[-1] != len(q) - 1 or any(b <= a for a, b in zip(starts, ends, strict=True)):
        raise TimingError(f"pieces must end at increasing waypoints up to {len(q) - 1}: {ends}")
    times = [np.zeros(1)]
    begin = 0
    for end, v_max, a_max in pieces:
        part = time_parameterize(q[begin : end + 1], v_max, a_max, method).times
        times.append(times[-1][-1] + part[1:])
        begin = end
    return timed_from_times(q, np.concatenate(times))
