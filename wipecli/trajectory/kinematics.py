"""The tool path of a trajectory by forward kinematics (for files that lack one)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from wipecli.robot.model import RobotModel
from wipecli.spatial import matrix_to_quat_xyzw
from wipecli.trajectory.trajectory import TrajectoryToolPath


def tcp_poses(robot: RobotModel, positions: ArrayLike) -> np.ndarray:
    """(P, 4, 4) TCP poses in the world frame of (P, n) configurations (``robot.tcp_pose``)."""
    q = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    poses = np.empty((len(q), 4, 4))
    for i, row in enumerate(q):
        poses[i] = robot.tcp_pose(row)
    return poses


def forward_tool_path(
    robot: RobotModel,
    positions: ArrayLike,
    contact: ArrayLike,
    ref: ArrayLike | None = None,
) -> TrajectoryToolPath:
    """The tool path of configurations: TCP poses by forward kinematics.

    Args:
        robot: The model the positions are for.
        positions: (P, n) configurations [rad or m].
        contact: (P,) contact flags (the caller decides them, e.g. with
            :func:`wipecli.medium.in_contact` on the surface-frame poses).
        ref: (P, 3) SDG points followed in contact [m]; all absent (NaN) if None.
    """
    poses = tcp_poses(robot, positions)
    quats = np.array([matrix_to_quat_xyzw(p[:3, :3]) for p in poses]).reshape(-1, 4)
    refs = np.full((len(poses), 3), np.nan) if ref is None else ref
    return TrajectoryToolPath(poses[:, :3, 3], quats, np.asarray(contact, dtype=bool), refs)
