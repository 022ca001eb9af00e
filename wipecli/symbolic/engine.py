"""The unified-planning backend: parse PDDL, and plan with the pyperplan engine.

This is the only module that touches unified-planning, and it does so inside
functions: importing it costs about a second, which ``wipe --help`` must not pay.
The credits banner and warnings of unified-planning are silenced.

pyperplan's breadth-first search returns a shortest plan, but which one of
several depends on the order of Python sets, that is on the process's string
hash seed. :func:`shortest_plan` therefore picks, among all shortest plans,
the one whose steps come first in a given order of steps, with pyperplan as
the oracle for "the goal is still reachable in k steps": the same task gives
the same plan in every run.
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from wipecli.symbolic.problem import Atom

log = logging.getLogger(__name__)

Step = tuple[str, tuple[str, ...]]

#: unified-planning engine name and options: breadth-first search, optimal in plan length.
ENGINE = "pyperplan"
ENGINE_PARAMS = {"search": "bfs"}


def reader() -> Any:
    """A unified-planning ``PDDLReader`` (imports unified-planning on first use)."""
    with quiet():
        from unified_planning.io import PDDLReader

        return PDDLReader()


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence unified-planning: no credits banner on stdout, no warnings."""
    import unified_planning.shortcuts as up_shortcuts

    up_shortcuts.get_environment().credits_stream = None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def parse_error(error: Exception) -> tuple[str, int | None]:
    """A parser exception's message and, where it knows it, the 1-based line."""
    line = getattr(error, "lineno", None)
    message = getattr(error, "msg", None) if line is not None else None
    text = str(message or error).strip() or type(error).__name__
    return text, line if isinstance(line, int) else None


def parse_problem(domain_text: str, problem_text: str) -> Any:
    """Parse a domain and a problem into a unified-planning ``Problem``.

    Raises:
        Exception: whatever the PDDL parser raises; callers re-raise it as a ``GoalError``.
    """
    with quiet():
        return reader().parse_problem_string(domain_text, problem_text)


def build_problem(
    up_domain: Any,
    name: str,
    objects: Iterable[tuple[str, str]],
    init: Iterable[Atom],
    goal: Iterable[Atom],
) -> Any:
    """A unified-planning ``Problem`` on a parsed domain, without parsing PDDL text again.

    Args:
        up_domain: The domain as parsed by :func:`wipecli.symbolic.domain.load_domain`.
        name: The problem's name.
        objects: ``(name, type)`` pairs; names are lower-cased, as the PDDL parser does.
        init: The true initial facts; every other fact is false.
        goal: The goal's facts.

    Raises:
        Exception: unified-planning's, when a type, predicate or object is not in the domain.
    """
    from unified_planning.model import Object

    with quiet():
        problem = up_domain.clone()
        problem.name = name
        by_name = {}
        for object_name, type_name in objects:
            by_name[object_name.lower()] = Object(object_name.lower(), problem.user_type(type_name))
            problem.add_object(by_name[object_name.lower()])

        def fact(atom: Atom) -> Any:
            return problem.fluent(atom[0])(*(by_name[a] for a in atom[1:]))

        for atom in init:
            problem.set_initial_value(fact(atom), True)
        for atom in goal:
            problem.add_goal(fact(atom))
        return problem


def problem_facts(problem: Any) -> tuple[dict[str, str], tuple[Atom, ...], tuple[Atom, ...]]:
    """A parsed problem's objects (name → type), true initial facts and goal facts.

    Raises:
        ValueError: the goal is more than a conjunction of positive facts.
    """
    objects = {o.name: o.type.name for o in problem.all_objects}
    init = tuple(
        _atom(fluent)
        for fluent, value in problem.explicit_initial_values.items()
        if value.is_bool_constant() and value.bool_constant_value()
    )
    goal: list[Atom] = []
    stack = list(reversed(problem.goals))
    while stack:
        node = stack.pop()
        if node.is_and():
            stack.extend(reversed(node.args))
        elif node.is_fluent_exp():
            goal.append(_atom(node))
        else:
            raise ValueError(f"'{node}' is not a fact; give facts or (and ...) of facts")
    return objects, init, tuple(dict.fromkeys(goal))


def shortest_plan(
    problem: Any, order: Callable[[Step], Any] | None = None
) -> tuple[Step, ...] | None:
    """The shortest plan first in ``order``, or ``None`` if the goal is unreachable.

    Args:
        problem: A unified-planning problem.
        order: A sort key for steps ``(action, (object, ...))``, lower-case;
            plans are compared step by step. Default: alphabetical.

    Raises:
        RuntimeError: the engine failed (not: proved the problem unsolvable).
    """
    import unified_planning.shortcuts as up_shortcuts

    with quiet(), up_shortcuts.OneshotPlanner(name=ENGINE, params=ENGINE_PARAMS) as planner:
        witness = _solve(planner, problem)
        if witness is None:
            return None
        with up_shortcuts.SequentialSimulator(problem) as simulator:
            return _first_shortest(problem, planner, simulator, witness, order or _identity)


def _first_shortest(
    problem: Any,
    planner: Any,
    simulator: Any,
    witness: list[Step],
    order: Callable[[Step], Any],
) -> tuple[Step, ...]:
    # Greedy over positions: take the first applicable step (in sorted order)
    # after which a plan of the remaining length still exists. The planner's
    # own plan (the witness) is always one such continuation, so this ends.
    fluents = list(problem.initial_values)
    state = simulator.get_initial_state()
    plan: list[Step] = []
    oracle_calls = 0
    while witness:
        applicable = [(_key(a), a) for a in simulator.get_applicable_actions(state)]
        for step, (action, params) in sorted(applicable, key=lambda item: order(item[0])):
            successor = simulator.apply(state, action, params)
            rest: list[Step] | None
            if step == witness[0]:
                rest = witness[1:]
            elif len(witness) == 1:
                rest = [] if simulator.is_goal(successor) else None
            else:
                oracle_calls += 1
                rest = _solve(planner, _restarted(problem, fluents, successor))
                if rest is not None and len(rest) != len(witness) - 1:
                    rest = None
            if rest is not None:
                plan.append(step)
                state, witness = successor, rest
                break
    log.debug("canonical plan of %d steps after %d oracle calls", len(plan), oracle_calls)
    return tuple(plan)


def _solve(planner: Any, problem: Any) -> list[Step] | None:
    from unified_planning.engines import PlanGenerationResultStatus as Status

    result = planner.solve(problem)
    if result.status in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY):
        return [_key((a.action, a.actual_parameters)) for a in result.plan.actions]
    if result.status in (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY):
        return None
    raise RuntimeError(f"the {ENGINE} engine ended with status {result.status.name}")


def _restarted(problem: Any, fluents: list[Any], state: Any) -> Any:
    copy = problem.clone()
    for fluent in fluents:
        copy.set_initial_value(fluent, state.get_value(fluent))
    return copy


def _identity(step: Step) -> Step:
    return step


def _key(action_and_params: tuple[Any, Any]) -> Step:
    action, params = action_and_params
    return action.name, tuple(p.object().name for p in params)


def _atom(fluent_exp: Any) -> Atom:
    return (fluent_exp.fluent().name, *(a.object().name for a in fluent_exp.args))
