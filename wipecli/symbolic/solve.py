"""Stage 2, symbolic reasoning (Sec. 3): task + goal → a :class:`SymbolicPlan`.

The goal precedence is ``--goal``, then the task's ``problem:`` file, then its
``goal`` (DESIGN §2.2). A ``--goal`` or ``goal`` is planned on the problem
generated from the task (:mod:`wipecli.symbolic.problem`); a ``problem:`` file
is planned as written, after checking that its objects are the task's. Every
failure is a :class:`~wipecli.errors.GoalError` (exit code 2) that says where
the goal came from and, for an unreachable goal, why.
"""

from __future__ import annotations

import logging
import re
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wipecli.errors import GoalError, KeyPath, nearest_line
from wipecli.symbolic import engine
from wipecli.symbolic.domain import DomainInfo, domain_file, load_domain, read_text
from wipecli.symbolic.explain import unreachable_reasons
from wipecli.symbolic.goal import GoalOrigin, check_goal, parse_goal
from wipecli.symbolic.order import step_order
from wipecli.symbolic.plan import TOOL_ACTIONS, WIPING_ACTIONS, PlanStep, SymbolicPlan
from wipecli.symbolic.problem import (
    SECTION_TYPES,
    Atom,
    TaskObjects,
    initial_facts,
    problem_pddl,
    render_atom,
    render_goal,
    task_objects,
)
from wipecli.task.task import named_path

if TYPE_CHECKING:
    from wipecli.task.schema import TaskSpec
    from wipecli.task.task import Task

log = logging.getLogger(__name__)


def plan_symbolic(task: Task) -> SymbolicPlan:
    """Plan the goal of a loaded task (its ``--goal`` override, ``problem:`` or ``goal``).

    Raises:
        GoalError: see :func:`solve_goal`.
    """
    return solve_goal(
        task.spec,
        task.folder,
        task.goal_override,
        task.file,
        task_lines=task.key_lines,
        override_file=task.goal_override_file,
        override_line=task.goal_override_line,
    )


def solve_goal(
    spec: TaskSpec,
    folder: Path,
    goal_override: str | None = None,
    task_file: Path | None = None,
    *,
    task_lines: Mapping[KeyPath, int] | None = None,
    override_file: Path | None = None,
    override_line: int | None = None,
) -> SymbolicPlan:
    """Find the symbolic plan for a task's goal with unified-planning's pyperplan engine.

    Args:
        spec: The task.
        folder: The folder that ``domain:`` and ``problem:`` paths are relative to.
        goal_override: A goal that replaces the task's (``--goal``), PDDL syntax.
        task_file: The task file, named in error messages.
        task_lines: The line of each key of the task file, for its error messages.
        override_file: The trajectory file ``goal_override`` was read from (a replay),
            named in its error messages; None for ``--goal``.
        override_line: The line of that file's ``goal`` key.

    Returns:
        A shortest plan; among several, the one that follows the goal's order
        and the task's tool order (:mod:`wipecli.symbolic.order`), so the same
        task always gives the same plan.

    Raises:
        GoalError: no goal; a goal that does not parse or names an unknown
            predicate or object, or an object of the wrong type; a task object
            named like one of the domain's types, predicates or actions; a domain or
            problem file that cannot be read, does not parse or does not match
            the task; or a goal that cannot be achieved (with the reasons found).
    """
    folder = Path(folder)
    objects = task_objects(spec, task_file)
    path, key_path = domain_file(spec.domain, folder)
    domain = load_domain(path, task_file, key_path)
    lines = task_lines or {}
    _check_reserved(spec, domain, task_file, lines)
    if goal_override is not None:  # --goal replaces problem: and goal entirely
        origin = (
            GoalOrigin("--goal")
            if override_file is None
            else GoalOrigin("trajectory", override_file, ("goal",), override_line)
        )
        goal = check_goal(parse_goal(goal_override, origin), domain, objects, origin)
    elif spec.problem is not None:
        path = named_path(folder, spec.problem)
        return _solve_problem_file(spec, path, task_file, domain, objects)
    elif spec.goal is not None:
        origin = GoalOrigin("goal", task_file, ("goal",), nearest_line(lines, ("goal",)))
        goal = check_goal(parse_goal(spec.goal, origin), domain, objects, origin)
    else:
        raise GoalError(
            "the task has no goal: give 'goal' (e.g. (absorbed water table)), "
            "a 'problem' PDDL file, or --goal.",
            file=task_file,
            key_path=("goal",),
        )
    text = problem_pddl(spec, render_goal(goal, objects), domain=domain.name)
    init = initial_facts(spec)
    typed = [(name, objects.types[name.lower()]) for name in objects.names]
    try:
        problem = engine.build_problem(domain.up_domain, spec.name, typed, init, goal)
    except Exception as e:  # unified-planning's, for a type or predicate the domain lacks
        raise GoalError(
            f"the problem generated from the task does not fit the PDDL domain {domain.file}; "
            "it needs the types tool, surface, medium and the predicates on, liquid, granular, "
            f"can-absorb, can-push, hand-free ({type(e).__name__}: {e}).",
            file=task_file,
            key_path=key_path,
        ) from e
    return _plan(spec, domain, objects, goal, origin, problem, text, init)


def _check_reserved(
    spec: TaskSpec, domain: DomainInfo, task_file: Path | None, lines: Mapping[KeyPath, int]
) -> None:
    """No tool, surface or medium is named like a type, predicate or action of the domain
    (PDDL names are case-insensitive and share one namespace in unified-planning)."""
    reserved = {
        **{name: "a type" for name in domain.parents if name != "object"},
        **{name: "a predicate" for name in domain.predicates},
        **{name: "an action" for name in domain.actions},
    }
    for section, _ in SECTION_TYPES:
        for index, item in enumerate(getattr(spec, section)):
            what = reserved.get(item.name.lower())
            if what is not None:
                key_path = (section, index, "name")
                raise GoalError(
                    f"'{item.name}' is the name of {what} of the PDDL domain {domain.file.name}; "
                    "a tool, surface or medium needs another name. The domain's names are: "
                    f"{', '.join(sorted(reserved))}.",
                    file=task_file,
                    key_path=key_path,
                    line=nearest_line(lines, key_path),
                )


def _solve_problem_file(
    spec: TaskSpec,
    path: Path,
    task_file: Path | None,
    domain: DomainInfo,
    objects: TaskObjects,
) -> SymbolicPlan:
    origin = GoalOrigin("problem", path)
    text = read_text(path, task_file, ("problem",), "PDDL problem")
    try:
        problem = engine.parse_problem(domain.text, text)
    except Exception as e:  # the parser's exceptions have no common base
        message, line = engine.parse_error(e)
        raise origin.error(f"the PDDL problem does not parse: {message}", line=line) from e
    code = "\n".join(line.split(";", 1)[0] for line in text.splitlines())  # comments out
    named = re.search(r"\(\s*:domain\s+([^\s()]+)\s*\)", code, re.IGNORECASE)
    if named is not None and named.group(1).lower() != domain.name.lower():
        raise origin.error(
            f"the problem is for domain '{named.group(1)}', not '{domain.name}' "
            f"({domain.file.name})."
        )
    try:
        names, init, goal = engine.problem_facts(problem)
    except ValueError as e:
        raise origin.error(f"the problem's goal is not supported: {e}.") from e
    if not goal:
        raise origin.error("the problem has no goal; give one in its (:goal ...).")
    _check_problem_objects(names, init, spec, objects, origin)
    check_goal(goal, domain, objects, origin)
    return _plan(spec, domain, objects, goal, origin, problem, text, init, present=set(names))


_STATIC = ("liquid", "granular", "can-absorb", "can-push")
"""Predicates of the initial state that the task file decides and no action changes."""


def _check_problem_objects(
    names: dict[str, str],
    init: tuple[Atom, ...],
    spec: TaskSpec,
    objects: TaskObjects,
    origin: GoalOrigin,
) -> None:
    # The plan's objects become SDG actions on the task's geometry, so the
    # problem must speak about the task's objects, and put media where they are.
    for name, type_name in names.items():
        task_type = objects.types.get(name)
        if task_type is None:
            raise origin.error(
                f"object '{name}' of the problem is not in the task; a problem's objects must "
                "be the task's tools, surfaces and media.",
                valid=objects.names,
            )
        if task_type != type_name:
            raise origin.error(
                f"object '{name}' is a {type_name} in the problem but a {task_type} in the task."
            )
    surface_of = {m.name.lower(): m.surface.lower() for m in spec.media}
    for fact in init:
        if fact[0] == "on" and len(fact) == 3 and surface_of.get(fact[1]) not in (None, fact[2]):
            raise origin.error(
                f"the problem states {render_atom(fact, objects)}, but the task puts medium "
                f"'{objects.spell(fact[1])}' on surface '{objects.spell(surface_of[fact[1]])}'."
            )
    # what a medium is and what a tool can do come from the task file, which the
    # geometric stages read: the problem must state exactly that of its objects
    present = set(names)
    task_facts = {f for f in initial_facts(spec) if f[0] in _STATIC and set(f[1:]) <= present}
    stated = {f for f in init if f[0] in _STATIC}
    rule = "a problem states the media's kinds and the tools' abilities as the task file does."
    lacking, extra = sorted(task_facts - stated), sorted(stated - task_facts)
    if lacking:
        raise origin.error(
            f"the problem's (:init ...) lacks {render_atom(lacking[0], objects)}, which the "
            f"task file states; {rule}"
        )
    if extra:
        raise origin.error(
            f"the problem states {render_atom(extra[0], objects)}, which the task file does "
            f"not; {rule}"
        )


def _check_executable(
    actions: tuple[PlanStep, ...],
    domain: DomainInfo,
    goal: str,
    spec: TaskSpec,
    objects: TaskObjects,
) -> None:
    """Refuse a plan with a step that wipecli cannot carry out, at that action in the
    domain file: a domain of the user's own may name its actions otherwise, give a
    wiping action other parameters than ``(?t - tool ?m - medium ?s - surface)``, or
    let it wipe a medium off a surface it is not on or with a tool that cannot."""
    known = WIPING_ACTIONS + TOOL_ACTIONS
    for step in actions:
        if step.name not in known:
            raise GoalError(
                f"the plan for goal {goal} takes action '{step.name}' ({step}), which wipecli "
                "cannot carry out: it executes only the actions of its library, so a domain "
                "of your own must name them as tasks/domain.pddl does",
                file=domain.file,
                line=_action_line(domain, step.name),
                valid=known,
            )
        if step.is_wiping:
            problem = _wiping_step_problem(step, spec, objects)
            if problem is not None:
                raise GoalError(
                    f"the plan for goal {goal} takes {step}, {problem}",
                    file=domain.file,
                    line=_action_line(domain, step.name),
                )


def _action_line(domain: DomainInfo, name: str) -> int | None:
    """The line of the domain file that declares action ``name`` (comments aside)."""
    action = re.compile(rf"\(\s*:action\s+{re.escape(name)}(?=[\s()]|$)", re.I)
    lines = domain.text.splitlines()
    return next((n for n, text in enumerate(lines, 1) if action.search(text.split(";")[0])), None)


_ABILITY = {"absorb": "can_absorb", "collect": "can_push", "skim": "can_push"}
"""The tool's list of medium kinds that a wiping action needs the medium's kind in."""


def _wiping_step_problem(step: PlanStep, spec: TaskSpec, objects: TaskObjects) -> str | None:
    """Why the action library cannot ground a wiping step of a domain of the user's own,
    or None; the shipped domain's preconditions rule each case out."""
    wanted = ("tool", "medium", "surface")
    types = tuple(objects.types.get(a.lower()) for a in step.args)
    if types != wanted:
        return (
            f"whose parameters are ({', '.join(t or '?' for t in types)}): wipecli's wiping "
            "actions take (?t - tool ?m - medium ?s - surface) in that order, as in "
            "tasks/domain.pddl."
        )
    tool = next(t for t in spec.tools if t.name.lower() == step.args[0].lower())
    medium = next(m for m in spec.media if m.name.lower() == step.args[1].lower())
    if medium.surface.lower() != step.args[2].lower():
        return (
            f"but the task puts medium '{medium.name}' on surface '{medium.surface}': "
            "wipecli wipes a medium only where it lies (tasks/domain.pddl's actions need "
            "(on ?m ?s))."
        )
    ability = _ABILITY[step.name]
    if medium.kind not in getattr(tool, ability):
        return (
            f"but the task's tool '{tool.name}' has no {medium.kind} in {ability} "
            f"({', '.join(getattr(tool, ability)) or 'empty'}): tasks/domain.pddl's "
            f"{step.name} needs the tool's ability for the medium."
        )
    return None


def _plan(
    spec: TaskSpec,
    domain: DomainInfo,
    objects: TaskObjects,
    goal: tuple[Atom, ...],
    origin: GoalOrigin,
    problem: Any,
    text: str,
    init: tuple[Atom, ...],
    present: set[str] | None = None,
) -> SymbolicPlan:
    goal_text = render_goal(goal, objects)
    start = time.perf_counter()
    try:
        steps = engine.shortest_plan(problem, step_order(goal, init, domain, objects))
    except Exception as e:  # pyperplan and unified-planning raise many kinds
        said = " ".join(str(e).split()) or type(e).__name__
        if len(said) > 300:
            said = said[:300] + " ..."
        if spec.domain is None:
            raise origin.error(f"the planner failed on goal {goal_text}: {said}") from e
        # the shipped domain plans; a domain of one's own may use what pyperplan lacks
        raise GoalError(
            f"the planner failed on goal {goal_text} with this domain ({said}); wipecli's "
            "planner (pyperplan) plans STRIPS domains with types: no negative "
            "preconditions, conditional effects, disjunctions or numbers.",
            file=domain.file,
        ) from e
    log.debug("symbolic plan for %s in %.3f s", goal_text, time.perf_counter() - start)
    if steps is None:
        reasons = unreachable_reasons(goal, init, spec, objects, domain, present)
        why = "; ".join(reasons) if reasons else "the planner found no plan from the initial state"
        raise origin.error(f"goal {goal_text} cannot be achieved: {why}.")
    actions = tuple(PlanStep(name, tuple(objects.spell(a) for a in args)) for name, args in steps)
    _check_executable(actions, domain, goal_text, spec, objects)
    return SymbolicPlan(
        goal=goal_text, goal_source=origin.source, actions=actions, problem_pddl=text
    )
