"""Discrete time-optimal timing of a piecewise-linear joint path (stage 8's core).

The trajectory file is linear in joint space between waypoints and validation checks
the divided differences of the stored positions (DESIGN §2.4, §3), so this module
times the piecewise-linear path itself: the unknowns are the segment durations
``T_i`` (waypoint ``i`` → ``i + 1``) and the constraints are exactly the checks of
:func:`wipecli.timing.timed_path.check_limits`, per joint ``j``:

- velocity: ``|Δq_ij| / T_i ≤ v_j``, i.e. a lower bound on ``T_i``;
- acceleration at interior waypoint ``i``:
  ``|Δq_ij / T_i − Δq_(i−1)j / T_(i−1)| ≤ a_j (T_(i−1) + T_i) / 2``;
- rest at both ends: ``2 |Δq_0j| / T_0 ≤ a_j T_0`` and the same for the last segment.

It is a discrete TOPP on a chain: each acceleration constraint couples two
neighbouring segments. Minimising ``Σ T_i`` is done the way TOPP's forward and
backward passes do it, only ever *lengthening* durations from their velocity
bounds: a sweep visits each violated waypoint and stretches the one of its two
segments whose stretch fixes it more cheaply (the smallest feasible increase,
found exactly from the two quadratics per joint, see :func:`_stretch`). In a
speed-up that is the later segment (forward propagation), before a corner or the
end it is the earlier one (backward propagation). Sweeps alternate forward and
backward until no waypoint is violated — typically two to four sweeps; should it
not settle within ``_MAX_SWEEPS``, a final backward sweep that always stretches
the earlier segment makes every constraint hold by construction.

Constraints are solved against limits shrunk by ``_MARGIN`` (0.1 %), so rounding of
the stored times (the trajectory file keeps nanoseconds) stays inside validation's
1 % tolerance. Every segment lasts at least ``MIN_SEGMENT_S`` (1 µs), so times
strictly increase even across exact duplicates. An exact duplicate has zero velocity,
so the discrete acceleration check forces the path (nearly) to rest there: a duplicate
is a pause. A near-duplicate that continues the motion's direction costs nothing.
"""

from __future__ import annotations

import logging
import math

import numpy as np

logger = logging.getLogger(__name__)

MIN_SEGMENT_S = 1e-6
"""Shortest segment duration [s]; keeps times strictly increasing at duplicates."""

_MARGIN = 1e-3
_SLACK = 1e-9
_MAX_SWEEPS = 60


def _stretch(
    t: float, t_other: float, deltas: list[float], w_other: list[float], acc: list[float]
) -> float:
    """Smallest duration ``T ≥ t`` with ``|Δ_j / T − w_j| ≤ a_j (T + t_other) / 2`` ∀j.

    Multiplying by ``T > 0`` turns each joint's condition into two upward parabolas
    ``a/2 T² + (a t_other/2 ± w) T ∓ Δ ≥ 0``; each is violated only between its roots,
    so pushing ``T`` past the larger root of every violated one (repeated, since a
    push can enter another's interval) gives the smallest feasible ``T``.
    """
    while True:
        moved = False
        for dq, w, a in zip(deltas, w_other, acc, strict=True):
            half = 0.5 * a
            base = half * t_other
            for beta, gamma in ((base + w, -dq), (base - w, dq)):
                if (half * t + beta) * t + gamma < 0.0:
                    disc = beta * beta - 4.0 * half * gamma
                    root = (-beta + math.sqrt(max(disc, 0.0))) / a
                    t = max(t, root) * (1.0 + 1e-12) + 1e-15
                    moved = True
        if not moved:
            return t


def _violated(dp: list[float], dn: list[float], tp: float, tn: float, acc: list[float]) -> bool:
    scale = 0.5 * (tp + tn) * (1.0 + _SLACK)
    # an explicit loop: this is the hot path, and it beats any() over a generator
    for p, n, a in zip(dp, dn, acc, strict=True):  # noqa: SIM110
        if abs(n / tn - p / tp) > a * scale:
            return True
    return False


def _fix(i: int, d: list[list[float]], dur: list[float], acc: list[float], later: bool) -> bool:
    """Stretch segment ``i`` (``later``) or ``i − 1`` so waypoint ``i`` meets its limits.

    Returns whether the segment was stretched.

    Only the joints that segment moves faster than its neighbour (or as fast) are
    considered: slowing it brings their velocities together. Slowing the slower
    segment would only "help" by widening the mid-time spacing — the discrete
    loophole of a long crawl after a corner — and is never used.
    """
    tp, tn = dur[i - 1], dur[i]
    if later:
        own, t_own, t_other, other = d[i], tn, tp, d[i - 1]
    else:
        own, t_own, t_other, other = d[i - 1], tp, tn, d[i]
    deltas, w_other, limits = [], [], []
    for x, y, a in zip(own, other, acc, strict=True):
        w = y / t_other
        if abs(x) / t_own >= abs(w):
            deltas.append(x)
            w_other.append(w)
            limits.append(a)
    if not deltas:
        return False
    new = _stretch(t_own, t_other, deltas, w_other, limits)
    dur[i if later else i - 1] = new
    return new > t_own


def _violations(deltas: np.ndarray, dur: list[float], acc: np.ndarray) -> list[bool]:
    """Which waypoints ``1..m−1`` break the acceleration check, vectorised (index 0 unused)."""
    t = np.asarray(dur)
    vel = deltas / t[:, None]
    spacing = 0.5 * (t[:-1] + t[1:]) * (1.0 + _SLACK)
    bad = np.any(np.abs(vel[1:] - vel[:-1]) > acc[None, :] * spacing[:, None], axis=1)
    return [False, *bad.tolist()]


def meets_limits(
    deltas: np.ndarray, durations: np.ndarray, v_max: np.ndarray, a_max: np.ndarray
) -> bool:
    """Whether segment durations meet the unshrunk limits (vectorised, no margin)."""
    t = np.asarray(durations, dtype=float)
    vel = deltas / t[:, None]
    v_max = v_max * (1.0 + _SLACK)
    a_max = a_max * (1.0 + _SLACK)
    if np.any(np.abs(vel) > v_max[None, :]):
        return False
    rest = np.zeros((1, deltas.shape[1]))
    steps = np.diff(np.vstack([rest, vel, rest]), axis=0)
    half = np.concatenate([[0.0], t, [0.0]])
    spacing = 0.5 * (half[:-1] + half[1:])
    return bool(np.all(np.abs(steps) <= a_max[None, :] * spacing[:, None]))


def _sweep(
    order: range,
    deltas: np.ndarray,
    d: list[list[float]],
    dur: list[float],
    acc: list[float],
    later: bool,
) -> int:
    """Fix the violated waypoints in ``order``; a fix can break only the next one visited."""
    suspect = _violations(deltas, dur, np.asarray(acc))
    fixes = 0
    touched = False
    for i in order:
        if (suspect[i] or touched) and _violated(d[i - 1], d[i], dur[i - 1], dur[i], acc):
            touched = _fix(i, d, dur, acc, later)
            fixes += touched
        else:
            touched = False
    return fixes


def _close_backwards(d: list[list[float]], dur: list[float], acc: list[float]) -> None:
    """Backward sweep over all joints: after it every waypoint meets its limits."""
    for i in range(len(dur) - 1, 0, -1):
        if _violated(d[i - 1], d[i], dur[i - 1], dur[i], acc):
            w_next = [x / dur[i] for x in d[i]]
            dur[i - 1] = _stretch(dur[i - 1], dur[i], d[i - 1], w_next, acc)


def _curvature_bounds(deltas: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Segment durations [s] below which a turn of the path breaks the limits.

    TOPP's maximum velocity curve, discretely: with one path speed ``σ`` on both
    segments at waypoint ``i`` (``T = Δs / σ``, ``u = Δq / Δs``), its acceleration check
    reads ``σ² ≤ a_j (Δs_(i−1) + Δs_i) / (2 |u_ij − u_(i−1)j|)``. Starting from these
    bounds leaves the sweeps only the speed-ups and slow-downs along the path.
    """
    ds = np.linalg.norm(deltas, axis=1)
    bounds = np.zeros(len(ds))
    if len(ds) < 2:
        return bounds
    moving = ds > 0.0
    u = np.zeros_like(deltas)
    u[moving] = deltas[moving] / ds[moving, None]
    turn = np.abs(u[1:] - u[:-1])
    with np.errstate(divide="ignore", invalid="ignore"):
        speed_sq = np.min(a[None, :] * (ds[:-1] + ds[1:])[:, None] / (2.0 * turn), axis=1)
    speed = np.sqrt(speed_sq)
    valid = moving[:-1] & moving[1:] & (speed > 0.0)
    # each segment is bounded by the waypoints at both of its ends
    cap = np.full(len(ds), np.inf)
    cap[1:][valid] = speed[valid]
    cap[:-1][valid] = np.minimum(cap[:-1][valid], speed[valid])
    bounded = np.isfinite(cap)
    bounds[bounded] = ds[bounded] / cap[bounded]
    return bounds


def enforce_limits(
    deltas: np.ndarray, v_max: np.ndarray, a_max: np.ndarray, initial: np.ndarray | None = None
) -> np.ndarray:
    """Shortest segment durations, no shorter than ``initial``, that meet the limits.

    Args:
        deltas: ``(P−1, n)`` waypoint increments ``q[i+1] − q[i]``.
        v_max: ``(n,)`` velocity limits [rad/s or m/s], positive.
        a_max: ``(n,)`` acceleration limits [rad/s² or m/s²], positive.
        initial: ``(P−1,)`` durations to start from [s] (e.g. another timing's);
            default: the velocity bounds.

    Returns:
        ``(P−1,)`` segment durations [s] meeting the module's constraints.
    """
    v = np.asarray(v_max, dtype=float) * (1.0 - _MARGIN)
    a = np.asarray(a_max, dtype=float) * (1.0 - _MARGIN)
    abs_d = np.abs(deltas)
    lower = np.maximum(np.max(abs_d / v, axis=1, initial=0.0), MIN_SEGMENT_S)
    lower[0] = max(lower[0], float(np.max(np.sqrt(2.0 * abs_d[0] / a))))
    lower[-1] = max(lower[-1], float(np.max(np.sqrt(2.0 * abs_d[-1] / a))))
    lower = np.maximum(lower, _curvature_bounds(deltas, a))
    if initial is not None:
        lower = np.maximum(lower, np.asarray(initial, dtype=float))
    d = deltas.tolist()
    dur = lower.tolist()
    acc = a.tolist()
    m = len(dur)
    total = 0
    for sweep in range(_MAX_SWEEPS):
        fixes = _sweep(range(1, m), deltas, d, dur, acc, True)
        fixes += _sweep(range(m - 1, 0, -1), deltas, d, dur, acc, False)
        total += fixes
        if fixes == 0:
            logger.debug("timing settled after %d sweeps, %d stretches", sweep + 1, total)
            break
    else:
        logger.warning("timing did not settle in %d sweeps; closing backwards", _MAX_SWEEPS)
        _close_backwards(d, dur, acc)
    return np.asarray(dur)
