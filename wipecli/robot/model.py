"""The robot's kinematic model for planning (DESIGN §2.3, §2.4), built with pinocchio.

The URDF's non-active joints are locked at the home posture (``buildReducedModel``).
A planar base becomes three joints ``base_x``, ``base_y`` (prismatic, world frame)
and ``base_yaw`` (revolute about z, unwrapped) in front of the URDF's joints, so
``q = [base_x, base_y, base_yaw, <active URDF joints in model order>]`` and
``nq == nv``. A fixed base is mounted at the task's ``[x, y, z, yaw]``. The TCP is
a frame ``tcp`` on the tool-mount frame. pinocchio is imported lazily.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from wipecli.errors import RobotFileError, unreadable
from wipecli.robot.robot_file import RobotFile, ToolMount
from wipecli.robot.urdf import UrdfError, build_model
from wipecli.robot.urdf_joints import (
    check_limit_order,
    check_one_dof,
    check_urdf_limits,
    follow_mimicked,
    rename_joint_frames_named_like_links,
)

BASE_JOINTS = ("base_x", "base_y", "base_yaw")
TCP_FRAME = "tcp"


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A robot ready for kinematics: reduced pinocchio model, limits and postures.

    Arrays are over ``joint_names`` (base joints first for a planar base) and
    read-only. ``data`` is a scratch workspace: one RobotModel per thread.

    Attributes:
        robot_file: The robot file it was built from.
        model: Reduced pinocchio model (with base joints and the ``tcp`` frame).
        data: pinocchio data for ``model``.
        joint_names: Names of the configuration's entries, in order.
        locked_positions: Locked URDF joints and their positions [rad or m].
        lower: Lower position limits [rad or m] (±inf for the base joints).
        upper: Upper position limits [rad or m].
        velocity: Planning velocity limits [rad/s or m/s], DESIGN §2.3.
        acceleration: Planning acceleration limits [rad/s² or m/s²], DESIGN §2.3.
        home_q: Home posture (base joints at the task's start pose).
        stowed_q: Stowed posture for base moves (base joints at the start pose).
        tool_mount: TCP pose in the tool-mount frame, 4x4.
        base_pose: The task's base pose: ``[x, y, yaw]`` (planar) or
            ``[x, y, z, yaw]`` (fixed) [m, rad].
        tcp_frame_id: Index of the ``tcp`` frame in ``model``.
    """

    robot_file: RobotFile
    model: Any
    data: Any
    joint_names: tuple[str, ...]
    locked_positions: Mapping[str, float]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    home_q: np.ndarray
    stowed_q: np.ndarray
    tool_mount: np.ndarray
    base_pose: tuple[float, ...]
    tcp_frame_id: int

    @property
    def nq(self) -> int:
        """Number of configuration entries (== number of velocity entries)."""
        return len(self.joint_names)

    def neutral(self) -> np.ndarray:
        """pinocchio's neutral configuration (all zeros; may lie outside the limits)."""
        return np.zeros(self.nq)

    def home(self) -> np.ndarray:
        """A fresh copy of the home configuration."""
        return self.home_q.copy()

    def stowed(self) -> np.ndarray:
        """A fresh copy of the stowed configuration."""
        return self.stowed_q.copy()

    def within_limits(self, q: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether ``q`` lies within the position limits (``tol`` in rad or m); ``q`` may
        also be a (P, n) array of configurations, which must all lie within them."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def tcp_pose(self, q: np.ndarray) -> np.ndarray:
        """TCP pose in the world frame at configuration ``q``, 4x4 homogeneous."""
        return self.frame_pose(q, self.tcp_frame_id)

    def frame_pose(self, q: np.ndarray, frame: int | str) -> np.ndarray:
        """Pose of a model frame (index or name) in the world frame at ``q``, 4x4."""
        import pinocchio as pin

        frame_id = self.model.getFrameId(frame) if isinstance(frame, str) else frame
        if frame_id >= self.model.nframes:
            raise KeyError(f"no frame {frame!r} in the model of {self.robot_file.name}")
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ValueError(f"expected a configuration of {self.nq} entries, got {q.shape}")
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, frame_id).homogeneous.copy()


def load_robot_model(
    robot_file: RobotFile,
    tool_mount: ToolMount | np.ndarray | Any | None = None,
    base_pose: Sequence[float] | None = None,
) -> RobotModel:
    """Build the planning model of a robot (DESIGN §2.3).

    Args:
        robot_file: The validated robot file.
        tool_mount: TCP pose in the tool-mount frame (a ToolMount, a 4x4 array or a
            pinocchio SE3); the robot file's default if None.
        base_pose: Start pose of the base: ``[x, y, yaw]`` for a planar base (only
            the start configuration's base joints) or ``[x, y, z, yaw]`` for a fixed
            base (the model's root placement) [m, rad]; zeros if None.

    Raises:
        RobotFileError: The URDF is unreadable, or the file names joints or frames
            the URDF lacks, or a posture is outside the joint limits.
    """
    planar = robot_file.base_type == "planar"
    n_base = 3 if planar else 4
    pose = tuple(float(v) for v in (base_pose if base_pose is not None else [0.0] * n_base))
    if len(pose) != n_base or not all(math.isfinite(v) for v in pose):
        raise RobotFileError(
            f"base pose must be {n_base} finite numbers, got {list(pose)}",
            key_path=("robot", "base"),
        )

    model, locked_positions = _kinematic_tree(robot_file, pose)
    tcp_in_mount = _as_matrix(tool_mount if tool_mount is not None else robot_file.tool_mount)
    tcp_frame_id = _add_tcp_frame(model, robot_file, tcp_in_mount)

    names = tuple(model.names[j] for j in range(1, model.njoints))
    check_one_dof(model, robot_file)
    lower, upper, velocity, acceleration = _limits(model, robot_file, planar)
    arm = slice(len(BASE_JOINTS) if planar else 0, None)
    prismatic = [
        model.joints[j].shortname().startswith("JointModelP") for j in range(1, model.njoints)
    ]
    check_urdf_limits(robot_file, names[arm], lower[arm], upper[arm], velocity[arm], prismatic[arm])
    model.lowerPositionLimit[:] = lower
    model.upperPositionLimit[:] = upper

    home_q = _posture(robot_file, "home", names, pose if planar else (), lower, upper)
    stowed_q = _posture(robot_file, "stowed", names, pose if planar else (), lower, upper)
    return RobotModel(
        robot_file=robot_file,
        model=model,
        data=model.createData(),
        joint_names=names,
        locked_positions=MappingProxyType(locked_positions),
        lower=_frozen(lower),
        upper=_frozen(upper),
        velocity=_frozen(velocity),
        acceleration=_frozen(acceleration),
        home_q=_frozen(home_q),
        stowed_q=_frozen(stowed_q),
        tool_mount=_frozen(tcp_in_mount),
        base_pose=pose,
        tcp_frame_id=tcp_frame_id,
    )


def _kinematic_tree(robot_file: RobotFile, pose: tuple[float, ...]) -> tuple[Any, dict]:
    """The URDF reduced to its active joints, behind the base joints or at the base pose."""
    import pinocchio as pin

    full = _urdf_model(robot_file)
    movable = [full.names[j] for j in range(1, full.njoints) if full.joints[j].nq > 0]
    for key in ("active_joints", "home", "stowed"):
        for i, name in enumerate(getattr(robot_file, key)):
            if name not in movable:
                where = (key, i) if key == "active_joints" else (key, name)
                msg = f"'{name}' is no movable joint of the URDF."
                raise _file_error(robot_file, msg, where, valid=movable)
    locked = [name for name in movable if name not in robot_file.active_joints]
    for name in robot_file.stowed:
        if name in locked:
            msg = f"'{name}' is locked (not in active_joints): it stays at its home position."
            raise _file_error(robot_file, msg, ("stowed", name), valid=robot_file.active_joints)
    locked_positions = {name: float(robot_file.home.get(name, 0.0)) for name in locked}
    followed = follow_mimicked(robot_file, locked_positions)
    for name, value in locked_positions.items():
        joint = full.joints[full.getJointId(name)]
        if joint.nq != 1:
            continue  # a continuous joint: any angle
        low, high = full.lowerPositionLimit[joint.idx_q], full.upperPositionLimit[joint.idx_q]
        check_limit_order(robot_file, name, low, high)
        if name in robot_file.home:
            _check_within(robot_file, value, low, high, ("home", name))
        elif name in followed and not _within(value, low, high):
            msg = (
                f"locked joint '{name}' mimics another in the URDF, whose home position "
                f"puts it at {value!r}, outside its joint limits [{low}, {high}]"
            )
            raise _file_error(robot_file, msg, ("home",))
        elif not _within(value, low, high):
            msg = (
                f"locked joint '{name}' has no home position, and the default 0 is "
                f"outside its joint limits [{low}, {high}]: give it one"
            )
            raise _file_error(robot_file, msg, ("home",))
    reference = _full_configuration(full, locked_positions)
    locked_ids = [full.getJointId(n) for n in locked]
    rename_joint_frames_named_like_links(full, locked_ids)
    reduced = pin.buildReducedModel(full, locked_ids, reference)

    root, parent, placement = pin.Model(), 0, pin.SE3.Identity()
    if robot_file.base_type == "planar":
        joints = (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ())
        for name, joint in zip(BASE_JOINTS, joints, strict=True):
            parent = root.addJoint(parent, joint, pin.SE3.Identity(), name)
    else:
        x, y, z, yaw = pose
        placement = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), np.array([x, y, z]))
    mount = root.addFrame(pin.Frame("base_mount", parent, 0, placement, pin.FrameType.OP_FRAME))
    return pin.appendModel(root, reduced, mount, pin.SE3.Identity()), locked_positions


def _add_tcp_frame(model: Any, robot_file: RobotFile, tcp_in_mount: np.ndarray) -> int:
    import pinocchio as pin

    name = robot_file.tool_mount_frame
    if not model.existFrame(name):
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        msg = f"no frame '{name}' in the URDF"
        raise _file_error(robot_file, msg, ("tool_mount_frame",), valid=links)
    mount_id = model.getFrameId(name)
    mount = model.frames[mount_id]
    placement = mount.placement * pin.SE3(tcp_in_mount)
    frame = pin.Frame(TCP_FRAME, mount.parentJoint, mount_id, placement, pin.FrameType.OP_FRAME)
    return int(model.addFrame(frame))


def _urdf_model(robot_file: RobotFile) -> Any:
    path = robot_file.urdf_path
    if (problem := unreadable(path)) is not None:
        raise _file_error(robot_file, f"URDF {problem}: {path}", ("urdf",))
    try:
        return build_model(path)
    except UrdfError as e:
        raise _file_error(robot_file, f"cannot read URDF {path}: {e}", ("urdf",)) from e


def _full_configuration(full: Any, positions: Mapping[str, float]) -> np.ndarray:
    """Neutral configuration of the URDF model with ``positions`` set (continuous joints too)."""
    import pinocchio as pin

    q = pin.neutral(full)
    for name, value in positions.items():
        joint = full.joints[full.getJointId(name)]
        if joint.nq == 2:  # continuous joint: (cos, sin)
            q[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            q[joint.idx_q] = value
    return q


def _limits(model: Any, robot_file: RobotFile, planar: bool) -> tuple[np.ndarray, ...]:
    """Position, velocity and acceleration limits per joint, by the rules of DESIGN §2.3."""
    rules = robot_file.limits
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    velocity = np.array(model.velocityLimit, dtype=float)
    acceleration = np.empty(model.nv)
    for j in range(1, model.njoints):
        i, name = model.joints[j].idx_v, model.names[j]
        if planar and name in BASE_JOINTS:
            lower[i], upper[i] = -np.inf, np.inf
            linear = name != "base_yaw"
            velocity[i] = rules.base_linear_velocity if linear else rules.base_yaw_velocity
            acceleration[i] = (
                rules.base_linear_acceleration if linear else rules.base_yaw_acceleration
            )
        elif model.joints[j].shortname().startswith("JointModelP"):  # PX/PY/PZ/unaligned
            acceleration[i] = rules.prismatic_acceleration
        else:
            velocity[i] = min(velocity[i], rules.revolute_velocity_max)
            acceleration[i] = rules.revolute_acceleration
    return lower, upper, velocity, acceleration


def _posture(
    robot_file: RobotFile,
    key: str,
    names: Sequence[str],
    base: Sequence[float],
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    posture = getattr(robot_file, key)
    q = np.array([*base, *(posture[n] for n in names[len(base) :])], dtype=float)
    for i, name in enumerate(names[len(base) :], start=len(base)):
        _check_within(robot_file, q[i], lower[i], upper[i], (key, name))
    return q


def _within(value: float, low: float, high: float) -> bool:
    return bool(low - 1e-9 <= value <= high + 1e-9)


def _check_within(
    robot_file: RobotFile, value: float, low: float, high: float, key_path: tuple[str, ...]
) -> None:
    """That a posture's ``value`` lies within the joint limits ``[low, high]``."""
    if not _within(value, low, high):
        raise _file_error(
            robot_file, f"{value} is outside the joint limits [{low}, {high}]", key_path
        )


def _as_matrix(mount: Any) -> np.ndarray:
    if isinstance(mount, ToolMount):
        return mount.matrix()
    if hasattr(mount, "homogeneous"):
        return np.array(mount.homogeneous, dtype=float)
    matrix = np.asarray(mount, dtype=float)
    if matrix.shape != (4, 4):
        raise ValueError(f"a tool mount must be a 4x4 transform, got shape {matrix.shape}")
    return matrix


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def _file_error(
    robot_file: RobotFile, message: str, key_path: tuple, valid: Sequence[str] = ()
) -> RobotFileError:
    return RobotFileError(message, file=robot_file.file, key_path=key_path, valid=valid)
