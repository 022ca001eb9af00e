"""toppra's time law sampled at the waypoints: the reference for the discrete timing.

toppra (TOPP-RA, Pham & Pham 2018) times a smooth path; here the path is a cubic
spline through the waypoints over their cumulative joint-space distance ``s``, with
toppra's gridpoints at the waypoints. Its known trouble with near-duplicate waypoints
(a tiny ``Δs`` makes the spline and its LPs ill-conditioned) is avoided by timing only
waypoints at least ``_MIN_DS`` apart and giving the skipped ones their share of the
enclosing segment's duration by distance. toppra is imported lazily: it is only needed
for :attr:`~wipecli.timing.parameterize.TimingMethod.TOPPRA` and for benchmarks.
"""

from __future__ import annotations

import logging

import numpy as np

from wipecli.timing.discrete import MIN_SEGMENT_S

logger = logging.getLogger(__name__)

_MIN_DS = 1e-6  # [joint-space distance] waypoints closer than this are not gridpoints


def toppra_durations(waypoints: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> np.ndarray:
    """Segment durations [s] of toppra's time-optimal law, at rest at both ends.

    Args:
        waypoints: ``(P, n)`` joint positions, ``P ≥ 2``.
        v_max: ``(n,)`` velocity limits.
        a_max: ``(n,)`` acceleration limits.

    Returns:
        ``(P−1,)`` durations, at least ``MIN_SEGMENT_S`` each. They follow the smooth
        spline, so the piecewise-linear divided differences may exceed the limits
        slightly; :func:`~wipecli.timing.discrete.enforce_limits` finishes them.
        Where toppra fails (or fewer than two waypoints are distinct) the result is
        all ``MIN_SEGMENT_S``, i.e. no information beyond the velocity bounds.
    """
    q = np.asarray(waypoints, dtype=float)
    ds = np.linalg.norm(np.diff(q, axis=0), axis=1)
    fallback = np.full(len(ds), MIN_SEGMENT_S)
    s = np.concatenate([[0.0], np.cumsum(ds)])
    idx = _gridpoints(s)
    if len(idx) < 2:
        return fallback
    grid = s[idx]
    law = _toppra_velocities(grid, q[idx], v_max, a_max)
    if law is None:
        logger.warning("toppra failed on %d gridpoints; using velocity bounds", len(idx))
        return fallback
    sd = law
    coarse = 2.0 * np.diff(grid) / np.maximum(sd[:-1] + sd[1:], 1e-12)
    durations = fallback.copy()
    for k in range(len(idx) - 1):
        lo, hi = idx[k], idx[k + 1]
        share = ds[lo:hi] / max(float(np.sum(ds[lo:hi])), 1e-300)
        durations[lo:hi] = np.maximum(coarse[k] * share, MIN_SEGMENT_S)
    return durations


def _gridpoints(s: np.ndarray) -> np.ndarray:
    """Indices of the waypoints at least ``_MIN_DS`` beyond the previous one kept.

    The first and the last waypoint are always kept (the last replaces a kept one
    closer than ``_MIN_DS`` to it).
    """
    kept = [0]
    for i in range(1, len(s)):
        if s[i] - s[kept[-1]] >= _MIN_DS:
            kept.append(i)
    if kept[-1] != len(s) - 1:
        if len(kept) > 1:
            kept[-1] = len(s) - 1
        elif s[-1] > s[0]:
            kept.append(len(s) - 1)
    return np.asarray(kept)


def toppra_duration(waypoints: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> float:
    """Duration [s] of toppra's own time law on the spline, with no discrete post-pass."""
    q = np.asarray(waypoints, dtype=float)
    if len(q) < 2:
        return 0.0
    return float(np.sum(toppra_durations(q, v_max, a_max)))


def _toppra_velocities(
    grid: np.ndarray, q: np.ndarray, v_max: np.ndarray, a_max: np.ndarray
) -> np.ndarray | None:
    """Path velocities ``ṡ`` at the gridpoints, or ``None`` where toppra fails."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    v = np.asarray(v_max, dtype=float)
    a = np.asarray(a_max, dtype=float)
    path = toppra.SplineInterpolator(grid, q)
    vel = constraint.JointVelocityConstraint(np.column_stack([-v, v]))
    acc = constraint.JointAccelerationConstraint(
        np.column_stack([-a, a]),
        discretization_scheme=constraint.DiscretizationType.Interpolation,
    )
    instance = algo.TOPPRA([vel, acc], path, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        return None
    return np.maximum(np.asarray(sd, dtype=float), 0.0)
