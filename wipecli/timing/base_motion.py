"""Motion of a planar base in a timed path: the differential-drive check (DESIGN §2.3, §3).

A differential-drive base (TIAGo's) never moves sideways. Between two waypoints the
trajectory is linear in joint space, so on each segment the base translates at the
divided-difference velocity ``(Δx, Δy) / Δt`` while its yaw turns linearly; the
sideways speed is that velocity's component perpendicular to the heading at the
segment's mid-time, ``(ψ_i + ψ_(i+1)) / 2`` — for a constant-curvature arc the chord
points exactly along that mid heading, so a drive along an arc reads zero.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wipecli.robot.model import BASE_JOINTS


def sideways_speed(
    positions: np.ndarray, times: np.ndarray, joint_names: Sequence[str]
) -> np.ndarray:
    """Signed sideways speed [m/s] of a planar base on each segment.

    Args:
        positions: ``(P, n)`` joint positions, columns named by ``joint_names``.
        times: ``(P,)`` strictly increasing times [s].
        joint_names: Names of the columns; the base is ``base_x``, ``base_y``,
            ``base_yaw`` [m, m, rad].

    Returns:
        ``(P−1,)`` speeds, positive to the base's left (+y of its frame). All zeros
        when the path has no planar base (e.g. a fixed-base robot).
    """
    q = np.asarray(positions, dtype=float)
    t = np.asarray(times, dtype=float)
    names = list(joint_names)
    if len(q) < 2 or not all(name in names for name in BASE_JOINTS):
        return np.zeros(max(len(q) - 1, 0))
    ix, iy, iyaw = (names.index(name) for name in BASE_JOINTS)
    dt = np.diff(t)
    vx = np.diff(q[:, ix]) / dt
    vy = np.diff(q[:, iy]) / dt
    heading = 0.5 * (q[:-1, iyaw] + q[1:, iyaw])
    return -np.sin(heading) * vx + np.cos(heading) * vy
