"""Which of the plan's wiping steps each part of a trajectory file performs.

A replayed or validated file's contact runs are matched, in order, to the wiping steps
of the goal's symbolic plan (:func:`matched_steps`); a file whose segments name no
surface (a CSV file, DESIGN §2.4) or no action is labelled by the plan
(:func:`labelled_by_plan`), so that every point is checked and replayed with the tool
and surface of its step. Labels that fit no step, or that nothing tells apart, are
refused naming the segment.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from wipecli.actions import GroundedAction, ground
from wipecli.errors import TrajectoryFileError
from wipecli.outcome.spans import ActionSpan, action_spans, owned_spans, segment_owners
from wipecli.symbolic import PlanStep, SymbolicPlan
from wipecli.task.task import Task
from wipecli.toolpath.path import Segment
from wipecli.trajectory import Trajectory


def check_labels(trajectory: Trajectory, symbolic: SymbolicPlan, file: Path) -> None:
    """Every segment that names an action names a wiping step of the plan (its medium
    and surface too, where it names them), whatever its kind; one that names its medium
    names its surface, and the other way round."""
    for index, s in enumerate(trajectory.segments):
        if s.action is not None and (s.medium is None) != (s.surface is None):
            named, missing = ("medium", "surface") if s.surface is None else ("surface", "medium")
            raise TrajectoryFileError(
                f"a {s.kind} segment of {s.action} names its {named} but no {missing}: "
                "name both (or, as a CSV file does, neither)",
                file=file,
                key_path=("segments", index, missing),
                line=trajectory.line_of(("segments", index)),
            )
        if s.action is not None and not any(
            _fits(step, s.action, s.medium, s.surface) for step in symbolic.wiping_actions
        ):
            raise _label_error(trajectory, index, symbolic, file)


def _fits(step: PlanStep, action: str | None, medium: str | None, surface: str | None) -> bool:
    """Segment labels name ``step``: its action, and its medium and surface where given
    (a CSV file names the action alone)."""
    return (
        action == step.name and medium in (None, step.args[1]) and surface in (None, step.args[2])
    )


def _label_error(
    trajectory: Trajectory, index: int, symbolic: SymbolicPlan, file: Path, which: str = "a"
) -> TrajectoryFileError:
    """The error for segment ``index``, whose labels are not ``which`` (a, the next) step
    of the plan."""
    s = trajectory.segments[index]
    what = s.action if s.medium is None else f"{s.action}({s.medium}, {s.surface})"
    steps = symbolic.wiping_actions
    order = ""
    if which == "the next" and any(_fits(step, s.action, s.medium, s.surface) for step in steps):
        order = (
            f": the plan takes {', '.join(str(step) for step in steps)} in this order, and "
            "the file's contact runs come in another (give the goal it was planned for "
            "with --goal)"
        )
    key_path, line = _segment_where(trajectory, index, file)
    return TrajectoryFileError(
        f"a {s.kind} segment's action {what} is not {which} step of the plan for "
        f"{symbolic.goal}{order}",
        file=file,
        key_path=key_path,
        line=line,
        valid=[str(step) for step in steps],
    )


def _segment_where(trajectory: Trajectory, index: int, file: Path) -> tuple[tuple, int | None]:
    """The key and line of segment ``index``; a CSV file has no ``segments`` key, but a
    ``segment`` column, whose cell in the segment's first row the line is."""
    line = trajectory.line_of(("segments", index))
    return (("segment",) if file.suffix.lower() == ".csv" else ("segments", index)), line


def file_spans(trajectory: Trajectory, symbolic: SymbolicPlan, file: Path) -> list[ActionSpan]:
    """The trajectory's actions: its runs of contact segments, each with the segments it
    owns (:func:`~wipecli.outcome.spans.owned_spans`; none if it has segments but no
    contact run), or for a file without segments the whole file as the goal's
    one wiping action.

    Raises:
        TrajectoryFileError: a file without segments for a plan of several wiping
            actions, whose samples nothing tells apart.
    """
    spans = owned_spans(trajectory.segments)
    if spans or trajectory.segments:
        return spans  # with segments but no contact run, no action touches its surface
    steps = symbolic.wiping_actions
    if not steps:
        return []
    if len(steps) > 1:
        raise TrajectoryFileError(
            f"the file has no segments, so nothing tells which of its points belong to which "
            f"of the plan's {len(steps)} wiping actions for {symbolic.goal}; label its segments "
            "(the README's Trajectory file), or if it performs only one of them, give --goal "
            "for that one",
            file=file,
            key_path=("segments",),
            valid=[str(step) for step in steps],
        )
    step = steps[0]  # a file without segments: replayed with the goal's action
    return [ActionSpan(step.name, step.args[1], step.args[2], 0, len(trajectory) - 1)]


def matched_steps(
    symbolic: SymbolicPlan, trajectory: Trajectory, spans: list[ActionSpan], file: Path
) -> list[int]:
    """Per span, the index of its step among the plan's wiping actions: the next step of
    its action; a span without medium/surface (CSV) matches by action.

    Raises:
        TrajectoryFileError: a span is not the plan's next step of its action, or (CSV)
            names only an action that the plan takes again before the file's next span
            of another action (or at its end), so its points may be either step's (the
            later step's points would be in the same run); the error names the span's
            first segment.
    """
    steps = symbolic.wiping_actions
    matched: list[int] = []
    for span in spans:
        first = matched[-1] + 1 if matched else 0
        k = next(
            (
                k
                for k in range(first, len(steps))
                if _fits(steps[k], span.action, span.medium, span.surface)
            ),
            None,
        )
        if k is None:
            raise _label_error(
                trajectory, _first_segment(trajectory, span), symbolic, file, "the next"
            )
        matched.append(k)
    for i, (span, k) in enumerate(zip(spans, matched, strict=True)):
        again = next((j for j in range(k + 1, len(steps)) if steps[j].name == steps[k].name), None)
        if span.medium is not None or again is None:
            continue
        if i + 1 < len(spans) and matched[i + 1] < again:
            continue
        index = _first_segment(trajectory, span)
        key_path, line = _segment_where(trajectory, index, file)
        raise TrajectoryFileError(
            f"the file names only its contact segments' action, and the plan for "
            f"{symbolic.goal} takes {steps[k].name} again ({steps[k]}, then {steps[again]}) "
            "before the file's next contact of another action: nothing tells their points "
            "apart; replay the YAML file, whose segments name their medium and surface",
            file=file,
            key_path=key_path,
            line=line,
        )
    return matched


def _first_segment(trajectory: Trajectory, span: ActionSpan) -> int:
    """The index of a span's first contact segment (the span may own more before it)."""
    return next(
        i
        for i, s in enumerate(trajectory.segments)
        if s.kind == "contact" and span.start <= s.start <= span.end
    )


def _grounded(
    task: Task, symbolic: SymbolicPlan, trajectory: Trajectory, spans: list[ActionSpan], file: Path
) -> list[GroundedAction]:
    """Each span's plan step (:func:`matched_steps`), grounded, in order."""
    steps = symbolic.wiping_actions
    return [
        ground(task, steps[k].name, steps[k].args)
        for k in matched_steps(symbolic, trajectory, spans, file)
    ]


def labelled_by_plan(
    trajectory: Trajectory, task: Task, symbolic: SymbolicPlan, file: Path
) -> Trajectory:
    """A file whose segments name no surface (a CSV file, DESIGN §2.4), labelled by the plan.

    Each run of contact segments of one action is the plan's next step of that
    action (as the replay matches them); every other segment takes the labels of
    the run it belongs to (:func:`~wipecli.outcome.spans.segment_owners`: a retract
    the run it lifts off from, as the planner labels it), and a base move, which is
    no action's, those of the next run (the last after the last).
    Validation then checks each point against the surface and with the tool of
    its step, as it does for a YAML file. A file without segments stays as it is:
    the plan then has one wiping action (:func:`file_spans` refuses it otherwise).
    """
    segments = trajectory.segments
    if not segments:
        file_spans(trajectory, symbolic, file)  # a plan of several actions needs them told apart
        return trajectory
    if not any(s.action for s in segments) and any(s.kind == "contact" for s in segments):
        segments = _goal_action(trajectory, symbolic, file)
        trajectory = replace(trajectory, segments=segments)
    spans = action_spans(segments)
    if not spans:
        return trajectory
    steps = _grounded(task, symbolic, trajectory, spans, file)  # every run is a step of the plan
    if any(s.surface is not None for s in segments):
        return trajectory
    labelled = []
    for segment, owner in zip(segments, segment_owners(segments), strict=True):
        k = owner
        if k is None:  # a base move: checked with the tool carried to the next run
            after = [i for i, span in enumerate(spans) if span.start > segment.end]
            k = after[0] if after else len(spans) - 1
        step = steps[k]
        labelled.append(
            replace(segment, action=step.name, medium=step.medium.name, surface=step.surface)
        )
    return replace(trajectory, segments=tuple(labelled))


def _goal_action(trajectory: Trajectory, symbolic: SymbolicPlan, file: Path) -> tuple[Segment, ...]:
    """The segments of a file whose segments name no action, its contact segments labelled
    with the plan's one wiping action (as a file without segments is replayed).

    Raises:
        TrajectoryFileError: the plan has several wiping actions, which nothing in the
            file tells apart, or none.
    """
    steps = symbolic.wiping_actions
    if not steps:
        key_path, line = _segment_where(trajectory, 0, file)
        raise TrajectoryFileError(
            f"the file has contact segments, but the plan for {symbolic.goal} wipes nothing "
            "(its goal holds already, or takes no wiping action); give --goal for the one "
            "it performs",
            file=file,
            key_path=key_path,
            line=line,
        )
    if len(steps) > 1:
        key_path, line = _segment_where(trajectory, 0, file)
        raise TrajectoryFileError(
            f"the file's segments name no action, so nothing tells which of the plan's "
            f"{len(steps)} wiping actions for {symbolic.goal} its contact points belong to; "
            "label its contact segments with their action (the README's Trajectory file), or "
            "if it performs only one of them, give --goal for that one",
            file=file,
            key_path=key_path,
            line=line,
            valid=[str(step) for step in steps],
        )
    name = steps[0].name
    return tuple(replace(s, action=name) if s.kind == "contact" else s for s in trajectory.segments)
