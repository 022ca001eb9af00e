"""Stage 9: validate a trajectory, independently of the planner that made it (DESIGN §3).

Only the trajectory, the robot model, a collision check and the surfaces go in:
nothing of stages 2–8 is imported, so a trajectory another tool wrote is judged
by the same rules as our own.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from wipecli.errors import TrajectoryFileError
from wipecli.medium import in_contact_with_any
from wipecli.medium.contact import ContactSurface
from wipecli.robot.model import RobotModel
from wipecli.trajectory.kinematics import tcp_poses
from wipecli.trajectory.trajectory import Trajectory
from wipecli.validation.dense import (
    AWAY_KINDS,
    CollisionCheck,
    check_collisions,
    check_contact_flags,
    check_contact_segments,
    check_tcp_deviation,
    check_tool_path,
    geometric_contact,
    interior_samples,
    subdivisions,
)
from wipecli.validation.limits import (
    check_base_speed,
    check_limits,
    check_sideways_speed,
    check_times,
)
from wipecli.validation.report import ValidationReport, build_report

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Tolerances:
    """The bounds of DESIGN §3 Validation.

    Attributes:
        limit_relative: Relative slack on velocity and acceleration limits.
        sideways_speed_mps: Largest sideways base speed [m/s].
        step_m: Largest TCP step between checked configurations [m].
        step_rad: Largest joint step between checked configurations [rad or m].
        tcp_deviation_m: Largest TCP distance from ``ref`` in contact [m].
        tool_path_m: Largest stored-TCP distance from forward kinematics [m].
        tool_path_rad: Largest stored-TCP angle from forward kinematics [rad].
        locked_position: Largest difference of a locked joint from the model's [rad or m].
    """

    limit_relative: float = 0.01
    sideways_speed_mps: float = 1e-3
    step_m: float = 0.01
    step_rad: float = 0.01
    tcp_deviation_m: float = 0.01
    tool_path_m: float = 1e-3
    tool_path_rad: float = 1e-3
    locked_position: float = 1e-9


def validate(
    traj: Trajectory,
    robot: RobotModel,
    collides: CollisionCheck | None = None,
    surfaces: Mapping[str, ContactSurface] | None = None,
    *,
    tolerances: Tolerances = Tolerances(),
) -> ValidationReport:
    """Check a trajectory against limits, collisions and the tool-path tolerance.

    Limits on the stored points (positions; stored and divided-difference
    velocities and accelerations; sideways base speed; increasing times).
    Collisions and TCP deviation on the trajectory interpolated linearly in
    joint space (:mod:`wipecli.validation.dense`). With a tool path: TCP within
    ``tcp_deviation_m`` of ``ref`` in contact, contact flags agreeing with the
    geometry of ``surfaces``, stored TCP poses matching forward kinematics.

    Args:
        traj: The trajectory; ``joint_names`` must be the robot's.
        robot: The model it was planned for (locked joints as the trajectory's).
        collides: ``collides(q, index, in_contact) -> colliding pair names``
            (:data:`~wipecli.validation.dense.CollisionCheck`); collisions are not
            checked if None.
        surfaces: The task's surfaces by name (``wipecli.scene.Surface``, or anything
            with its ``transform``, ``size`` and ``reach``); contact flags are not
            checked if None or empty.
        tolerances: The bounds; DESIGN §3's by default.

    Returns:
        The verdict; ``ok`` is False when any check failed.

    Raises:
        TrajectoryFileError: the trajectory is for other joints or locked positions
            than the robot model, or too long a motion to check densely
            (:func:`check_sample_budget`).
    """
    start = time.perf_counter()
    check_robot(traj, robot, tolerances.locked_position)
    tol = tolerances
    found = check_times(traj)
    found += check_limits(traj, robot, tol.limit_relative)
    found += check_sideways_speed(traj, tol.sideways_speed_mps)
    found += check_base_speed(traj, robot, tol.limit_relative)

    poses = tcp_poses(robot, traj.positions)
    tcp = poses[:, :3, 3]
    counts = subdivisions(traj.positions, tcp, tol.step_m, tol.step_rad)
    check_sample_budget(traj, counts)
    samples = interior_samples(traj.positions, counts)
    tool_path = traj.tool_path
    if tool_path is not None:
        contact = np.asarray(tool_path.contact)
    elif surfaces:
        contact = in_contact_with_any(
            poses[:, :3, 3], poses[:, :3, 2], surfaces.values()
        )  # geometry decides
    else:
        contact = np.zeros(len(traj), dtype=bool)
        for s in traj.segments:
            contact[s.start : s.end + 1] |= s.kind == "contact"
    configurations = 0
    if collides is not None:
        collisions, configurations = check_collisions(collides, traj.positions, contact, samples)
        found += collisions
    worst: float | None = None
    if tool_path is not None and np.isfinite(np.asarray(tool_path.ref)).any():
        deviations, worst = check_tcp_deviation(robot, tcp, tool_path, samples, tol.tcp_deviation_m)
        found += deviations
    touching = contact
    if tool_path is not None:
        found += check_tool_path(tool_path, poses, tol.tool_path_m, tol.tool_path_rad)
        if surfaces:
            names: list[str | None] = [None] * len(traj)
            for s in traj.segments:  # a transit's points must not touch any surface
                name = None if s.kind in AWAY_KINDS else s.surface
                names[s.start : s.end + 1] = [name] * (s.end - s.start + 1)
            geometry = geometric_contact(poses, names, surfaces)
            found += check_contact_flags(contact, geometry)
            touching = geometry.touching
    _warn_of_long_contact_steps(tcp, touching)
    # where the tool touches, not where the file says so (a wrong flag is reported above)
    found += check_contact_segments(touching, traj.segments, tcp)
    report = build_report(found, worst, configurations)
    logger.info(
        "validated %d points (%d configurations checked for collision) in %.3f s: %s",
        len(traj), configurations, time.perf_counter() - start,
        "ok" if report.ok else f"{sum(report.counts.values())} violations {dict(report.counts)}",
    )  # fmt: skip
    return report


CONTACT_SPACING_M = 0.01
"""The most consecutive points in contact lie apart at the TCP (DESIGN §2.4) [m]."""


def _warn_of_long_contact_steps(tcp: np.ndarray, touching: np.ndarray) -> None:
    """Warn where consecutive points in contact are more than :data:`CONTACT_SPACING_M`
    apart at the TCP.

    DESIGN §2.4 has them at most 1 cm apart, and the replay assumes it: between two
    points it moves the footprint along the straight line, while the motion, linear in
    joint space, bends away from it the more, the longer the step. That is no
    violation of §3's checks (which follow the bent motion), so a warning.
    """
    both = touching[:-1] & touching[1:]
    steps = np.linalg.norm(np.diff(tcp, axis=0), axis=1)
    long = np.flatnonzero(both & (steps > CONTACT_SPACING_M + 1e-6))
    if len(long):
        i = int(long[np.argmax(steps[long])])
        logger.warning(
            "%d steps between consecutive points in contact are longer than %.0f cm (the "
            "longest %.2f cm, from point %d to %d): DESIGN §2.4 has them at most %.0f cm "
            "apart; a replay (wipe simulate, wipe plan's report) moves the footprint "
            "along the straight line between them",
            len(long), 100 * CONTACT_SPACING_M, 100 * float(steps[i]), i, i + 1,
            100 * CONTACT_SPACING_M,
        )  # fmt: skip


MAX_SAMPLES = 2_000_000
"""Most configurations the dense checks interpolate (about 180 MB for 11 joints): our
plans take 1.4 per point on the chopping board (TIAGo: 2 361 for 1 655 points) and 2.1
on the table (11 318 for 5 519); this many are a 20 km or 20 000 rad path at the
1 cm / 0.01 rad steps of DESIGN §3."""


def check_sample_budget(traj: Trajectory, counts: np.ndarray) -> None:
    """That the dense checks can interpolate ``traj`` at ``counts`` steps per interval.

    Raises:
        TrajectoryFileError: more than :data:`MAX_SAMPLES` configurations, naming the
            point that ends the longest move.
    """
    total = int(counts.sum())
    if total <= MAX_SAMPLES:
        return
    i = int(np.argmax(counts))
    move = np.abs(traj.positions[i + 1] - traj.positions[i])
    joint = int(np.argmax(move))
    raise TrajectoryFileError(
        f"validation checks the motion at every 1 cm of the TCP and 0.01 rad of a joint: "
        f"this trajectory would take {total} configurations, more than {MAX_SAMPLES}; its "
        f"longest move, from point {i} to {i + 1}, turns or moves "
        f"'{traj.joint_names[joint]}' by {float(move[joint]):g}",
        key_path=("points", i + 1, "positions"),
        line=traj.line_of(("points", i + 1, "positions")),
    )


def check_robot(traj: Trajectory, robot: RobotModel, tolerance: float) -> None:
    """That ``traj`` is for ``robot``: its joint names, and its locked joints held where the
    model holds them (within ``tolerance``).

    Raises:
        TrajectoryFileError: naming the key that does not match, and its line in the
            file ``traj`` was read from.
    """
    if tuple(traj.joint_names) != tuple(robot.joint_names):
        given, planned = list(traj.joint_names), list(robot.joint_names)
        extra = [n for n in given if n not in planned]
        missing = [n for n in planned if n not in given]
        held = [n for n in extra if n in robot.locked_positions]
        why = [
            f"it lacks {', '.join(missing)}" if missing else "",
            f"{', '.join(n for n in extra if n not in held)} "
            f"{'are' if len(extra) - len(held) > 1 else 'is'} no joint of the model"
            if len(extra) > len(held)
            else "",
        ]
        if not any(why):  # the same joints, in another order (the base first, if planar)
            why = [f"they must be in the order {planned}"]
        raise TrajectoryFileError(
            f"joint_names {given} are not the joints of robot '{robot.robot_file.name}': "
            + "; ".join(w for w in why if w),
            key_path=("joint_names",),
            line=traj.line_of(("joint_names",)),
            valid=planned,
        )
    for name, value in traj.locked_positions.items():
        model = robot.locked_positions.get(name)
        if model is None or abs(model - value) > tolerance:
            held = "is not a locked joint" if model is None else f"is locked at {model!r}"
            raise TrajectoryFileError(
                f"locked at {value!r}, but in the robot model '{name}' {held}",
                key_path=("locked_positions", name),
                line=traj.line_of(("locked_positions", name)),
            )
