"""Damped-least-squares inverse kinematics of the TCP pose (Sec. 5.1, Eq. 7).

Each iteration takes the step q̇ = J⁺ ẋ + (I − J⁺ J) q̇₀ with J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹:
ẋ is the 6-D pose error of the ``tcp`` frame (position and ``R_cur log3(R_curᵀ R_des)``,
world frame), J the frame Jacobian in ``LOCAL_WORLD_ALIGNED`` with the frozen joints'
columns zeroed, λ² grows near singularities with the manipulability √det(J Jᵀ), and q̇₀
pulls towards a reference posture and out of the joint-limit margins. Steps are capped
in the max-norm and kept within the limits. The target's full orientation is kept: the
tool's free DOF (yaw) are the caller's to enumerate (Alg. 1), never the IK's.

The inner loop of path following (~10⁴ calls per plan): an iteration is one
``computeFrameJacobian`` and a 6x6 Cholesky solve. pinocchio is imported lazily.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wipecli.motion.kinematics import (
    ActiveJoints,
    active_joints,
    as_configuration,
    bounded_step,
    clamped_configuration,
    damped_step,
    max_joint_distance,
    null_space_motion,
    sample_configuration,
    unwound,
)
from wipecli.robot.model import RobotModel


@dataclass(frozen=True)
class IkOptions:
    """Tolerances and gains of the IK (Eq. 7).

    Attributes:
        position_tolerance_m: Success when the TCP origin is this close to the target's [m].
        aim_tolerance_m: Iterations go on until it is this close [m], while they make
            progress; success is still judged by ``position_tolerance_m``. A tool turning
            in place must stay put closer than the contact model's 0.1 mm below which a
            move pushes nothing: two solutions of the same point 0.1 mm apart each way
            would drag the whole footprint's content along their difference.
        orientation_tolerance_rad: ... and the rotation between them this small [rad].
        max_iterations: Iterations per start.
        max_step: Cap on each iteration's joint step, max-norm [rad or m].
        max_position_step_m: Cap on the position error one iteration corrects [m].
        max_orientation_step_rad: Cap on the orientation error one iteration corrects [rad].
        damping_min: λ² away from singularities.
        damping_max: λ² at a singularity (zero manipulability).
        manipulability_threshold: √det(J Jᵀ) below which λ² grows towards damping_max.
        posture_gain: Null-space pull towards the reference posture, per iteration.
        limit_gain: Null-space push out of a joint's limit margin, per iteration.
        limit_margin: Margin at each end of a joint's range, as a fraction of half the range.
        null_space_fade: Below this error (m + rad) q̇₀ shrinks in proportion (its leak
            through the damping would hold the error up).
        stall_iterations: A start is abandoned when its error (m + rad) is above
            ``stall_ratio`` times its value this many iterations before.
        stall_ratio: See ``stall_iterations``.
    """

    position_tolerance_m: float = 1e-4
    aim_tolerance_m: float = 2e-5
    orientation_tolerance_rad: float = 1e-3
    max_iterations: int = 100
    max_step: float = 0.2
    max_position_step_m: float = 0.1
    max_orientation_step_rad: float = 0.5
    damping_min: float = 1e-4
    damping_max: float = 1e-2
    manipulability_threshold: float = 0.005
    posture_gain: float = 0.05
    limit_gain: float = 0.5
    limit_margin: float = 0.1
    null_space_fade: float = 0.01
    stall_iterations: int = 10
    stall_ratio: float = 0.9


DEFAULT_OPTIONS = IkOptions()


class IkResult(NamedTuple):
    """Outcome of an IK solve.

    Attributes:
        q: Final configuration [rad or m], within the limits, read-only.
        success: Whether the TCP pose is within both tolerances.
        iterations: Iterations used (summed over all starts for the restarting solvers).
        position_error_m: Remaining TCP position error [m].
        orientation_error_rad: Remaining TCP orientation error [rad].
    """

    q: np.ndarray
    success: bool
    iterations: int
    position_error_m: float
    orientation_error_rad: float


def solve_ik_local(
    robot: RobotModel,
    target: np.ndarray,
    q_init: np.ndarray,
    movable: np.ndarray | None = None,
    *,
    q_posture: np.ndarray | None = None,
    options: IkOptions = DEFAULT_OPTIONS,
) -> IkResult:
    """Damped-least-squares IK (Eq. 7) from one start, e.g. the previous path point.

    Args:
        robot: The robot model (its ``data`` is used as scratch).
        target: Desired TCP pose in the world frame, 4x4 (TCP +z along the surface's
            −normal in contact, DESIGN §2.4; the yaw as the caller chose it).
        q_init: Start configuration [rad or m]; clamped into the limits first.
        movable: Boolean mask of the joints the IK may move; the others keep their
            ``q_init`` values. Default: all but a planar base's joints.
        q_posture: Reference posture of the null-space pull; default ``q_init``.
        options: Tolerances and gains.

    Returns:
        The result; ``success`` False (no exception) for an unreachable target.
    """
    setup = active_joints(robot, movable)
    p_des, r_des = _split_target(target)
    q = clamped_configuration(robot, q_init, setup)
    reference = q.copy() if q_posture is None else as_configuration(robot, q_posture)
    return _unwound(robot, _descend(robot, setup, p_des, r_des, q, reference, options), q, setup)


def solve_ik(
    robot: RobotModel,
    target: np.ndarray,
    q_init: np.ndarray,
    movable: np.ndarray | None = None,
    *,
    restarts: int = 0,
    rng: np.random.Generator | None = None,
    q_posture: np.ndarray | None = None,
    options: IkOptions = DEFAULT_OPTIONS,
    warm: IkResult | None = None,
) -> IkResult:
    """IK (Eq. 7) from the warm start ``q_init``, then from up to ``restarts`` random seeds.

    For nodes without a nearby warm start. Random seeds are uniform within the limits
    on the movable bounded joints; the other joints keep ``q_init``'s values. Arguments
    as for :func:`solve_ik_local`, except that the null-space pull defaults to each start.

    Args:
        restarts: Random seeds to try after the warm start fails.
        rng: Generator for the seeds; required when ``restarts`` > 0.
        warm: The result of :func:`solve_ik_local` from ``q_init`` with the same
            arguments, when the caller has it already (it is not solved again).

    Returns:
        The first success, else the failure closest to the target; iterations of all starts.

    Raises:
        ValueError: ``restarts`` > 0 without an ``rng``.
    """
    if restarts > 0 and rng is None:
        raise ValueError("random restarts need an np.random.Generator (rng)")
    best = warm
    if best is None:
        best = solve_ik_local(robot, target, q_init, movable, q_posture=q_posture, options=options)
    if best.success or restarts <= 0:
        return best
    setup = active_joints(robot, movable)
    p_des, r_des = _split_target(target)
    posture = None if q_posture is None else as_configuration(robot, q_posture)
    iterations = best.iterations
    for _ in range(restarts):
        seed = sample_configuration(robot, rng, setup.weight > 0, best.q)
        reference = seed.copy() if posture is None else posture
        result = _unwound(
            robot, _descend(robot, setup, p_des, r_des, seed, reference, options), q_init, setup
        )
        iterations += result.iterations
        if result.success or _total_error(result) < _total_error(best):
            best = result
        if result.success:
            break
    return best._replace(iterations=iterations)


def ik_solutions(
    robot: RobotModel,
    target: np.ndarray,
    q_seeds: Sequence[np.ndarray] | np.ndarray,
    movable: np.ndarray | None = None,
    *,
    rng: np.random.Generator,
    count: int = 8,
    attempts: int | None = None,
    min_distance_rad: float = 0.1,
    known: Sequence[np.ndarray] = (),
    options: IkOptions = DEFAULT_OPTIONS,
) -> Iterator[IkResult]:
    """Several distinct IK solutions (Eq. 7) of one target, for global (ladder-graph)
    search, one by one as they are found: a caller that takes the first good one
    leaves the rest unsearched (and the random generator as far as they got).

    Starts from each of ``q_seeds`` in turn, then from random seeds within the limits;
    a solution closer than ``min_distance_rad`` (max-norm over the movable joints) to
    one already found, or to one of ``known`` (solutions the caller has), is dropped.

    Args:
        robot: The robot model.
        target: Desired TCP pose in the world frame, 4x4.
        q_seeds: Start configurations tried first [rad or m]; the first also supplies
            the frozen and unbounded joints of the random seeds. At least one.
        movable: Boolean mask of the joints the IK may move (default: all but the base).
        rng: Generator for the random seeds.
        count: Solutions wanted at most.
        attempts: Starts tried at most, seeds included; default ``len(q_seeds) + 4 * count``.
        min_distance_rad: Solutions at least this far apart, max-norm [rad or m].
        known: Configurations the solutions must also be that far from.
        options: Tolerances and gains.

    Yields:
        Up to ``count`` successful results, in the order found.

    Raises:
        ValueError: ``q_seeds`` is empty or holds no configurations (on the first step).
    """
    seeds = [as_configuration(robot, s) for s in np.atleast_2d(np.asarray(q_seeds, dtype=float))]
    setup = active_joints(robot, movable)
    p_des, r_des = _split_target(target)
    mask = setup.weight > 0
    budget = attempts if attempts is not None else len(seeds) + 4 * count
    found: list[IkResult] = []
    taken = [np.asarray(k, dtype=float)[mask] for k in known]
    for attempt in range(budget):
        if len(found) >= count:
            break
        if attempt < len(seeds):
            start = clamped_configuration(robot, seeds[attempt], setup)
        else:
            start = sample_configuration(
                robot, rng, mask, clamped_configuration(robot, seeds[0], setup)
            )
        result = _descend(robot, setup, p_des, r_des, start, start.copy(), options)
        result = _unwound(robot, result, seeds[0], setup)
        if result.success and all(
            max_joint_distance(result.q[mask], other) >= min_distance_rad for other in taken
        ):
            found.append(result)
            yield result
            taken.append(result.q[mask])


def lift_motion(
    robot: RobotModel,
    q: np.ndarray,
    distance_m: float,
    movable: np.ndarray | None = None,
    options: IkOptions = DEFAULT_OPTIONS,
) -> np.ndarray:
    """The joint motion (first order, Eq. 7's damped J⁺) that moves the TCP ``distance_m``
    back along its own −z axis at a fixed orientation: off the surface it touches.

    How far the joints must move for a retract from ``q`` (or an approach to it): near a
    singularity, e.g. a Panda whose shoulder joints 1 and 3 are almost aligned, a
    5 cm lift takes 0.6 rad where another IK solution of the same pose takes 0.17.
    """
    import pinocchio as pin

    setup = active_joints(robot, movable)
    q = as_configuration(robot, q)
    jacobian = pin.computeFrameJacobian(
        robot.model, robot.data, q, robot.tcp_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    error = np.zeros(6)
    error[:3] = -distance_m * robot.data.oMf[robot.tcp_frame_id].rotation[:, 2]
    return damped_step(
        jacobian * setup.weight,
        error,
        np.zeros(len(q)),
        options.damping_min,
        options.damping_max,
        options.manipulability_threshold,
    )


def _descend(
    robot: RobotModel,
    setup: ActiveJoints,
    p_des: np.ndarray,
    r_des: np.ndarray,
    q: np.ndarray,
    reference: np.ndarray,
    options: IkOptions,
) -> IkResult:
    """Iterate Eq. 7 from ``q`` (modified in place) until within tolerance or stalled."""
    import pinocchio as pin

    model, data, frame = robot.model, robot.data, robot.tcp_frame_id
    lwa = pin.LOCAL_WORLD_ALIGNED
    o = options  # short: read on every iteration
    tol_p, tol_o = o.position_tolerance_m, o.orientation_tolerance_rad
    aim_p = min(o.aim_tolerance_m, tol_p)
    max_p, max_o = o.max_position_step_m, o.max_orientation_step_rad
    stall = max(o.stall_iterations, 1)
    error = np.empty(6)
    checkpoint = math.inf
    iteration = 0
    within: tuple[np.ndarray, float, float] | None = None  # the last pose within tolerance
    while True:
        jacobian = pin.computeFrameJacobian(model, data, q, frame, lwa)  # also sets oMf[frame]
        placement = data.oMf[frame]
        rotation = placement.rotation
        dp = p_des - placement.translation
        dw = pin.log3(rotation.T @ r_des)
        pos_err = math.sqrt(dp @ dp)
        ori_err = math.sqrt(dw @ dw)
        if pos_err <= tol_p and ori_err <= tol_o:
            within = (q.copy(), pos_err, ori_err)
        if (pos_err <= aim_p and ori_err <= tol_o) or iteration >= o.max_iterations:
            break
        if iteration % stall == 0:
            if pos_err + ori_err > o.stall_ratio * checkpoint:
                break
            checkpoint = pos_err + ori_err
        iteration += 1
        # ẋ: the pose error, capped so that a far target is approached in stages.
        error[:3] = dp if pos_err <= max_p else dp * (max_p / pos_err)
        error[3:] = rotation @ (dw if ori_err <= max_o else dw * (max_o / ori_err))
        q0 = null_space_motion(q, reference, setup, o.posture_gain, o.limit_gain, o.limit_margin)
        if pos_err + ori_err < o.null_space_fade:  # damping leaks q̇₀ into the task: fade it
            q0 *= (pos_err + ori_err) / o.null_space_fade
        q += bounded_step(
            q, jacobian, error, q0, setup,
            o.damping_min, o.damping_max, o.manipulability_threshold, o.max_step,
        )  # fmt: skip
        np.maximum(q, setup.lower, out=q)
        np.minimum(q, setup.upper, out=q)
    success = pos_err <= tol_p and ori_err <= tol_o
    if not success and within is not None:  # aiming closer lost it: go back
        q, pos_err, ori_err = within
        success = True
    q.setflags(write=False)
    return IkResult(q, success, iteration, pos_err, ori_err)


def _unwound(
    robot: RobotModel, result: IkResult, reference: np.ndarray, setup: ActiveJoints
) -> IkResult:
    """``result`` with its revolute joints turned by whole turns nearest ``reference``
    (:func:`~wipecli.motion.kinematics.unwound`): a random seed's solution, not a winding."""
    q = unwound(robot, result.q, as_configuration(robot, reference), setup.weight > 0)
    q.setflags(write=False)
    return result._replace(q=q)


def _split_target(target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    matrix = np.asarray(target, dtype=float)
    if matrix.shape != (4, 4) or not math.isfinite(matrix.sum()):
        raise ValueError(f"a target must be a finite 4x4 pose, got {matrix!r}")
    return matrix[:3, 3].copy(), matrix[:3, :3].copy()


def _total_error(result: IkResult) -> float:
    return result.position_error_m + result.orientation_error_rad
