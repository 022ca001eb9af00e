"""Limit checks on the stored points (DESIGN §3 Validation), vectorised over the trajectory.

Positions against the joint limits; stored velocities and accelerations and the
first and second divided differences of the positions against the velocity and
acceleration limits with a relative tolerance; the planar base's sideways speed
(differential drive never moves sideways); strictly increasing times.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wipecli.robot.model import BASE_JOINTS, RobotModel
from wipecli.trajectory.trajectory import Trajectory
from wipecli.validation.report import Violation

POSITION_EPS = 1e-9
"""Numerical slack on position limits [rad or m]."""


def _exceeding(
    kind: str,
    values: np.ndarray,
    limits: np.ndarray,
    names: Sequence[str],
    index_offset: int,
    what: str,
) -> list[Violation]:
    """Violations where ``|values| > limits`` (both (K, n)); row k is point k + offset."""
    found: list[Violation] = []
    for row, col in zip(*np.nonzero(np.abs(values) > limits), strict=True):
        value, limit = float(values[row, col]), float(limits[row, col])
        shown, bound = _apart(abs(value), limit)
        shown = f"-{shown}" if value < 0 else shown
        found.append(
            Violation(
                int(row) + index_offset,
                kind,
                names[col],
                value,
                limit,
                f"{what} of {names[col]} is {shown}, beyond ±{bound}",
            )
        )
    return found


def check_times(traj: Trajectory) -> list[Violation]:
    """A violation for each interval whose time does not increase."""
    dt = np.diff(traj.times)
    return [
        Violation(int(i), "time", None, float(dt[i]), 0.0,
                  f"time does not increase from point {i} to {i + 1} (Δt = {dt[i]:.9g} s)")
        for i in np.flatnonzero(dt <= 0.0)
    ]  # fmt: skip


def check_limits(traj: Trajectory, robot: RobotModel, tolerance: float = 0.01) -> list[Violation]:
    """Position, velocity and acceleration limits on the stored points: the stored
    velocities and accelerations (where the file has them) and the divided differences
    of the positions.

    Args:
        traj: The trajectory; its joints must be ``robot.joint_names``.
        robot: Supplies the limits.
        tolerance: Relative tolerance on velocity and acceleration limits (0.01 = 1 %).
    """
    names = traj.joint_names
    q = traj.positions
    found: list[Violation] = []
    for row, col in zip(*np.nonzero(q < robot.lower - POSITION_EPS), strict=True):
        found.append(_position(int(row), names[col], float(q[row, col]), float(robot.lower[col])))
    for row, col in zip(*np.nonzero(q > robot.upper + POSITION_EPS), strict=True):
        found.append(_position(int(row), names[col], float(q[row, col]), float(robot.upper[col])))
    v_max = np.broadcast_to(robot.velocity * (1.0 + tolerance), q.shape)
    a_max = np.broadcast_to(robot.acceleration * (1.0 + tolerance), q.shape)
    # what the file stores; a reader's estimate of what it lacks is no more than the
    # divided differences below, which check the positions themselves
    if "velocities" not in traj.derived:
        found += _exceeding("velocity_limit", traj.velocities, v_max, names, 0, "stored velocity")
    if "accelerations" not in traj.derived:
        found += _exceeding(
            "acceleration_limit", traj.accelerations, a_max, names, 0, "stored acceleration"
        )
    dt = np.diff(traj.times)
    forward = dt > 0.0
    if len(q) >= 2:
        velocity = np.diff(q, axis=0) / np.where(forward, dt, np.inf)[:, None]
        found += _exceeding(
            "velocity_limit", velocity, v_max[1:], names, 0, "divided-difference velocity"
        )
    if len(q) >= 3:
        span = dt[1:] + dt[:-1]
        good = forward[1:] & forward[:-1]
        acceleration = 2.0 * np.diff(velocity, axis=0) / np.where(good, span, np.inf)[:, None]
        found += _exceeding(
            "acceleration_limit", acceleration, a_max[2:], names, 1,
            "divided-difference acceleration",
        )  # fmt: skip
    return found


def _position(index: int, joint: str, value: float, limit: float) -> Violation:
    shown, bound = _apart(value, limit)
    return Violation(
        index, "position_limit", joint, value, limit,
        f"{joint} at {shown} is beyond its limit {bound}",
    )  # fmt: skip


def _apart(value: float, limit: float) -> tuple[str, str]:
    """``value`` and ``limit`` to 6 significant digits, or as many more as tell them
    apart (3.14159 beyond 3.14159 hid an overrun of a micro-radian)."""
    digits = 6
    while digits < 17 and f"{value:.{digits}g}" == f"{limit:.{digits}g}":
        digits += 1
    return f"{value:.{digits}g}", f"{limit:.{digits}g}"


def check_sideways_speed(traj: Trajectory, tolerance_mps: float = 1e-3) -> list[Violation]:
    """The planar base's speed perpendicular to its heading [m/s] (differential drive).

    Checked on the stored base velocities (where the file has them) and on the divided
    differences of the base positions, the latter against the heading at both ends of
    the interval.
    Nothing to check for a trajectory without the planar base joints.
    """
    if tuple(traj.joint_names[:3]) != BASE_JOINTS:
        return []
    xy, yaw = traj.positions[:, :2], traj.positions[:, 2]
    found: list[Violation] = []

    def sideways(vxy: np.ndarray, heading: np.ndarray) -> np.ndarray:
        return -np.sin(heading) * vxy[:, 0] + np.cos(heading) * vxy[:, 1]

    if "velocities" not in traj.derived:  # a file without them stores none
        stored = sideways(traj.velocities[:, :2], yaw)
        for i in np.flatnonzero(np.abs(stored) > tolerance_mps):
            found.append(_sideways(int(i), float(stored[i]), tolerance_mps, "stored velocity"))
    dt = np.diff(traj.times)
    if len(dt):
        vxy = np.diff(xy, axis=0) / np.where(dt > 0.0, dt, np.inf)[:, None]
        ends = np.stack([sideways(vxy, yaw[:-1]), sideways(vxy, yaw[1:])])
        worst = ends[np.argmax(np.abs(ends), axis=0), np.arange(len(dt))]
        for i in np.flatnonzero(np.abs(worst) > tolerance_mps):
            found.append(_sideways(int(i), float(worst[i]), tolerance_mps, "divided difference"))
    return found


def check_base_speed(
    traj: Trajectory, robot: RobotModel, tolerance: float = 0.01
) -> list[Violation]:
    """The planar base's forward speed and acceleration (the norm over base_x, base_y).

    DESIGN §2.3 limits the base to 0.5 m/s and 1 m/s² forward or reverse; the
    robot model keeps those figures as the limits of ``base_x`` and ``base_y``,
    which per axis alone would let a diagonal drive go √2 times faster.
    Checked on the divided differences of the positions.
    """
    if tuple(traj.joint_names[:3]) != BASE_JOINTS or len(traj) < 2:
        return []
    v_max = float(robot.velocity[0]) * (1.0 + tolerance)
    a_max = float(robot.acceleration[0]) * (1.0 + tolerance)
    dt = np.diff(traj.times)
    vxy = np.diff(traj.positions[:, :2], axis=0) / np.where(dt > 0.0, dt, np.inf)[:, None]
    speed = np.linalg.norm(vxy, axis=1)
    found = [
        Violation(
            int(i),
            "velocity_limit",
            "base_x/base_y",
            float(speed[i]),
            v_max,
            f"the base drives at {speed[i]:.6g} m/s (divided difference)",
        )  # fmt: skip
        for i in np.flatnonzero(speed > v_max)
    ]
    if len(dt) >= 2:
        span = dt[1:] + dt[:-1]
        accel = np.linalg.norm(2.0 * np.diff(vxy, axis=0), axis=1) / np.where(
            span > 0, span, np.inf
        )
        found += [
            Violation(
                int(i) + 1,
                "acceleration_limit",
                "base_x/base_y",
                float(accel[i]),
                a_max,
                f"the base accelerates at {accel[i]:.6g} m/s² (divided difference)",
            )  # fmt: skip
            for i in np.flatnonzero(accel > a_max)
        ]
    return found


def _sideways(index: int, value: float, limit: float, what: str) -> Violation:
    return Violation(
        index, "sideways_speed", None, value, limit,
        f"the base moves sideways at {value:.6g} m/s ({what}); a differential drive cannot",
    )  # fmt: skip
