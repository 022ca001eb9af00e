"""Joint-space pieces of the IK (Sec. 5.1, Eq. 7): DOF masks, seeds, the damped step.

The inverse kinematics (:mod:`wipecli.motion.ik`) moves only the joints a mask allows:
in contact TIAGo's base stands still (DESIGN §2.3), so its base joints are frozen; the
torso is held at the height set before wiping (too slow to follow the path, see
:mod:`~wipecli.planning.wholebody`), so the 7-DOF arm resolves the 6-D tool pose.
pinocchio is imported inside functions.
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from wipecli.robot.model import BASE_JOINTS, RobotModel


class ActiveJoints(NamedTuple):
    """A DOF mask with the limit data the IK needs, over all joints (read-only arrays).

    Attributes:
        weight: 1.0 for a movable joint, 0.0 for a frozen one.
        lower: Clamp bounds [rad or m]: the limits, ±inf for frozen joints (they stay put).
        upper: See ``lower``.
        middle: Centre of each movable bounded joint's range, 0 elsewhere [rad or m].
        half: Half of that range, 0 for frozen or unbounded joints [rad or m].
        inv_half: 1 / ``half``, 0 where ``half`` is 0.
        turns: True for a movable revolute joint whose limits span more than a full
            turn (a UR10's or Kinova's ±2π), which a whole turn leaves in the same pose.
    """

    weight: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    middle: np.ndarray
    half: np.ndarray
    inv_half: np.ndarray
    turns: np.ndarray


_ACTIVE: weakref.WeakKeyDictionary[RobotModel, dict[bytes | None, ActiveJoints]] = (
    weakref.WeakKeyDictionary()
)


def movable_joints(robot: RobotModel, base: bool = False) -> np.ndarray:
    """The joints the IK may move: every joint, with a planar base's joints only if ``base``.

    Args:
        robot: The robot model.
        base: Whether the base joints ``base_x``, ``base_y``, ``base_yaw`` may move (base
            placement checks); in contact they are frozen (DESIGN §2.3).

    Returns:
        A boolean mask over ``robot.joint_names``.
    """
    mask = np.ones(robot.nq, dtype=bool)
    if not base:
        mask &= np.array([name not in BASE_JOINTS for name in robot.joint_names])
    return mask


def active_joints(robot: RobotModel, movable: np.ndarray | None = None) -> ActiveJoints:
    """The mask ``movable`` (default :func:`movable_joints`) with its limit data, cached.

    Cached per robot and mask because the IK, the inner loop of path following, asks
    for it on every call.

    Raises:
        ValueError: ``movable`` is not one boolean per joint.
    """
    key = None if movable is None else np.asarray(movable, dtype=bool).tobytes()
    per_robot = _ACTIVE.setdefault(robot, {})
    active = per_robot.get(key)
    if active is None:
        active = per_robot[key] = _make_active(robot, movable)
    return active


def _make_active(robot: RobotModel, movable: np.ndarray | None) -> ActiveJoints:
    mask = movable_joints(robot) if movable is None else np.asarray(movable, dtype=bool)
    if mask.shape != (robot.nq,):
        raise ValueError(f"movable must be {robot.nq} booleans, got shape {mask.shape}")
    bounded = mask & np.isfinite(robot.lower) & np.isfinite(robot.upper)
    finite_lower = np.where(bounded, robot.lower, 0.0)
    finite_upper = np.where(bounded, robot.upper, 0.0)
    half = 0.5 * (finite_upper - finite_lower)
    revolute = np.zeros(robot.nq, dtype=bool)
    for j in range(1, robot.model.njoints):  # a prismatic joint [m] has no turns
        joint = robot.model.joints[j]
        revolute[joint.idx_q] = joint.shortname().startswith("JointModelR")
    arrays = (
        mask.astype(float),
        np.where(mask, robot.lower, -np.inf),
        np.where(mask, robot.upper, np.inf),
        0.5 * (finite_lower + finite_upper),
        half,
        np.divide(1.0, half, out=np.zeros_like(half), where=half > 0),
        bounded & revolute & (finite_upper - finite_lower > 2.0 * math.pi),
    )
    for array in arrays:
        array.setflags(write=False)
    return ActiveJoints(*arrays)


def as_configuration(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """A fresh float copy of ``q`` [rad or m], checked to be finite with one entry per joint.

    Raises:
        ValueError: Wrong length or a non-finite entry.
    """
    q = np.array(q, dtype=float)
    if q.shape != (robot.nq,) or not math.isfinite(q.sum()):
        raise ValueError(f"expected a finite configuration of {robot.nq} entries, got {q!r}")
    return q


def clamped_configuration(robot: RobotModel, q: np.ndarray, active: ActiveJoints) -> np.ndarray:
    """A checked copy of ``q`` (:func:`as_configuration`) clamped into the limits."""
    q = as_configuration(robot, q)
    np.maximum(q, active.lower, out=q)
    return np.minimum(q, active.upper, out=q)


def sample_configuration(
    robot: RobotModel, rng: np.random.Generator, movable: np.ndarray, q_fixed: np.ndarray
) -> np.ndarray:
    """A configuration drawn uniformly within the limits on the movable joints.

    Joints that are frozen, or movable but unbounded (the base joints), keep their value
    in ``q_fixed``.

    Args:
        robot: The robot model.
        rng: The random generator (never global state).
        movable: Boolean mask over ``robot.joint_names``.
        q_fixed: Configuration that supplies the frozen and unbounded joints [rad or m].

    Returns:
        A new configuration [rad or m].
    """
    q = np.array(q_fixed, dtype=float)
    bounded = np.asarray(movable, dtype=bool) & np.isfinite(robot.lower) & np.isfinite(robot.upper)
    q[bounded] = rng.uniform(robot.lower[bounded], robot.upper[bounded])
    return q


def unwound(
    robot: RobotModel, q: np.ndarray, reference: np.ndarray, movable: np.ndarray
) -> np.ndarray:
    """``q`` with each joint that can turn (:attr:`ActiveJoints.turns` of ``movable``)
    turned by whole turns to lie nearest ``reference`` within its limits: the same pose.
    IK from a random seed may land a turn away, and the transit to it then winds the
    joint round for nothing.

    Returns:
        A new configuration; a copy of ``q`` when no joint can turn.
    """
    q = np.array(q, dtype=float)
    (index,) = np.nonzero(active_joints(robot, movable).turns)
    if index.size == 0:
        return q
    nearest = np.round((np.asarray(reference)[index] - q[index]) / (2.0 * math.pi))
    # the nearest whole turn, else the next on either side, within the limits
    candidates = q[index] + 2.0 * math.pi * (nearest + np.array([[0.0], [-1.0], [1.0]]))
    inside = (candidates >= robot.lower[index]) & (candidates <= robot.upper[index])
    first = np.argmax(inside, axis=0)
    some = inside.any(axis=0)
    q[index[some]] = candidates[first, np.arange(index.size)][some]
    return q


def null_space_motion(
    q: np.ndarray,
    reference: np.ndarray,
    active: ActiveJoints,
    posture_gain: float,
    limit_gain: float,
    limit_margin: float,
) -> np.ndarray:
    """The secondary motion q̇₀ of Eq. 7 [rad or m per iteration]: posture and limit terms.

    q̇₀ = k_p (q_ref − q) − k_l ∇H(q), with H the squared intrusion into a margin of
    ``limit_margin`` times half the range at each end of a bounded joint's range (zero
    inside, so only joints near a limit are pushed back).
    """
    q0 = reference - q
    q0 *= posture_gain
    s = q - active.middle
    s *= active.inv_half
    # the same test as "any intrusion > 0"; on a handful of joints plain Python is quicker
    if max(map(abs, s.tolist())) > 1.0 - limit_margin:
        intrusion = np.abs(s) - (1.0 - limit_margin)
        q0 -= limit_gain * np.sign(s) * np.maximum(intrusion, 0.0) * active.half
    return q0


def damped_step(
    jacobian: np.ndarray,
    error: np.ndarray,
    q0: np.ndarray,
    damping_min: float,
    damping_max: float,
    manipulability_threshold: float,
) -> np.ndarray:
    """One step of Eq. 7, q̇ = J⁺ẋ + (I − J⁺J) q̇₀ with J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹, in one solve.

    Uses J⁺ẋ + (I − J⁺J) q̇₀ = Jᵀ(JJᵀ + λ²I)⁻¹ (ẋ − J q̇₀) + q̇₀. λ² is ``damping_min``
    unless the manipulability √det(JJᵀ) is below ``manipulability_threshold``, where it
    grows quadratically towards ``damping_max``.

    Args:
        jacobian: 6xn task Jacobian (frozen joints' columns zero), world-aligned.
        error: Task error ẋ, position [m] then rotation vector [rad], world frame.
        q0: Secondary joint motion q̇₀ (zero on frozen joints).
        damping_min: λ² away from singularities.
        damping_max: λ² at zero manipulability.
        manipulability_threshold: Manipulability below which the damping grows.

    Returns:
        The joint step q̇ [rad or m].
    """
    dposv = _cholesky_solver()
    jjt = jacobian @ jacobian.T
    rhs = error - jacobian @ q0
    jjt.flat[::7] += damping_min
    factor, y, _ = dposv(jjt, rhs)
    d = factor.diagonal().tolist()  # ≈ √det(JJᵀ): the Cholesky diagonal's product
    manipulability = d[0] * d[1] * d[2] * d[3] * d[4] * d[5]
    if manipulability < manipulability_threshold:
        ratio = 1.0 - manipulability / manipulability_threshold
        jjt.flat[::7] += (damping_max - damping_min) * ratio**2
        _, y, _ = dposv(jjt, rhs)
    dq = jacobian.T @ y
    dq += q0
    return dq


@functools.cache
def _cholesky_solver() -> Callable[..., tuple[np.ndarray, np.ndarray, int]]:
    """LAPACK's ``dposv`` (Cholesky factor and solve), imported once on first use."""
    from scipy.linalg.lapack import dposv

    return dposv


def bounded_step(
    q: np.ndarray,
    jacobian: np.ndarray,
    error: np.ndarray,
    q0: np.ndarray,
    active: ActiveJoints,
    damping_min: float,
    damping_max: float,
    manipulability_threshold: float,
    max_step: float,
) -> np.ndarray:
    """An Eq. 7 step (:func:`damped_step`) that respects the joint limits and a step cap.

    A joint at a limit that the task pulls outwards is left out; a joint the step would
    carry across a limit stops there (``q`` and ``error`` are updated in place for
    that part of the move) and the others re-solve for the rest, at most three times.
    The step is scaled to at most ``max_step`` in the max-norm [rad or m].

    Returns:
        The remaining joint step [rad or m]; ``q + step`` may still need clamping.
    """
    lower, upper = active.lower, active.upper
    weight = active.weight
    at_upper, at_lower = q >= upper, q <= lower
    # count_nonzero and Python's max: the same answers as any() and max() on a handful
    # of joints, without the cost of a numpy reduction (a third of an iteration's time)
    if np.count_nonzero(at_upper) or np.count_nonzero(at_lower):
        pull = jacobian.T @ error
        weight = np.where((at_upper & (pull > 0.0)) | (at_lower & (pull < 0.0)), 0.0, weight)
    for _ in range(3):
        dq = damped_step(
            jacobian * weight,
            error,
            q0 * weight,
            damping_min,
            damping_max,
            manipulability_threshold,
        )
        largest = max(map(abs, dq.tolist()))
        if largest > max_step:
            dq *= max_step / largest
        trial = q + dq
        crossing = (trial < lower) | (trial > upper)
        if not np.count_nonzero(crossing):
            break
        weight = np.where(crossing, 0.0, weight)
        stop = np.where(crossing, np.clip(trial, lower, upper) - q, 0.0)
        error -= jacobian @ stop
        q += stop
    return dq


def pose_error(robot: RobotModel, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """Distance of the TCP at ``q`` from a target pose.

    Args:
        robot: The robot model.
        q: Configuration [rad or m].
        target: Desired TCP pose in the world frame, 4x4.

    Returns:
        ``(position_error_m, orientation_error_rad)``: the distance of the TCP origin
        from the target's and the angle of ``R_cur.T @ R_des``.
    """
    import pinocchio as pin

    pose = robot.tcp_pose(q)
    target = np.asarray(target, dtype=float)
    position = float(np.linalg.norm(target[:3, 3] - pose[:3, 3]))
    orientation = float(np.linalg.norm(pin.log3(pose[:3, :3].T @ target[:3, :3])))
    return position, orientation


def max_joint_distance(q_a: np.ndarray, q_b: np.ndarray) -> float:
    """Max-norm distance between two configurations [rad or m]."""
    return float(np.max(np.abs(np.asarray(q_a) - np.asarray(q_b)))) if len(q_a) else 0.0
