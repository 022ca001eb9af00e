"""``wipecli.plan``: the pipeline from a task to a predicted outcome (DESIGN §1).

Stages 2–8 — symbolic plan, grounding, coverage, SDG, then either the ideal
tool path (``--cartesian``) or whole-body resolution and timing — are timed as
the computation time; validation (stage 9) is timed apart; models, the
collision-pair filter and the planner's import are one-time set-up, reported
apart as well (DESIGN §3).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from typing import Any

import numpy as np

from wipecli.outcome.replay import contact_flags
from wipecli.outcome.spans import ActionSpan, owned_spans
from wipecli.planning.outcome import below_minimum, predict
from wipecli.planning.reasoning import Progress, Reasoned, reason
from wipecli.planning.result import PlanResult
from wipecli.planning.setup import Setup, prepare
from wipecli.task.schema import STRATEGIES
from wipecli.task.task import Task
from wipecli.toolpath.path import ToolPath, concatenate

log = logging.getLogger(__name__)


def plan(task: Task, *, cartesian: bool = False, progress: Progress | None = None) -> PlanResult:
    """Plan ``task`` and predict its outcome.

    Args:
        task: The loaded task (``load_task``), with any ``--seed``/``--goal`` applied.
        cartesian: Stop after the SDG and execute it with the ideal tool pose
            (``--cartesian``); otherwise resolve a validated whole-body trajectory.
        progress: Called with a short description as each stage starts.

    Raises:
        InputError: bad input found while planning (an unsatisfiable goal, a bad
            particle file); ``exit_code`` 2.
    """
    say = progress or (lambda _message: None)
    say("loading models")
    setup = prepare(task, whole_body=not cartesian, with_reach=not cartesian)
    strategy = task.spec.planner.strategy
    if strategy != "auto":
        return _plan(task, strategy, cartesian, setup, say)
    results = []
    for name in STRATEGIES:
        with _messages_named(name):
            results.append(_plan(task, name, cartesian, setup, say))
    best = max(results, key=_rank)
    alternatives = tuple(
        {
            "strategy": r.strategy,
            "performance": r.performance,
            "cartesian_distance_m": r.cartesian_distance_m,
            "execution_time_s": r.execution_time_s,
            "computation_time_s": r.timings_s["computation"],
            "valid": r.validation.ok if r.validation is not None else None,
            "ok": r.ok,
        }
        for r in results
    )
    timings = dict(best.timings_s)
    timings["computation"] = sum(r.timings_s["computation"] for r in results)
    return replace(best, alternatives=alternatives, timings_s=timings)


@contextmanager
def _messages_named(strategy: str) -> Iterator[None]:
    """Within it, wipecli's log messages start with ``strategy``: an ``auto`` plan runs all
    three, and a warning of one it does not keep must say whose it is."""
    previous = logging.getLogRecordFactory()

    def named(*args: Any, **kwargs: Any) -> logging.LogRecord:
        record = previous(*args, **kwargs)
        if record.name.startswith("wipecli"):
            record.msg = f"{strategy}: {record.msg}"
        return record

    logging.setLogRecordFactory(named)
    try:
        yield
    finally:
        logging.setLogRecordFactory(previous)


def _rank(result: PlanResult) -> tuple:
    """Best first by performance, then execution time (Cartesian: distance in contact)."""
    valid = result.validation is None or result.validation.ok
    tie = result.execution_time_s if result.execution_time_s is not None else 0.0
    return (valid, result.performance, -tie, -result.cartesian_distance_m)


def _plan(task: Task, strategy: str, cartesian: bool, setup: Setup, say: Progress) -> PlanResult:
    clock = time.perf_counter()
    reasoned = reason(task, strategy, setup.scene, setup.tcp_home, say)
    timings = dict(setup.timings_s)
    if cartesian:
        tool_path = concatenate([a.ideal for a in reasoned.actions])
        timings["computation"] = time.perf_counter() - clock
        ranges, offset = [], 0
        for a in reasoned.actions:
            ranges.append((offset, offset + len(a.ideal) - 1) if len(a.ideal) else None)
            offset += len(a.ideal)
        extra: dict = {}
    else:
        from wipecli.planning.wholebody import (
            resolve_whole_body,
            trajectory_tool_path,
            validate_trajectory,
        )

        body = resolve_whole_body(task, reasoned, setup, say)
        timings["computation"] = time.perf_counter() - clock
        say("validation")
        validation, timings["validation"] = validate_trajectory(
            body.trajectory, setup, task, reasoned.symbolic
        )
        tool_path = trajectory_tool_path(setup.robot, body.trajectory)
        spans = owned_spans(body.trajectory.segments)
        ranges = _match_spans(reasoned, spans)
        extra = {
            "trajectory": body.trajectory,
            "validation": validation,
            "motions": body.motions,
            "motion_stats": body.stats,
        }
    say("outcome")
    abandoned = None
    if "motions" in extra:  # counted as the report counts them: coverage nodes only
        abandoned = [
            m.abandon_note(a.sdg.coverage_ids)
            for m, a in zip(extra["motions"], reasoned.actions, strict=True)
        ]
    actions, final, problems = predict(reasoned, tool_path, ranges, abandoned)
    if "validation" in extra and not extra["validation"].ok:
        problems.insert(0, extra["validation"].failure)
    result = PlanResult(
        task=task,
        symbolic=reasoned.symbolic,
        strategy=strategy,
        cartesian=cartesian,
        scene=reasoned.scene,
        actions=actions,
        tool_path=tool_path,
        contact=_contact(tool_path, reasoned, extra.get("trajectory")),
        initial=dict(reasoned.initial),
        final=final,
        timings_s=timings,
        **extra,
    )
    shortfall = below_minimum(result.performance, task.spec.min_performance)
    if shortfall is not None:
        problems.append(shortfall)
    log.debug("planned %s with %s in %.3f s", task.name, strategy, timings["computation"])
    return replace(result, problems=tuple(problems))


def _contact(tool_path: ToolPath, reasoned: Reasoned, trajectory: object | None) -> np.ndarray:
    """The tool path's contact flags: the trajectory's own (per segment surface), else any."""
    if trajectory is not None:
        return np.array(trajectory.tool_path.contact)  # type: ignore[attr-defined]
    return contact_flags(tool_path, list(reasoned.scene.surfaces.values()))


def _match_spans(reasoned: Reasoned, spans: list[ActionSpan]) -> list[tuple[int, int] | None]:
    """Each reasoned action's [start, end] samples, taking the spans in plan order."""
    ranges: list[tuple[int, int] | None] = []
    queue = list(spans)
    for a in reasoned.actions:
        g = a.grounded
        label = (g.name, g.medium.name, a.surface.name)
        if queue and tuple(queue[0][:3]) == label:
            span = queue.pop(0)
            ranges.append((span.start, span.end))
        else:
            ranges.append(None)
    return ranges
