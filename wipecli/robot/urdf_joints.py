"""What wipecli needs of a URDF's joints beyond pinocchio's model of them.

pinocchio moves a mimic joint independently, names a joint's frame like the link when
the URDF names them alike (and then cannot look either up by name), and gives a
continuous joint two configuration entries; a URDF exporter may write a zero velocity
limit. Here the robot file's joints are checked against that, and the model mended,
each problem raised at the robot file's key that can fix it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from wipecli.errors import RobotFileError
from wipecli.robot.robot_file import RobotFile
from wipecli.robot.urdf import mimic_joints


def follow_mimicked(robot_file: RobotFile, locked_positions: dict[str, float]) -> set[str]:
    """A URDF joint that mimics another stays where that one puts it: locked beside a
    locked one, at multiplier × its position + offset (its home position may be left
    out, or must say the same); it cannot be locked beside an active one or be active.

    Returns:
        The locked joints whose positions follow another's.

    Raises:
        RobotFileError: at the key that breaks the rule, naming both joints.
    """
    followed = set()
    for name, (master, multiplier, offset) in mimic_joints(robot_file.urdf_path).items():
        sign = "-" if offset < 0 else "+"
        rule = (
            f"'{name}' mimics '{master}' in the URDF ({multiplier:g} × its position "
            f"{sign} {abs(offset):g})"
        )
        if name in robot_file.active_joints or master in robot_file.active_joints:
            moving = name if name in robot_file.active_joints else master
            where = ("active_joints", robot_file.active_joints.index(moving))
            msg = (
                f"{rule}: wipecli moves no joint with another; lock both (leave them out "
                "of active_joints)"
            )
            raise _error(robot_file, msg, where)
        if name not in locked_positions or master not in locked_positions:
            continue
        follows = multiplier * locked_positions[master] + offset
        if name in robot_file.home and not math.isclose(
            locked_positions[name], follows, rel_tol=0.0, abs_tol=1e-9
        ):
            msg = (
                f"{rule}: at home it is at {follows!r}, not {locked_positions[name]!r} "
                "(or leave it out of home)"
            )
            raise _error(robot_file, msg, ("home", name))
        locked_positions[name] = follows
        followed.add(name)
    return followed


def rename_joint_frames_named_like_links(model: Any, locked_ids: list[int]) -> None:
    """A URDF may name a joint like a link (Unitree's Z1: ``gripperStator``; SO-100:
    ``gripper``); pinocchio then has two frames of that name, and looking one up by
    name alone fails. The joint's frame gets ``_joint`` appended (then a number, while
    that is taken too), and so does a locked joint's name, which its frame takes once
    the joint is fixed: a frame name in a robot file means a link."""
    import pinocchio as pin

    names = [f.name for f in model.frames]
    links = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    for i, frame in enumerate(model.frames):
        if frame.type != pin.FrameType.BODY and frame.name in links:
            new, n = f"{frame.name}_joint", 1
            while new in names:
                n += 1
                new = f"{frame.name}_joint{n}"
            renamed = model.frames[i]
            renamed.name = new
            model.frames[i] = renamed
            names[i] = new
            if frame.type == pin.FrameType.JOINT and frame.parentJoint in locked_ids:
                model.names[frame.parentJoint] = new


def check_one_dof(model: Any, robot_file: RobotFile) -> None:
    """Every active joint is a revolute or prismatic joint with position limits.

    Raises:
        RobotFileError: at the joint in ``active_joints``; a continuous joint (pinocchio
            gives it two configuration entries, cos and sin) says how to plan with it.
    """
    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.names[j]
        if joint.nq == 1 and joint.nv == 1:
            continue
        where = ("active_joints", robot_file.active_joints.index(name))
        if joint.nq == 2 and joint.nv == 1:
            msg = (
                f"'{name}' is a continuous joint (no position limits); wipecli plans "
                "revolute and prismatic joints within their limits: lock it (leave it out "
                "of active_joints), or make it revolute with limits in a copy of the URDF"
            )
        else:
            msg = f"'{name}' moves in {joint.nv} directions; active joints must be one-DOF"
        raise _error(robot_file, msg, where)


def check_urdf_limits(
    robot_file: RobotFile,
    names: Sequence[str],
    lower: np.ndarray,
    upper: np.ndarray,
    velocity: np.ndarray,
    prismatic: Sequence[bool],
) -> None:
    """The URDF's limits of the robot's joints (base joints aside) can time a trajectory:
    lower below upper and a positive, finite velocity (exporters often write
    ``velocity="0"``).

    Raises:
        RobotFileError: at ``urdf``, naming the joint.
    """
    for i, name in enumerate(names):
        check_limit_order(robot_file, name, lower[i], upper[i])
        if not (math.isfinite(velocity[i]) and velocity[i] > 0):
            lowered = (
                "" if prismatic[i] else " (limits.revolute.velocity_max only lowers the URDF's)"
            )
            msg = (
                f"joint '{name}' of {robot_file.urdf_path.name} has velocity limit "
                f"{velocity[i]:g}; timing needs a positive one{lowered}: give it one in a "
                "copy of the URDF, or lock the joint"
            )
            raise _error(robot_file, msg, ("urdf",))


def check_limit_order(robot_file: RobotFile, name: str, low: float, high: float) -> None:
    """Joint ``name``'s URDF limits are in order, lower below upper.

    Raises:
        RobotFileError: at ``urdf``, naming the joint.
    """
    if low > high:
        msg = (
            f"joint '{name}' of {robot_file.urdf_path.name} has its lower limit {low:g} "
            f"above its upper limit {high:g}"
        )
        raise _error(robot_file, msg, ("urdf",))


def _error(robot_file: RobotFile, message: str, key_path: tuple) -> RobotFileError:
    return RobotFileError(message, file=robot_file.file, key_path=key_path)
