"""``wipecli.simulate`` and ``wipecli.validate_file``: replay and check a trajectory file.

A replay runs the forward kinematics of the trajectory's positions through the
contact model over the task's particles, exactly as ``wipe plan`` computes its
own outcome, so a planned trajectory reproduces its reported performance.
"""

from __future__ import annotations

import contextlib
import logging
from dataclasses import replace
from pathlib import Path

import numpy as np

from wipecli.actions import ground
from wipecli.errors import GoalError, TrajectoryFileError
from wipecli.outcome.replay import contact_flags, replay_action, tool_samples
from wipecli.outcome.spans import ActionSpan
from wipecli.planning.file_labels import check_labels, file_spans, labelled_by_plan, matched_steps
from wipecli.planning.outcome import below_minimum, untouched
from wipecli.planning.particles import initial_particles
from wipecli.planning.result import ActionPlan, PlanResult
from wipecli.planning.setup import Setup, prepare
from wipecli.robot.model import BASE_JOINTS
from wipecli.symbolic import SymbolicPlan, plan_symbolic
from wipecli.task.task import Task
from wipecli.trajectory import Trajectory, load_trajectory
from wipecli.trajectory.joint_order import by_joint_name
from wipecli.validation import ValidationReport

log = logging.getLogger(__name__)


def _load(
    path: Path | str, task: Task, seed: int | None, particles: bool
) -> tuple[Task, Trajectory, SymbolicPlan, list[str]]:
    """The trajectory, the task as it was planned (its goal and seed, or the overrides:
    ``seed`` and the task's ``--goal``), that goal's symbolic plan, and the warnings to
    give once the file is accepted (what it does not record; its seed only when the
    ``particles`` are replayed: nothing else depends on it).

    Raises:
        TrajectoryFileError: the file is invalid or is for another task or robot.
        GoalError: the file's goal (or ``--goal``) is not one the task can have.
    """
    path = Path(path)
    trajectory = load_trajectory(path)
    # the robot first: a trajectory for another robot is the more telling mismatch
    if trajectory.robot is not None and trajectory.robot != task.robot.name:
        raise TrajectoryFileError(
            f"the trajectory is for robot '{trajectory.robot}', the task uses '{task.robot.name}'",
            file=path,
            key_path=("robot",),
            line=trajectory.line_of(("robot",)),
        )
    if trajectory.task is not None and trajectory.task != task.name:
        raise TrajectoryFileError(
            f"the trajectory is for task '{trajectory.task}', not '{task.name}'",
            file=path,
            key_path=("task",),
            line=trajectory.line_of(("task",)),
        )
    goal = task.goal_override
    notes = []
    if particles and seed is None and trajectory.seed is None:
        why = (
            "a CSV file does not"
            if path.suffix.lower() == ".csv"
            else "another tool's file, or wipe plan's for a task whose media and planner "
            "seeds differ"
        )
        notes.append(
            f"{path.name} records no seed ({why}): replaying over the task file's particles; "
            "give --seed for a plan made with one seed for all"
        )
    if goal is None and trajectory.goal is None:
        notes.append(
            f"{path.name} records no goal: replaying for the task's; give --goal for a plan "
            "made for another"
        )
    seed = seed if seed is not None else trajectory.seed
    if seed is not None:
        task = task.with_seed(seed)
    symbolic = None
    if goal is None and trajectory.goal is not None and task.spec.problem is not None:
        # a plan of the task's own problem: file records that problem's goal; planning
        # it on the problem generated from the task instead could choose another tool.
        # (A --goal plan of the same goal is replayed on the problem file all the same:
        # the file does not say where its goal came from.)
        with contextlib.suppress(GoalError):  # a problem file a --goal plan never read
            symbolic = plan_symbolic(task)
        if symbolic is not None and symbolic.goal != trajectory.goal:
            symbolic = None
    if symbolic is None:
        if goal is None and trajectory.goal is not None:
            task = task.with_goal(trajectory.goal, path, trajectory.line_of(("goal",)))
        symbolic = plan_symbolic(task)
    check_labels(trajectory, symbolic, path)
    return task, trajectory, symbolic, notes


def simulate(path: Path | str, task: Task, *, seed: int | None = None) -> PlanResult:
    """Replay a trajectory file over the task's particles (``wipe simulate``).

    The trajectory is validated as ``wipe validate`` does, so a replay of an
    invalid trajectory is reported as failed (its ``problems`` say why), as is one
    whose tool never touches a surface it should wipe, or whose performance is below
    the task's ``min_performance`` — the failures of ``wipe plan``.

    Args:
        path: ``trajectory.yaml`` or ``trajectory.csv`` (DESIGN §2.4).
        task: The task it is for (its ``--goal`` override, if any, applied).
        seed: Overrides the seed the file records.

    Raises:
        TrajectoryFileError: the file is invalid or does not fit the task.
        GoalError: the file's goal (or ``--goal``) is not one the task can have.
    """
    from wipecli.planning.wholebody import trajectory_tool_path

    task, trajectory, symbolic, setup = _replayed(path, task, seed, particles=True)
    validation, validation_s = _validation(trajectory, task, symbolic, setup, Path(path))
    scene = setup.scene
    media = {
        m.name: initial_particles(task, m.name, scene.surfaces[m.surface]) for m in task.spec.media
    }
    initial = dict(media)
    edges = {name: np.full(len(p), -1, dtype=np.int8) for name, p in media.items()}
    tool_path = trajectory_tool_path(setup.robot, trajectory)
    actions = []
    problems = [] if validation.failure is None else [validation.failure]
    spans = file_spans(trajectory, symbolic, Path(path))
    matched = matched_steps(symbolic, trajectory, spans, Path(path))
    for k, step in enumerate(symbolic.wiping_actions):
        # a step no contact run belongs to never touched its surface: replayed on no samples
        span = spans[matched.index(k)] if k in matched else ActionSpan(None, None, None, 0, -1)
        grounded = ground(task, step.name, step.args)
        surface = scene.surfaces[grounded.surface]
        samples = tool_samples(tool_path, surface, span.start, span.end)
        r_s = float(np.hypot(*grounded.tool.area_of_effect)) / 2.0
        before = media[grounded.medium.name]
        outcome = replay_action(
            grounded, surface, before, samples, r_s, edges[grounded.medium.name]
        )
        media[grounded.medium.name] = outcome.particles
        edges[grounded.medium.name] = np.array(outcome.exit_edges)
        actions.append(ActionPlan(grounded, None, None, r_s, span.start, span.end, before, outcome))
        if outcome.contact_samples == 0:
            problems.append(untouched(grounded))
    result = PlanResult(
        task=task,
        symbolic=symbolic,
        strategy="replay",
        cartesian=False,
        scene=scene,
        actions=tuple(actions),
        tool_path=tool_path,
        contact=contact_flags(tool_path, list(scene.surfaces.values())),
        initial=initial,
        final=media,
        timings_s={"validation": validation_s, **setup.timings_s},
        trajectory=trajectory,
        validation=validation,
    )
    shortfall = below_minimum(result.performance, task.spec.min_performance)
    return replace(result, problems=(*problems, *([shortfall] if shortfall else [])))


def validate_file(path: Path | str, task: Task, *, seed: int | None = None) -> ValidationReport:
    """Validate a trajectory file against the task's robot, scene and limits (``wipe validate``).

    ``seed`` and the task's ``--goal`` override what the file records (DESIGN §2.4; no
    check depends on the seed); the goal's symbolic plan decides which tool's geometry
    each action's points are checked with.
    """
    task, labelled, symbolic, setup = _replayed(path, task, seed, particles=False)
    return _validation(labelled, task, symbolic, setup, Path(path))[0]


def _replayed(
    path: Path | str, task: Task, seed: int | None, *, particles: bool
) -> tuple[Task, Trajectory, SymbolicPlan, Setup]:
    """A trajectory file read and checked against the task (:func:`_load`, the robot's
    joints), its segments labelled by the plan, and what replaying it needs loaded
    (``particles``: whether the medium's particles are replayed too)."""
    task, trajectory, symbolic, notes = _load(path, task, seed, particles)
    setup = prepare(task, whole_body=True)
    trajectory, read = _robot_joints(trajectory, setup, Path(path))
    notes += [read] if read else []
    labelled = labelled_by_plan(trajectory, task, symbolic, Path(path))
    # said once the file is accepted, not before an error it has nothing to do with
    for note in notes:
        log.warning("%s", note)
    _warn_elsewhere(trajectory, setup, task)
    return task, labelled, symbolic, setup


START_TOLERANCE = 0.01
"""How far [m or rad] a file's first base pose may lie from the task's start unremarked."""


def _warn_elsewhere(trajectory: Trajectory, setup: Setup, task: Task) -> None:
    """Warn when the file's base starts away from the task's ``robot.base``: the robot
    would have to get there first, which nothing in the file does."""
    robot = setup.robot
    base = [robot.joint_names.index(n) for n in BASE_JOINTS if n in robot.joint_names]
    if not base or not len(trajectory.positions):
        return
    first = np.asarray(trajectory.positions[0])[base]
    start = robot.home()[base]
    away = np.abs(first - start)
    turn = [k for k, i in enumerate(base) if robot.joint_names[i] == "base_yaw"]
    away[turn] = np.abs((first[turn] - start[turn] + np.pi) % (2.0 * np.pi) - np.pi)
    if np.max(away) > START_TOLERANCE:
        log.warning(
            "the trajectory's base starts at [%s], not at the task's robot.base [%s] (%s): "
            "it is checked and replayed from where it starts",
            ", ".join(f"{v:.3f}" for v in first),
            ", ".join(f"{v:.3f}" for v in start),
            task.file,
        )


def _validation(
    labelled: Trajectory, task: Task, symbolic: SymbolicPlan, setup: Setup, file: Path
) -> tuple[ValidationReport, float]:
    """Stage 9 on a trajectory file labelled by the plan
    (:func:`~wipecli.planning.file_labels.labelled_by_plan`): (verdict, time [s]); each
    point is checked with the tool of its plan step.

    Raises:
        TrajectoryFileError: what stage 9 cannot check (e.g. too long a motion), naming
            ``file``.
    """
    from wipecli.planning.wholebody import validate_trajectory

    try:
        return validate_trajectory(labelled, setup, task, symbolic)
    except TrajectoryFileError as e:
        if e.file is not None:
            raise
        raise TrajectoryFileError(
            e.message, file=file, key_path=e.key_path, line=e.line, valid=e.valid
        ) from e


def _robot_joints(
    trajectory: Trajectory, setup: Setup, file: Path
) -> tuple[Trajectory, str | None]:
    """The file's trajectory in the robot's joint order (:func:`by_joint_name`), checked to
    be the robot's joints with its locked joints where the model holds them; and the
    note of any reordering."""
    from wipecli.validation import Tolerances, check_robot

    robot, tolerance = setup.robot, Tolerances().locked_position
    try:
        trajectory, note = by_joint_name(
            trajectory, robot.joint_names, robot.locked_positions, tolerance
        )
        check_robot(trajectory, robot, tolerance)
    except TrajectoryFileError as e:  # they know the line, not the file
        raise TrajectoryFileError(
            e.message, file=file, key_path=e.key_path, line=e.line, valid=e.valid
        ) from e
    return trajectory, note
