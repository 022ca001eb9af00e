"""Another tool's trajectory read by joint name: ROS's ``JointTrajectory`` lists its joints
in any order, and often the robot's fixed joints beside the moving ones."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

from wipecli.errors import TrajectoryFileError
from wipecli.trajectory.trajectory import Trajectory


def by_joint_name(
    traj: Trajectory, names: Sequence[str], locked: Mapping[str, float], tolerance: float
) -> tuple[Trajectory, str | None]:
    """``traj`` with its columns in the order ``names`` gives, and the columns of joints
    the model holds fixed (``locked``) moved to ``locked_positions``; with a note of
    what was done, None where nothing was.

    A file whose joints are not ``names`` and such locked ones comes back as it is:
    :func:`~wipecli.validation.check_robot` names what does not match.

    Raises:
        TrajectoryFileError: a locked joint's column leaves the model's value by more
            than ``tolerance`` somewhere.
    """
    names = tuple(names)
    given = traj.joint_names
    fixed = [n for n in given if n not in names and n in locked]
    if given == names or set(given) - set(fixed) != set(names):
        return traj, None
    for name in fixed:
        column = traj.positions[:, given.index(name)]
        off = abs(column - locked[name])
        if float(off.max()) > tolerance:
            k = int(off.argmax())
            raise TrajectoryFileError(
                f"'{name}' is held at {locked[name]!r} in the robot model, but the file has "
                f"it at {float(column[k])!r} at point {k}",
                key_path=("points", k, "positions"),
                line=traj.line_of(("points", k, "positions")),
            )
    order = [given.index(n) for n in names]
    held = {n: float(traj.positions[0, given.index(n)]) for n in fixed}
    moved = replace(
        traj,
        joint_names=names,
        positions=traj.positions[:, order],
        velocities=traj.velocities[:, order],
        accelerations=traj.accelerations[:, order],
        locked_positions={**traj.locked_positions, **held},
    )
    done = []
    if [n for n in given if n in names] != list(names):
        done.append("lists the joints in another order than the robot model's")
    if fixed:
        done.append(f"has columns for joints the model holds fixed ({', '.join(fixed)})")
    return moved, f"joint_names {' and '.join(done)}: read by name"
