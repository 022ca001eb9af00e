"""Stage 2, symbolic reasoning: problem generation, plans, goal precedence and goal errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from conftest import SCENARIOS

from wipecli.errors import GoalError
from wipecli.symbolic import PlanStep, SymbolicPlan, initial_facts, problem_pddl, solve_goal
from wipecli.task.schema import TaskSpec

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str, absorb: list[str], push: list[str]) -> dict[str, Any]:
    return {"name": name, "area_of_effect": [0.10, 0.07], "can_absorb": absorb, "can_push": push}


def _medium(name: str, kind: str, surface: str) -> dict[str, Any]:
    return {"name": name, "kind": kind, "surface": surface, "particles": {"count": 10}}


def _spec(goal: str | None = None, **overrides: Any) -> TaskSpec:
    """A kitchen: a sponge that only absorbs liquid, a brush that only pushes granular."""
    data: dict[str, Any] = {
        "name": "kitchen",
        "goal": goal,
        "tools": [_tool("sponge", ["liquid"], []), _tool("brush", [], ["granular"])],
        "surfaces": [
            {"name": "table", "pose": {}, "size": [1.0, 0.8]},
            {"name": "chopping_board", "pose": {}, "size": [0.4, 0.28]},
            {"name": "counter", "pose": {}, "size": [1.0, 0.6]},
        ],
        "media": [
            _medium("water", "liquid", "table"),
            _medium("breadcrumbs", "granular", "chopping_board"),
        ],
    }
    data.update(overrides)
    return TaskSpec.model_validate(data)


def _solve(spec: TaskSpec, folder: Path, goal: str | None = None) -> SymbolicPlan:
    return solve_goal(spec, folder, goal_override=goal, task_file=folder / "task.yaml")


def _error(spec: TaskSpec, folder: Path, goal: str | None = None) -> GoalError:
    with pytest.raises(GoalError) as info:
        _solve(spec, folder, goal)
    assert info.value.exit_code == 2
    return info.value


# --- plans -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("goal", "tools", "expected"),
    [
        (
            "(absorbed water table)",
            None,
            [("grasp", ("sponge",)), ("absorb", ("sponge", "water", "table"))],
        ),
        (
            "(collected breadcrumbs chopping_board)",
            None,
            [("grasp", ("brush",)), ("collect", ("brush", "breadcrumbs", "chopping_board"))],
        ),
        (
            "(skimmed breadcrumbs chopping_board)",
            None,
            [("grasp", ("brush",)), ("skim", ("brush", "breadcrumbs", "chopping_board"))],
        ),
        (
            "(skimmed water table)",
            [_tool("squeegee", [], ["liquid"])],
            [("grasp", ("squeegee",)), ("skim", ("squeegee", "water", "table"))],
        ),
    ],
)
def test_single_goal_plans_grasp_the_capable_tool_then_wipe(
    tmp_path: Path, goal: str, tools: list[dict[str, Any]] | None, expected: list[Any]
) -> None:
    """Each single goal is one grasp of a tool whose kinds fit, then its wiping action."""
    spec = _spec(goal, **({"tools": tools} if tools else {}))
    plan = _solve(spec, tmp_path)
    assert plan.actions == tuple(PlanStep(name, args) for name, args in expected)
    assert plan.wiping_actions == plan.actions[1:]
    assert plan.goal == goal and plan.goal_source == "goal"


def test_two_goals_with_two_tools_change_tools_in_goal_order(tmp_path: Path) -> None:
    """Absorb needs the sponge and collect the brush: release and grasp in between."""
    plan = _solve(
        _spec("(and (absorbed water table) (collected breadcrumbs chopping_board))"), tmp_path
    )
    assert [str(step) for step in plan.actions] == [
        "grasp(sponge)",
        "absorb(sponge, water, table)",
        "release(sponge)",
        "grasp(brush)",
        "collect(brush, breadcrumbs, chopping_board)",
    ]
    assert [s.name for s in plan.wiping_actions] == ["absorb", "collect"]


def test_goals_listed_in_the_other_order_are_planned_in_that_order(tmp_path: Path) -> None:
    """Among shortest plans, the one that follows the goal's order is chosen."""
    plan = _solve(
        _spec("(and (collected breadcrumbs chopping_board) (absorbed water table))"), tmp_path
    )
    assert [str(step) for step in plan.actions] == [
        "grasp(brush)",
        "collect(brush, breadcrumbs, chopping_board)",
        "release(brush)",
        "grasp(sponge)",
        "absorb(sponge, water, table)",
    ]


def test_one_tool_for_both_goals_is_not_changed(tmp_path: Path) -> None:
    """A tool that can do both wipes is kept: three steps, no release."""
    spec = _spec(
        "(and (absorbed water table) (collected breadcrumbs chopping_board))",
        tools=[_tool("rag", ["liquid"], ["granular"]), _tool("sponge", ["liquid"], ["granular"])],
    )
    plan = _solve(spec, tmp_path)
    assert [str(s) for s in plan.actions] == [
        "grasp(rag)",
        "absorb(rag, water, table)",
        "collect(rag, breadcrumbs, chopping_board)",
    ]


def _canonical(spec: TaskSpec, witness: list[tuple[str, tuple[str, ...]]]) -> tuple[Any, ...]:
    """What ``_first_shortest`` makes of ``witness``, a shortest plan the planner might return.

    pyperplan's pick among equally short plans follows the hash seed, which
    cannot be steered from inside a test; handing over each candidate as the
    witness covers every pick it could make.
    """
    import unified_planning.shortcuts as up_shortcuts

    from wipecli.symbolic import engine
    from wipecli.symbolic.domain import load_domain, shipped_domain_file
    from wipecli.symbolic.goal import GoalOrigin, check_goal, parse_goal
    from wipecli.symbolic.order import step_order
    from wipecli.symbolic.problem import task_objects

    assert spec.goal is not None
    objects = task_objects(spec)
    domain = load_domain(shipped_domain_file())
    goal = check_goal(
        parse_goal(spec.goal, GoalOrigin("goal")), domain, objects, GoalOrigin("goal")
    )
    order = step_order(goal, initial_facts(spec), domain, objects)
    typed = [(name, objects.types[name.lower()]) for name in objects.names]
    problem = engine.build_problem(domain.up_domain, spec.name, typed, initial_facts(spec), goal)
    with (
        engine.quiet(),
        up_shortcuts.OneshotPlanner(name=engine.ENGINE, params=engine.ENGINE_PARAMS) as planner,
        up_shortcuts.SequentialSimulator(problem) as simulator,
    ):
        return engine._first_shortest(problem, planner, simulator, list(witness), order)


_BOTH = "(and (absorbed water table) (collected breadcrumbs chopping_board))"
_BOTH_REVERSED = "(and (collected breadcrumbs chopping_board) (absorbed water table))"


def _wipes(tool: str, first: str) -> list[tuple[str, tuple[str, ...]]]:
    """One of the four 3-step plans of ``_BOTH`` with two tools that can do both wipes."""
    absorb = ("absorb", (tool, "water", "table"))
    collect = ("collect", (tool, "breadcrumbs", "chopping_board"))
    return [("grasp", (tool,)), *((absorb, collect) if first == "absorb" else (collect, absorb))]


_CANDIDATES = [_wipes(tool, first) for tool in ("rag", "mop") for first in ("absorb", "collect")]


@pytest.mark.parametrize(
    ("goal", "tool_order", "expected"),
    [
        (_BOTH, ("rag", "mop"), _wipes("rag", "absorb")),
        (_BOTH, ("mop", "rag"), _wipes("mop", "absorb")),
        (_BOTH_REVERSED, ("rag", "mop"), _wipes("rag", "collect")),
        (_BOTH_REVERSED, ("mop", "rag"), _wipes("mop", "collect")),
    ],
    ids=[
        "rag-listed-first",
        "mop-listed-first",
        "rag-listed-first-goal-reversed",
        "mop-listed-first-goal-reversed",
    ],
)
@pytest.mark.parametrize(
    "witness", _CANDIDATES, ids=lambda w: f"picked-{w[0][1][0]}-{w[1][0]}-first"
)
def test_every_shortest_plan_the_planner_may_pick_becomes_the_same_plan(
    goal: str, tool_order: tuple[str, str], expected: list[Any], witness: list[Any]
) -> None:
    """Among equally short plans: the goal's order first, then the first capable tool listed.

    The planner's own plan (the witness) must not matter: any of the four
    shortest plans gives the one the task's order prefers.
    """
    tools = [_tool(name, ["liquid"], ["granular"]) for name in tool_order]
    assert _canonical(_spec(goal, tools=tools), witness) == tuple(expected)


def test_plan_keeps_the_task_spelling_of_names(tmp_path: Path) -> None:
    """PDDL lower-cases everything; the plan speaks the task's names again."""
    spec = _spec(
        "(absorbed water Table)",
        tools=[_tool("BigSponge", ["liquid"], [])],
        surfaces=[{"name": "Table", "pose": {}, "size": [1, 1]}],
        media=[_medium("water", "liquid", "Table")],
    )
    plan = _solve(spec, tmp_path)
    assert [str(s) for s in plan.actions] == ["grasp(BigSponge)", "absorb(BigSponge, water, Table)"]


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenarios_plan_one_wiping_action(path: Path) -> None:
    """Every shipped task's goal plans to grasp(sponge) and the goal's action."""
    from wipecli.symbolic import plan_symbolic
    from wipecli.task import load_task

    task = load_task(path)
    plan = plan_symbolic(task)
    predicate, medium, surface = task.spec.goal.strip("()").split()
    action = {"absorbed": "absorb", "collected": "collect", "skimmed": "skim"}[predicate]
    assert plan.actions == (
        PlanStep("grasp", ("sponge",)),
        PlanStep(action, ("sponge", medium, surface)),
    )


# --- the generated problem ----------------------------------------------------------------


def _init_lines(text: str) -> list[str]:
    lines = text.splitlines()
    start = lines.index("  (:init")
    end = lines.index("  )", start)
    return [line.strip() for line in lines[start + 1 : end]]


def test_problem_states_exactly_the_task_facts() -> None:
    """Objects, where media lie, their kinds, what each tool can do, a free hand; the goal."""
    spec = _spec(
        "(absorbed water table)",
        tools=[
            _tool("sponge", ["liquid", "granular"], ["granular"]),
            _tool("brush", [], ["granular"]),
        ],
    )
    text = problem_pddl(spec, "(absorbed water table)")
    assert _init_lines(text) == [
        "(hand-free)",
        "(on water table)",
        "(liquid water)",
        "(on breadcrumbs chopping_board)",
        "(granular breadcrumbs)",
        "(can-absorb sponge water)",
        "(can-absorb sponge breadcrumbs)",
        "(can-push sponge breadcrumbs)",
        "(can-push brush breadcrumbs)",
    ]
    assert "    sponge - tool\n    brush - tool\n    table - surface\n" in text
    assert "    water - medium\n    breadcrumbs - medium\n" in text
    assert "(:domain wiping)" in text and "(:goal (absorbed water table))" in text
    assert len(initial_facts(spec)) == 9


def test_problem_text_is_deterministic_and_is_what_was_solved(tmp_path: Path) -> None:
    spec = _spec("(absorbed water table)")
    first = problem_pddl(spec, "(absorbed water table)")
    assert first == problem_pddl(_spec("(absorbed water table)"), "(absorbed water table)")
    assert _solve(spec, tmp_path).problem_pddl == first


# --- goal precedence and problem files ---------------------------------------------------

_PROBLEM = """; a hand-written problem
(define (problem kitchen-by-hand) (:domain wiping)
  (:objects sponge brush - tool  table chopping_board - surface  water breadcrumbs - medium)
  (:init (hand-free) (on water table) (on breadcrumbs chopping_board) (liquid water)
         (granular breadcrumbs) (can-absorb sponge water) (can-push brush breadcrumbs))
  (:goal (skimmed breadcrumbs chopping_board)))
"""


def test_goal_precedence_is_override_then_problem_then_goal(tmp_path: Path) -> None:
    (tmp_path / "by_hand.pddl").write_text(_PROBLEM)
    both = _spec("(absorbed water table)", problem="by_hand.pddl")
    override = _solve(both, tmp_path, goal="(collected breadcrumbs chopping_board)")
    assert override.goal_source == "--goal"
    assert override.wiping_actions == (
        PlanStep("collect", ("brush", "breadcrumbs", "chopping_board")),
    )
    from_problem = _solve(both, tmp_path)
    assert from_problem.goal_source == "problem"
    assert from_problem.goal == "(skimmed breadcrumbs chopping_board)"
    assert from_problem.wiping_actions == (
        PlanStep("skim", ("brush", "breadcrumbs", "chopping_board")),
    )
    assert from_problem.problem_pddl == _PROBLEM
    from_goal = _solve(_spec("(absorbed water table)"), tmp_path)
    assert from_goal.goal_source == "goal"
    assert from_goal.wiping_actions == (PlanStep("absorb", ("sponge", "water", "table")),)


def test_problem_file_with_an_object_the_task_lacks_is_rejected(tmp_path: Path) -> None:
    (tmp_path / "p.pddl").write_text(
        _PROBLEM.replace("water breadcrumbs - medium", "water breadcrumbs juice - medium")
    )
    error = _error(_spec(problem="p.pddl"), tmp_path)
    assert error.file == tmp_path / "p.pddl"
    assert "object 'juice'" in error.message and "not in the task" in error.message
    assert {"sponge", "table", "water", "breadcrumbs"} <= set(error.valid)


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("(can-push brush breadcrumbs)", "",
         "the problem's (:init ...) lacks (can-push brush breadcrumbs), which the task file "
         "states; a problem states the media's kinds and the tools' abilities as the task file "
         "does."),
        ("(granular breadcrumbs)", "(granular breadcrumbs) (liquid breadcrumbs)",
         "the problem states (liquid breadcrumbs), which the task file does not; "),
        ("(granular breadcrumbs)", "",
         "the problem's (:init ...) lacks (granular breadcrumbs), which the task file states"),
        ("(:domain wiping)", "(:domain kitchen) ; not (:domain wiping)",
         "the problem is for domain 'kitchen', not 'wiping' (domain.pddl)."),
    ],
    ids=["lacks-an-ability", "adds-a-kind", "lacks-a-kind", "another-domain"],
)  # fmt: skip
def test_a_problem_file_that_states_other_facts_than_the_task_is_rejected(
    tmp_path: Path, old: str, new: str, words: str
) -> None:
    """The geometric stages read kinds and abilities from the task file: a problem that says
    otherwise would plan what they cannot do (or blame the task for what it lacks)."""
    assert old in _PROBLEM
    (tmp_path / "p.pddl").write_text(_PROBLEM.replace(old, new))
    error = _error(_spec(problem="p.pddl"), tmp_path)
    assert error.file == tmp_path / "p.pddl"
    assert words in error.message, error.message


def test_a_domain_named_in_a_comment_is_no_domain(tmp_path: Path) -> None:
    (tmp_path / "p.pddl").write_text("; written for (:domain kitchen) first\n" + _PROBLEM)
    plan = _solve(_spec(problem="p.pddl"), tmp_path)
    assert plan.goal_source == "problem"


def test_problem_file_that_moves_a_medium_is_rejected(tmp_path: Path) -> None:
    (tmp_path / "p.pddl").write_text(
        _PROBLEM.replace("(on water table)", "(on water counter)").replace(
            "table chopping_board - surface", "table chopping_board counter - surface"
        )
    )
    error = _error(_spec(problem="p.pddl"), tmp_path)
    assert "(on water counter)" in str(error) and "surface 'table'" in str(error)


def test_problem_file_that_does_not_parse_names_its_line(tmp_path: Path) -> None:
    # Without the closing ')' of (define ...) the text ends on its last line, line 6,
    # still expecting a ')': that is where the parser stops.
    text = _PROBLEM.rstrip()[:-1]
    assert len(text.splitlines()) == 6
    (tmp_path / "p.pddl").write_text(text)
    error = _error(_spec(problem="p.pddl"), tmp_path)
    assert error.file == tmp_path / "p.pddl" and error.line == 6
    assert str(error).startswith(f"{tmp_path / 'p.pddl'}:6: the PDDL problem does not parse: ")
    assert "Expected ')'" in error.message


def test_missing_problem_and_domain_files_name_their_keys(tmp_path: Path) -> None:
    error = _error(_spec(problem="nowhere.pddl"), tmp_path)
    assert error.key_path == ("problem",) and "nowhere.pddl" in str(error)
    error = _error(_spec("(absorbed water table)", domain="nowhere.pddl"), tmp_path)
    assert error.key_path == ("domain",) and error.file == tmp_path / "task.yaml"


def test_problem_and_domain_files_that_are_not_utf8_name_their_keys(tmp_path: Path) -> None:
    (tmp_path / "binary.pddl").write_bytes(b"\xff\xfe(define")
    for key in ("problem", "domain"):
        spec = (
            _spec(problem="binary.pddl")
            if key == "problem"
            else _spec("(absorbed water table)", domain="binary.pddl")
        )
        error = _error(spec, tmp_path)
        assert error.key_path == (key,) and error.file == tmp_path / "task.yaml"
        assert "is not UTF-8 text (byte 0: b'\\xff')" in error.message


def test_a_domain_whose_plan_takes_an_action_wipecli_cannot_carry_out_is_rejected(
    tmp_path: Path,
) -> None:
    """A domain with `absorb` renamed `soak` plans `soak(sponge, water, table)`: nothing
    of wipecli would wipe it, and the plan used to report the goal as reached, 100 %."""
    text = (ROOT / "tasks" / "domain.pddl").read_text()
    assert "(:action absorb" in text
    # neither a comment nor a longer name is the action
    text = "; (:action soak is below\n" + text.replace("(:action absorb", "(:action soak")
    text = text.replace("(:action skim", "(:action soak-more")
    (tmp_path / "d.pddl").write_text(text)
    error = _error(_spec("(absorbed water table)", domain="d.pddl"), tmp_path)
    assert error.file == tmp_path / "d.pddl"
    assert text.count("\n", 0, text.index("(:action soak\n")) + 1 == error.line
    assert "takes action 'soak' (soak(sponge, water, table))" in error.message, error.message
    assert "absorb" in error.valid


ABSORB_PRECONDITION = "(and (holding ?t) (can-absorb ?t ?m) (on ?m ?s))"


@pytest.mark.parametrize(
    ("change", "goal", "says"),
    [
        (  # parameters in another order
            (
                "(?t - tool ?m - medium ?s - surface)\n    :precondition (and (holding ?t) (can-a",
                "(?m - medium ?s - surface ?t - tool)\n    :precondition (and (holding ?t) (can-a",
            ),
            "(absorbed water table)",
            "takes absorb(water, table, sponge), whose parameters are (medium, surface, tool)",
        ),
        (  # no (on ?m ?s): the water would be wiped off a surface it is not on
            (ABSORB_PRECONDITION, "(and (holding ?t) (can-absorb ?t ?m))"),
            "(absorbed water chopping_board)",
            "but the task puts medium 'water' on surface 'table'",
        ),
        (  # no (can-absorb ?t ?m): the sponge absorbs liquid only
            (ABSORB_PRECONDITION, "(and (holding ?t) (on ?m ?s))"),
            "(absorbed breadcrumbs chopping_board)",
            "but the task's tool 'sponge' has no granular in can_absorb (liquid)",
        ),
    ],
    ids=["parameter order", "medium elsewhere", "tool unable"],
)
def test_a_domain_whose_wiping_step_the_library_cannot_ground_is_rejected(
    tmp_path: Path, change: tuple[str, str], goal: str, says: str
) -> None:
    """A domain of the user's own that plans a wiping step wipecli cannot ground: the
    parameters in another order used to be an internal error, a missing precondition a
    plan that wiped the wrong surface and reported 100 %."""
    text = (ROOT / "tasks" / "domain.pddl").read_text()
    assert text.count(change[0]) == 1
    text = text.replace(*change)
    (tmp_path / "d.pddl").write_text(text)
    error = _error(_spec(goal, domain="d.pddl"), tmp_path)
    assert error.file == tmp_path / "d.pddl"
    assert error.line == text.splitlines().index("  (:action absorb") + 1
    assert says in error.message, error.message


def test_task_without_any_goal_says_how_to_give_one(tmp_path: Path) -> None:
    error = _error(_spec(None), tmp_path)
    assert error.key_path == ("goal",) and "--goal" in error.message


# --- goal errors ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "goal", ["(absorbed water table", "absorbed water table", "(absorbed water table))", "()"]
)
def test_goal_that_does_not_parse_points_at_the_goal_key(tmp_path: Path, goal: str) -> None:
    error = _error(_spec(goal), tmp_path)
    assert error.file == tmp_path / "task.yaml" and error.key_path == ("goal",)
    assert "does not parse" in error.message
    assert str(error).startswith(f"{tmp_path / 'task.yaml'}, key 'goal': ")


@pytest.mark.parametrize(
    ("goal", "says"),
    [
        ("absorbed water table", "a fact is written in parentheses, e.g. (absorbed water table)"),
        ("(absorbed water table))", "unexpected ')' after the goal; there is one ')' too many"),
        ("(absorbed water table) (absorbed water table)", "join several facts with (and ...)"),
    ],
)
def test_a_goal_that_does_not_parse_says_how_to_write_it(tmp_path: Path, goal, says) -> None:
    """A goal without parentheses, or with one too many, was told to join facts with and."""
    assert says in _error(_spec(goal), tmp_path).message


def test_a_goal_nested_deeper_than_pythons_recursion_limit_still_parses() -> None:
    """(and (and ... )) 5000 deep crashed the recursive parser (RecursionError); the facts
    come out flattened, left to right, and a bad one deep inside is still named."""
    from wipecli.errors import GoalError
    from wipecli.symbolic.goal import GoalOrigin, parse_goal

    deep = "(and " * 5000 + "(absorbed water table) (and (Collected crumbs table))" + ")" * 5000
    facts = parse_goal(f"(and (skimmed dust table) {deep})", GoalOrigin("goal"))
    assert facts == (
        ("skimmed", "dust", "table"),
        ("absorbed", "water", "table"),
        ("collected", "crumbs", "table"),
    )
    with pytest.raises(GoalError, match="'or' is not supported"):
        parse_goal("(and " * 5000 + "(or (a b) (c d))" + ")" * 5000, GoalOrigin("goal"))
    with pytest.raises(GoalError, match="a '\\)' is missing"):
        parse_goal("(and " * 5000 + "(absorbed water table)" + ")" * 4999, GoalOrigin("goal"))


def test_a_domain_the_planner_cannot_handle_says_what_it_handles(tmp_path: Path) -> None:
    """A negative precondition: pyperplan's dump of the action, at the task's goal key."""
    text = (ROOT / "tasks" / "domain.pddl").read_text()
    negative = ":requirements :strips :typing :negative-preconditions"
    text = text.replace(":requirements :strips :typing", negative)
    precondition = ":precondition (and (holding ?t) (can-absorb"
    assert negative in text and text.count(precondition) == 1
    text = text.replace(precondition, precondition.replace("(and", "(and (not (hand-free))"))
    (tmp_path / "d.pddl").write_text(text)
    error = _error(_spec("(absorbed water table)", domain="d.pddl"), tmp_path)
    assert error.file == tmp_path / "d.pddl"
    assert "pyperplan) plans STRIPS domains with types: no negative preconditions" in error.message
    assert "\n" not in error.message


def test_override_that_does_not_parse_says_it_came_from_the_command_line(tmp_path: Path) -> None:
    error = _error(_spec("(absorbed water table)"), tmp_path, goal="(absorbed water")
    assert str(error).startswith("--goal: ") and "')' is missing" in str(error)
    assert error.key_path == ()


@pytest.mark.parametrize(
    ("name", "what"),
    [("tool", "a type"), ("Medium", "a type"), ("holding", "a predicate"), ("grasp", "an action")],
)
def test_an_object_named_like_a_domain_name_is_rejected_at_its_key(
    tmp_path: Path, name: str, what: str
) -> None:
    """unified-planning keeps one case-insensitive namespace: the error names the task key
    and line, and lists the domain's names, before the problem is built."""
    media = [_medium("water", "liquid", "table"), _medium(name, "granular", "chopping_board")]
    spec = _spec("(absorbed water table)", media=media)
    lines = {("media", 1, "name"): 17}
    with pytest.raises(GoalError) as info:
        solve_goal(spec, tmp_path, task_file=tmp_path / "task.yaml", task_lines=lines)
    assert str(info.value).startswith(
        f"{tmp_path / 'task.yaml'}:17, key 'media[1].name': '{name}' is the name of {what} of "
        "the PDDL domain domain.pddl; a tool, surface or medium needs another name. The "
        "domain's names are: absorb, absorbed, can-absorb, can-push, collect, collected, "
    )


def test_an_object_named_object_is_planned(tmp_path: Path) -> None:
    media = [_medium("water", "liquid", "table"), _medium("object", "granular", "chopping_board")]
    plan = _solve(_spec("(collected object chopping_board)", media=media), tmp_path)
    assert plan.wiping_actions == (PlanStep("collect", ("brush", "object", "chopping_board")),)


def test_a_replayed_trajectory_files_goal_is_planned_and_blamed_as_that_files(
    tmp_path: Path,
) -> None:
    """A replay plans the goal a trajectory file records in place of the task's; it is
    reported as the file's, and an error about it names the file, its key and line."""
    spec, trajectory = _spec("(absorbed water table)"), tmp_path / "trajectory.yaml"

    def solve(goal: str) -> SymbolicPlan:
        return solve_goal(
            spec, tmp_path, goal, tmp_path / "task.yaml", override_file=trajectory, override_line=4
        )

    plan = solve("(collected breadcrumbs chopping_board)")
    assert plan.goal_source == "trajectory"
    assert plan.wiping_actions == (PlanStep("collect", ("brush", "breadcrumbs", "chopping_board")),)
    with pytest.raises(GoalError) as info:
        solve("(absorbed juice table)")
    assert str(info.value).startswith(f"{trajectory}:4, key 'goal': unknown object 'juice'")


def test_unknown_predicate_lists_the_domain_predicates(tmp_path: Path) -> None:
    error = _error(_spec("(collect breadcrumbs chopping_board)"), tmp_path)
    assert "unknown predicate 'collect'" in error.message
    assert {"absorbed", "collected", "skimmed"} <= set(error.valid)


def test_unknown_object_lists_the_task_objects(tmp_path: Path) -> None:
    error = _error(_spec("(absorbed wter table)"), tmp_path)
    assert "unknown object 'wter'" in error.message
    assert set(error.valid) == {
        "sponge",
        "brush",
        "table",
        "chopping_board",
        "counter",
        "water",
        "breadcrumbs",
    }


def test_wrong_type_and_arity_are_explained(tmp_path: Path) -> None:
    error = _error(_spec("(absorbed sponge table)"), tmp_path)
    assert "must be a medium" in error.message and "'sponge' is a tool" in error.message
    assert error.valid == ("water", "breadcrumbs")
    error = _error(_spec("(absorbed water)"), tmp_path)
    assert "takes 2 object(s) (medium, surface), got 1" in error.message


def test_negated_goal_is_refused(tmp_path: Path) -> None:
    error = _error(_spec("(not (on water table))"), tmp_path)
    assert "'not' is not supported" in error.message


def test_no_tool_of_the_right_kind_names_tools_and_medium_kind(tmp_path: Path) -> None:
    error = _error(_spec("(collected water table)"), tmp_path)
    assert "cannot be achieved" in error.message
    assert "no tool in the task can push 'water' (liquid)" in error.message
    assert "tool 'brush' can push granular" in error.message
    assert "tool 'sponge' can push nothing" in error.message
    error = _error(_spec("(absorbed breadcrumbs chopping_board)"), tmp_path)
    assert "no tool in the task can absorb 'breadcrumbs' (granular)" in error.message
    assert "tool 'sponge' can absorb liquid" in error.message


def test_medium_on_another_surface_is_named(tmp_path: Path) -> None:
    error = _error(_spec("(absorbed water counter)"), tmp_path)
    assert "medium 'water' is on surface 'table', not 'counter'" in error.message
    assert error.key_path == ("goal",)


def test_collecting_and_skimming_one_medium_exclude_each_other(tmp_path: Path) -> None:
    goal = "(and (collected breadcrumbs chopping_board) (skimmed breadcrumbs chopping_board))"
    error = _error(_spec(goal), tmp_path)
    assert "exclude each other" in error.message


def test_unreachable_goal_without_an_obvious_cause_says_no_plan(tmp_path: Path) -> None:
    error = _error(_spec("(and (holding sponge) (holding brush))"), tmp_path)
    assert "the planner found no plan" in error.message


def test_names_that_differ_only_in_case_are_refused(tmp_path: Path) -> None:
    spec = _spec("(absorbed water table)", tools=[_tool("Table", ["liquid"], [])])
    error = _error(spec, tmp_path)
    assert error.key_path == ("surfaces", 0, "name") and "already used by tools[0]" in error.message


# --- import cost -----------------------------------------------------------------------------


def test_importing_the_package_does_not_import_unified_planning() -> None:
    """`wipe --help` must stay instant: unified-planning loads only when a plan is made."""
    code = "import sys, wipecli.symbolic; print('unified_planning' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
