"""The ``wipe`` commands: parse the arguments, call the library, print the result."""

from __future__ import annotations

import json
import sys
from contextlib import nullcontext
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table
from typer.core import TyperCommand, TyperGroup

import wipecli
from wipecli.cli.render import (
    add_row,
    print_plan,
    print_problems,
    print_summary,
    print_validation,
)
from wipecli.cli.running import checkpoint, report_io_error, run, stderr, stdout

FLAG = " "
"""The metavar of an on/off option: it takes no value (typer would show ``<bool>``)."""


class _FlagHelp:
    """Show ``-h/--help`` as the flag it is, with no ``<bool>`` value beside it."""

    def get_help_option(self, ctx: Any) -> Any:
        option = super().get_help_option(ctx)  # type: ignore[misc]
        if option is not None:
            option.metavar = FLAG
        return option


class _Group(_FlagHelp, TyperGroup):
    def main(self, *args: Any, **kwargs: Any) -> Any:
        try:
            return super().main(*args, **kwargs)
        except OSError as e:  # --help or a usage message to a full disk: before any run()
            report_io_error(e)
            sys.exit(1)


class _Command(_FlagHelp, TyperCommand):
    pass


app = typer.Typer(
    name="wipe",
    cls=_Group,
    help=(
        "Plan robotic wiping chores (absorb a spill, collect crumbs, skim a surface) from a "
        "symbolic PDDL goal down to the particle outcome."
    ),
    no_args_is_help=True,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
    pretty_exceptions_enable=False,
)
Debug = Annotated[
    bool,
    typer.Option(
        "--debug", metavar=FLAG, help="Show the full traceback on errors, and wipecli's debug log."
    ),
]
TaskArg = Annotated[
    Path, typer.Argument(metavar="TASK.yaml", help="The task file (see `wipe schema`).")
]
GoalOpt = Annotated[
    str | None,
    typer.Option(
        "--goal", help="A PDDL goal that replaces the task's, e.g. '(absorbed water table)'."
    ),
]
ReplayGoalOpt = Annotated[
    str | None,
    typer.Option(
        "--goal",
        help="A PDDL goal that replaces the one the trajectory records (default: that one; "
        "the task's for a file that records none).",
    ),
]


def _version(value: bool) -> None:
    if value:
        run(False, lambda: stdout.print(f"wipecli {wipecli.__version__}"))
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", metavar=FLAG, callback=_version, is_eager=True, help="Print the version."
        ),
    ] = False,
) -> None:
    """wipecli: robotic wiping chores, planned."""


@app.command(cls=_Command)
def check(task: TaskArg, goal: GoalOpt = None, debug: Debug = False) -> None:
    """Validate a task file and print its summary and symbolic plan; plan nothing.

    Also loads the robot file and checks that the robot's start pose is clear of the scene, as a whole-body plan needs (a --cartesian plan has no robot); it warns of a tool larger than its surface, of a collect goal within an obstacle's collision sphere, which no edge can reach, or closer to an edge than half the tool's depth, which few can, and of a fixed base mounted on nothing.
    """  # noqa: E501

    def work() -> None:
        from wipecli.planning.check import check_task

        checked = check_task(task, goal)
        checkpoint()  # a Ctrl-C a library swallowed: no summary the exit code contradicts
        symbolic = checked.symbolic
        print_summary(checked)
        goal_line = f"({symbolic.goal_source}): {symbolic.goal}"
        stdout.print(f"\n[bold]Goal[/] {escape(goal_line)}", highlight=False)
        if not symbolic.actions:
            stdout.print("Symbolic plan: empty, the goal already holds")
            return
        plan = Table(title="Symbolic plan", title_justify="left", show_edge=False)
        plan.add_column("#", justify="right")
        plan.add_column("action")
        for i, step in enumerate(symbolic.actions, 1):
            add_row(plan, str(i), str(step))
        stdout.print(plan)

    run(debug, work)


StrategyOpt = Annotated[
    str | None,
    typer.Option(
        "--strategy",
        help="Coverage strategy: grid, rrt, kde, or auto (all three, keep the best); "
        "default: the task's planner.strategy (kde if it names none).",
    ),
]
SeedOpt = Annotated[
    int | None,
    typer.Option(
        "--seed",
        help="Set every medium's particle seed and the planner seed (default: the task's).",
    ),
]


def _folder(value: str) -> Path:
    """An output folder; an empty one (an unset shell variable, say) is refused rather
    than taken as the current folder."""
    if not value.strip():
        raise typer.BadParameter("the output folder is empty; give one (-o . for this folder)")
    return Path(value)


OutOpt = Annotated[
    Path | None,
    typer.Option(
        "-o", "--out", parser=_folder, metavar="OUT",
        help="Output folder (default: out/<task name>/).",
    ),
]  # fmt: skip
ReplayOutOpt = Annotated[
    Path | None,
    typer.Option(
        "-o", "--out", parser=_folder, metavar="OUT",
        help="Output folder (default: out/<task name>/simulate/).",
    ),
]  # fmt: skip
JsonOpt = Annotated[
    bool, typer.Option("--json", metavar=FLAG, help="Print the report as JSON on stdout.")
]
QuietOpt = Annotated[
    bool,
    typer.Option(
        "--quiet",
        metavar=FLAG,
        help="No progress or summary on stderr (warnings and why it failed stay).",
    ),
]


@app.command(cls=_Command)
def plan(
    task: TaskArg,
    out: OutOpt = None,
    goal: GoalOpt = None,
    strategy: StrategyOpt = None,
    seed: SeedOpt = None,
    cartesian: Annotated[
        bool,
        typer.Option(
            "--cartesian",
            metavar=FLAG,
            help="Stop after the SDG and execute it with the ideal tool pose (no robot).",
        ),
    ] = False,
    json_output: JsonOpt = False,
    quiet: QuietOpt = False,
    debug: Debug = False,
) -> None:
    """Plan a task: symbolic plan, SDG, validated whole-body trajectory, predicted outcome.

    Writes trajectory.yaml, trajectory.csv, sdg.json, particles.csv, tool_path.csv, report.json, report.md and outcome.png into OUT (--cartesian: no trajectory files).

    Exits 0 on success; 1 when the trajectory fails validation, a wiping action never reaches the surface, or the performance is below the task's min_performance (the files are written all the same); 2 on bad input (nothing is written); 130 on Ctrl-C, 143 on SIGTERM (OUT keeps its old files, or holds the whole new set if the signal came while they were put in place; never a mix).
    """  # noqa: E501

    def work() -> int:
        from wipecli.output.write import PLAN_FILES, check_folder, write_plan
        from wipecli.planning import plan as run_plan
        from wipecli.task import load_task

        loaded = _configured(load_task(task, goal=goal), strategy, seed)
        folder = out if out is not None else Path("out") / loaded.name
        check_folder(folder, PLAN_FILES)  # a folder in the way: before the plan, not after
        status = nullcontext() if quiet else stderr.status("planning", spinner="dots")

        def progress(stage: str) -> None:
            checkpoint()
            if not quiet:
                status.update(f"planning: {stage}")

        with status:
            result = run_plan(loaded, cartesian=cartesian, progress=progress)
        checkpoint()
        data, paths = write_plan(result, folder)
        if json_output:
            sys.stdout.write(json.dumps(data, indent=2) + "\n")
        if quiet:
            print_problems(data)  # exit 1 says that it failed; this says why
        else:
            print_plan(data, folder)
        return 0 if result.ok else 1

    code = run(debug, work)
    if code:
        raise typer.Exit(code)


def _configured(loaded: Any, strategy: str | None, seed: int | None) -> Any:
    """Apply --strategy and --seed to a loaded task."""
    from wipecli.errors import InputError
    from wipecli.task.schema import STRATEGIES

    if strategy is not None:
        choices = (*STRATEGIES, "auto")
        if strategy not in choices:
            raise InputError(f"--strategy: unknown strategy '{strategy}'.", valid=choices)
        loaded = loaded.with_strategy(strategy)
    if _checked_seed(seed) is not None:
        loaded = loaded.with_seed(seed)
    return loaded


def _checked_seed(seed: int | None) -> int | None:
    """``--seed`` as given; an InputError (exit 2) if it is negative."""
    from wipecli.errors import InputError

    if seed is not None and seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {seed}.")
    return seed


TrajectoryArg = Annotated[
    Path,
    typer.Argument(
        metavar="TRAJECTORY",
        help="trajectory.yaml or trajectory.csv (see the README's 'Trajectory file').",
    ),
]
TaskOpt = Annotated[Path, typer.Option("--task", help="The task file the trajectory is for.")]
ReplaySeedOpt = Annotated[
    int | None, typer.Option("--seed", help="Override the seed the trajectory records.")
]
ValidateSeedOpt = Annotated[
    int | None,
    typer.Option(
        "--seed",
        help="Override the seed the trajectory records (as for wipe simulate; no check of "
        "validation depends on it).",
    ),
]


@app.command(cls=_Command)
def simulate(
    trajectory: TrajectoryArg,
    task: TaskOpt,
    out: ReplayOutOpt = None,
    goal: ReplayGoalOpt = None,
    seed: ReplaySeedOpt = None,
    json_output: JsonOpt = False,
    quiet: QuietOpt = False,
    debug: Debug = False,
) -> None:
    """Replay a trajectory over the task's particles and report the predicted outcome.

    Forward kinematics of the trajectory's positions drives the contact model, as `wipe plan` does for its own report; the trajectory is validated as `wipe validate` does, and the report says if it fails (the exit code stays 0). Writes report.json, report.md and outcome.png into OUT.

    Exits 0 when it replayed the file, failed or not; 2 on bad input (nothing is written).
    """  # noqa: E501

    def work() -> None:
        from wipecli.output.write import REPLAY_FILES, check_folder, write_replay
        from wipecli.planning.replay import simulate as run_simulate
        from wipecli.task import load_task

        loaded = load_task(task, goal=goal)
        folder = out if out is not None else Path("out") / loaded.name / "simulate"
        check_folder(folder, REPLAY_FILES)
        result = run_simulate(trajectory, loaded, seed=_checked_seed(seed))
        checkpoint()
        data, _ = write_replay(result, folder)
        if json_output:
            sys.stdout.write(json.dumps(data, indent=2) + "\n")
        if quiet:
            print_problems(data)
        else:
            print_plan(data, folder)

    run(debug, work)


@app.command("validate", cls=_Command)
def validate_command(
    trajectory: TrajectoryArg,
    task: TaskOpt,
    goal: ReplayGoalOpt = None,
    seed: ValidateSeedOpt = None,
    json_output: JsonOpt = False,
    debug: Debug = False,
) -> None:
    """Check a trajectory: joint limits, velocities and accelerations, collisions, TCP path.

    Prints the count of each kind of violation and the violations with their point index (the worst per point, kind and joint; the first 100).

    Exits 0 when the trajectory is valid, 1 when it has any violation, 2 on bad input.
    """  # noqa: E501

    def work() -> int:
        from wipecli.planning.replay import validate_file
        from wipecli.task import load_task

        report = validate_file(trajectory, load_task(task, goal=goal), seed=_checked_seed(seed))
        checkpoint()  # a Ctrl-C a library swallowed: no verdict the exit code contradicts
        data = report.to_json()
        if json_output:
            sys.stdout.write(json.dumps(data, indent=2) + "\n")
        print_validation(report)
        return 0 if report.ok else 1

    code = run(debug, work)
    if code:
        raise typer.Exit(code)


@app.command(cls=_Command)
def schema(debug: Debug = False) -> None:
    """Print the task file's JSON Schema."""

    def work() -> None:
        from wipecli.task import task_json_schema

        sys.stdout.write(json.dumps(task_json_schema(), indent=2) + "\n")

    run(debug, work)
