"""Another tool's trajectory read by joint name (trajectory/joint_order.py)."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.errors import TrajectoryFileError
from wipecli.trajectory import Trajectory
from wipecli.trajectory.joint_order import by_joint_name

ROBOT = ("base_x", "base_y", "base_yaw", "arm_1_joint")
LOCKED = {"head_1_joint": 0.0, "head_2_joint": -0.6}


def _file(names: tuple[str, ...], columns: dict[str, np.ndarray]) -> Trajectory:
    """A trajectory of 5 points with one column per name (velocity = 10 × position)."""
    positions = np.column_stack([columns[n] for n in names])
    return Trajectory(
        robot=None, task=None, goal=None, seed=None, joint_names=names, locked_positions={},
        positions=positions, velocities=10.0 * positions, accelerations=100.0 * positions,
        times=np.arange(5) * 0.1,
    )  # fmt: skip


COLUMNS = {
    **{n: np.linspace(0.0, 1.0, 5) + k for k, n in enumerate(ROBOT)},
    "head_1_joint": np.zeros(5),
}


def test_the_robots_own_order_is_left_as_it_is():
    traj = _file(ROBOT, COLUMNS)
    again, note = by_joint_name(traj, ROBOT, LOCKED, 1e-9)
    assert again is traj and note is None


def test_columns_in_another_order_and_a_fixed_joints_column_are_read_by_name():
    traj = _file(("head_1_joint", *reversed(ROBOT)), COLUMNS)
    read, note = by_joint_name(traj, ROBOT, LOCKED, 1e-9)
    assert read.joint_names == ROBOT
    np.testing.assert_array_equal(read.positions, np.column_stack([COLUMNS[n] for n in ROBOT]))
    np.testing.assert_array_equal(read.velocities, 10.0 * read.positions)
    np.testing.assert_array_equal(read.accelerations, 100.0 * read.positions)
    assert read.locked_positions == {"head_1_joint": 0.0}
    assert "another order" in note and "(head_1_joint)" in note


def test_a_fixed_joints_column_away_from_the_models_value_is_refused_at_its_point():
    off = dict(COLUMNS, head_1_joint=np.array([0.0, 0.0, 0.3, 0.3, 0.0]))
    with pytest.raises(TrajectoryFileError, match="held at 0.0 in the robot model") as info:
        by_joint_name(_file(("head_1_joint", *ROBOT), off), ROBOT, LOCKED, 1e-9)
    assert info.value.key_path == ("points", 2, "positions")
    steady = dict(COLUMNS, head_1_joint=np.full(5, 0.3))  # constant, but not where it is held
    with pytest.raises(TrajectoryFileError, match="file has it at 0.3 at point 0"):
        by_joint_name(_file(("head_1_joint", *ROBOT), steady), ROBOT, LOCKED, 1e-9)


def test_joints_that_are_not_the_robots_come_back_for_check_robot_to_name():
    unknown = dict(COLUMNS, gripper=np.zeros(5))
    traj = _file((*ROBOT, "gripper"), unknown)
    assert by_joint_name(traj, ROBOT, LOCKED, 1e-9) == (traj, None)
    short = _file(ROBOT[:3], COLUMNS)
    assert by_joint_name(short, ROBOT, LOCKED, 1e-9) == (short, None)
