"""The ``wipe`` command line: parses arguments, calls the library, renders with rich.

Errors are mapped to exit codes (DESIGN §2.1): 2 for bad input, 1 for a plan
that failed (or a bug in wipecli), 130 for Ctrl-C; a user sees one clear message
and no traceback unless ``--debug``.
"""

from __future__ import annotations

import json
import logging
import signal
import sys
import threading
from collections.abc import Callable
from contextlib import nullcontext
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

import wipecli
from wipecli.errors import WipeError

app = typer.Typer(
    name="wipe",
    help=(
        "Plan robotic wiping chores (absorb a spill, collect crumbs, skim a surface) from a "
        "symbolic PDDL goal down to the particle outcome."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
stdout = Console()
stderr = Console(stderr=True)
T = TypeVar("T")

Debug = Annotated[bool, typer.Option("--debug", help="Show the full traceback on errors.")]
TaskArg = Annotated[
    Path, typer.Argument(metavar="TASK.yaml", help="The task file (see `wipe schema`).")
]
GoalOpt = Annotated[
    str | None,
    typer.Option(
        "--goal", help="A PDDL goal that replaces the task's, e.g. '(absorbed water table)'."
    ),
]


INTERRUPTED = threading.Event()
"""Set by Ctrl-C during a command, and kept: some libraries swallow the KeyboardInterrupt
(trimesh's optional imports catch BaseException), so :func:`checkpoint` asks again."""


def _on_interrupt(_signum: int, _frame: Any) -> None:
    INTERRUPTED.set()
    raise KeyboardInterrupt


def checkpoint() -> None:
    """Stop here if Ctrl-C was pressed, even where a library swallowed the interrupt."""
    if INTERRUPTED.is_set():
        raise KeyboardInterrupt


def _run(debug: bool, work: Callable[[], T]) -> T:
    """Run ``work``; map a WipeError to its message and exit code, Ctrl-C to exit 130."""
    logging.basicConfig(  # a warning reads like an error line; --debug says who logged it
        level=logging.DEBUG if debug else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s" if debug else "warning: %(message)s",
        stream=sys.stderr,
    )
    INTERRUPTED.clear()
    main = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if main else None
    # an ignored Ctrl-C stays ignored (nohup, &); None: a handler not set from Python
    ours = main and previous not in (signal.SIG_IGN, None)
    if ours:
        signal.signal(signal.SIGINT, _on_interrupt)
    try:
        return _mapped(debug, work)
    finally:
        if ours:
            signal.signal(signal.SIGINT, previous)


def _mapped(debug: bool, work: Callable[[], T]) -> T:
    try:
        try:
            result = work()
            checkpoint()  # a Ctrl-C swallowed on the way, though work ended
            return result
        except (typer.Exit, typer.Abort):
            raise
        except BaseException:
            if INTERRUPTED.is_set():  # whatever broke after a swallowed Ctrl-C
                raise KeyboardInterrupt from None
            raise
    except KeyboardInterrupt:
        stderr.print("[bold red]interrupted[/] (Ctrl-C)", highlight=False)
        raise typer.Exit(130) from None
    except WipeError as e:
        if debug:
            stderr.print_exception()
        stderr.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True)
        raise typer.Exit(e.exit_code) from None
    except MemoryError:
        if debug:
            stderr.print_exception()
        stderr.print(
            "[bold red]error:[/] out of memory: the task asks for more than this machine has "
            "(particle count, node spacing or steps far finer than the tool)",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(2) from None
    except (typer.Exit, typer.Abort):
        raise
    except Exception as e:  # noqa: BLE001 - no traceback reaches a user without --debug
        if debug:
            stderr.print_exception()
            raise typer.Exit(1) from None
        stderr.print(
            f"[bold red]internal error:[/] {escape(type(e).__name__)}: {escape(str(e))} "
            "(a bug in wipecli; --debug shows the traceback)",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(1) from None


def _version(value: bool) -> None:
    if value:
        stdout.print(f"wipecli {wipecli.__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """wipecli: robotic wiping chores, planned."""


@app.command()
def check(task: TaskArg, goal: GoalOpt = None, debug: Debug = False) -> None:
    """Validate a task file and print its summary and symbolic plan; plan nothing."""

    def work() -> None:
        from wipecli.planning.check import check_task

        checked = check_task(task, goal)
        symbolic = checked.symbolic
        _print_summary(checked)
        stdout.print(f"\n[bold]Goal[/] ({symbolic.goal_source}): {symbolic.goal}", highlight=False)
        plan = Table(title="Symbolic plan", title_justify="left", show_edge=False)
        plan.add_column("#", justify="right")
        plan.add_column("action")
        for i, step in enumerate(symbolic.actions, 1):
            _add_row(plan, str(i), str(step))
        stdout.print(plan)

    _run(debug, work)


StrategyOpt = Annotated[
    str | None,
    typer.Option(
        "--strategy",
        help="Coverage strategy: grid, rrt, kde, or auto (all three, keep the best).",
    ),
]
SeedOpt = Annotated[
    int | None,
    typer.Option("--seed", help="Set every medium's particle seed and the planner seed."),
]
OutOpt = Annotated[
    Path | None, typer.Option("-o", "--out", help="Output folder (default: out/<task name>/).")
]
ReplayOutOpt = Annotated[
    Path | None,
    typer.Option("-o", "--out", help="Output folder (default: out/<task name>/simulate/)."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print the report as JSON on stdout.")]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress or summary on stderr.")]


@app.command()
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
            help="Stop after the SDG and execute it with the ideal tool pose (no robot).",
        ),
    ] = False,
    json_output: JsonOpt = False,
    quiet: QuietOpt = False,
    debug: Debug = False,
) -> None:
    """Plan a task: symbolic plan, SDG, validated whole-body trajectory, predicted outcome.

    Writes trajectory.yaml, trajectory.csv, sdg.json, particles.csv, tool_path.csv, report.json, report.md and outcome.png into OUT (--cartesian: no trajectory files).

    Exits 1 when the trajectory fails validation, a wiping action never reaches the surface, or the performance is below the task's min_performance; the files are written all the same.
    """  # noqa: E501

    def work() -> int:
        from wipecli.output.write import write_plan
        from wipecli.planning import plan as run_plan
        from wipecli.task import load_task

        loaded = _configured(load_task(task, goal=goal), strategy, seed)
        status = nullcontext() if quiet else stderr.status("planning", spinner="dots")

        def progress(stage: str) -> None:
            checkpoint()
            if not quiet:
                status.update(f"planning: {stage}")

        with status:
            result = run_plan(loaded, cartesian=cartesian, progress=progress)
        folder = out if out is not None else Path("out") / loaded.name
        checkpoint()
        data, paths = write_plan(result, folder)
        if json_output:
            sys.stdout.write(json.dumps(data, indent=2) + "\n")
        if not quiet:
            _print_plan(data, folder)
        return 0 if result.ok else 1

    code = _run(debug, work)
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


def _nodes_cell(action: dict[str, Any]) -> str:
    """``27 reached of 27 valid``, and the SDG edges a whole-body plan could not sweep."""
    n = action.get("nodes")
    if n is None:
        return "–"
    unswept = len(action.get("unswept_edges", []))
    return f"{n['reached']} reached of {n['valid']} valid" + (
        f", {unswept} edges unswept" if unswept else ""
    )


def _print_plan(data: dict[str, Any], folder: Path) -> None:
    table = Table(title=f"{data['task']}: {data['goal']}", title_justify="left", show_edge=False)
    for column in ("action", "medium", "performance", "contact path [m]", "execution [s]", "nodes"):
        table.add_column(column)
    for a in data["actions"]:
        execution = a["metrics"]["execution_time_s"]
        _add_row(
            table,
            a["action"],
            a["medium"],
            f"{100 * a['metrics']['performance']:.1f} %",
            f"{a['metrics']['cartesian_distance_m']:.2f}",
            "–" if execution is None else f"{execution:.2f}",
            _nodes_cell(a),
        )
    stderr.print(table)
    metrics = data["metrics"]
    how = "replayed" if data["mode"] == "replay" else f"with {data['strategy']}"
    parts = [f"performance {100 * metrics['performance']:.1f} % {how}"]
    if data["mode"] != "replay":
        parts.append(f"computation {metrics['computation_time_s']:.3f} s")
    if metrics.get("execution_time_s") is not None:
        parts.append(f"execution {metrics['execution_time_s']:.2f} s")
    validation = data.get("validation")
    if validation is not None:
        parts.append("valid" if validation["ok"] else "INVALID")
    stderr.print(", ".join(parts) + f" — files in {escape(str(folder))}/", highlight=False)
    for problem in data["problems"]:
        stderr.print(f"[bold red]failed:[/] {escape(problem)}", highlight=False)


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


@app.command()
def simulate(
    trajectory: TrajectoryArg,
    task: TaskOpt,
    out: ReplayOutOpt = None,
    goal: GoalOpt = None,
    seed: ReplaySeedOpt = None,
    json_output: JsonOpt = False,
    debug: Debug = False,
) -> None:
    """Replay a trajectory over the task's particles and report the predicted outcome.

    Forward kinematics of the trajectory's positions drives the contact model, as `wipe plan` does for its own report; the trajectory is validated as `wipe validate` does, and the report says if it fails (the exit code stays 0). Writes report.json, report.md and outcome.png into OUT.
    """  # noqa: E501

    def work() -> None:
        from wipecli.output.write import write_replay
        from wipecli.planning.replay import simulate as run_simulate
        from wipecli.task import load_task

        loaded = load_task(task, goal=goal)
        result = run_simulate(trajectory, loaded, seed=_checked_seed(seed))
        folder = out if out is not None else Path("out") / loaded.name / "simulate"
        checkpoint()
        data, _ = write_replay(result, folder)
        if json_output:
            sys.stdout.write(json.dumps(data, indent=2) + "\n")
        _print_plan(data, folder)

    _run(debug, work)


@app.command("validate")
def validate_command(
    trajectory: TrajectoryArg,
    task: TaskOpt,
    goal: GoalOpt = None,
    seed: ReplaySeedOpt = None,
    json_output: JsonOpt = False,
    debug: Debug = False,
) -> None:
    """Check a trajectory: joint limits, velocities and accelerations, collisions, TCP path.

    Prints the count of each kind of violation and the violations with their point index (the worst per point, kind and joint; the first 100); exits 1 if there is any.
    """  # noqa: E501

    def work() -> int:
        from wipecli.planning.replay import validate_file
        from wipecli.task import load_task

        report = validate_file(trajectory, load_task(task, goal=goal), seed=_checked_seed(seed))
        data = report.to_json()
        if json_output:
            sys.stdout.write(json.dumps(data, indent=2) + "\n")
        verdict = "[green]valid[/]" if report.ok else "[bold red]INVALID[/]"
        deviation = report.max_tcp_deviation_m
        deviation_text = (
            "TCP deviation not checked (the file has no SDG references)"
            if deviation is None
            else f"largest TCP deviation in contact {1000 * deviation:.1f} mm"
        )
        stderr.print(
            f"{verdict}: {report.collisions} of {report.configurations} configurations "
            f"(points and interpolated samples) in collision, {report.limit_violations} limit "
            f"violations, {deviation_text}",
            highlight=False,
        )
        if report.counts:
            found = ", ".join(f"{kind} {n}" for kind, n in report.counts.items())
            stderr.print(f"found: {escape(found)}", highlight=False)
        for v in report.violations:
            stderr.print(f"  point {v.index}: {escape(v.kind)} {escape(v.detail)}", highlight=False)
        if report.unlisted:
            stderr.print(
                f"  ... and {report.unlisted} more (listed: the first {len(report.violations)} "
                "by point)",
                highlight=False,
            )
        return 0 if report.ok else 1

    code = _run(debug, work)
    if code:
        raise typer.Exit(code)


@app.command()
def schema(debug: Debug = False) -> None:
    """Print the task file's JSON Schema."""

    def work() -> None:
        from wipecli.task import task_json_schema

        sys.stdout.write(json.dumps(task_json_schema(), indent=2) + "\n")

    _run(debug, work)


def _add_row(table: Table, *cells: str) -> None:
    """Add a row of plain text (user names and paths are never read as rich markup)."""
    table.add_row(*(escape(cell) for cell in cells))


def _print_summary(checked: Any) -> None:
    task = checked.task
    spec = task.spec
    stdout.print(f"[bold]Task[/] {spec.name}  ({task.file})", highlight=False)
    robot = task.robot
    stdout.print(
        f"[bold]Robot[/] {robot.name}: {robot.base_type} base at {list(spec.robot.base)}, "
        f"{len(robot.active_joints)} active joints, tool mount '{robot.tool_mount_frame}'",
        highlight=False,
    )
    tools = Table(title="Tools", title_justify="left", show_edge=False)
    for column in ("name", "area of effect [m]", "free yaw [rad]", "absorbs", "pushes"):
        tools.add_column(column)
    for tool in spec.tools:
        yaw = tool.free_dof.yaw
        _add_row(
            tools,
            tool.name,
            f"{tool.area_of_effect[0]} x {tool.area_of_effect[1]}",
            f"{yaw.min:.3f} .. {yaw.max:.3f} step {yaw.step:.4f}" if yaw else "none",
            ", ".join(tool.can_absorb) or "-",
            ", ".join(tool.can_push) or "-",
        )
    surfaces = Table(title="Surfaces", title_justify="left", show_edge=False)
    for column in ("name", "size [m]", "skim edges", "collect goal", "body"):
        surfaces.add_column(column)
    for s in spec.surfaces:
        _add_row(
            surfaces,
            s.name,
            f"{s.size[0]} x {s.size[1]}",
            ", ".join(s.skim_edges) or "-",
            str(list(s.collect_goal)) if s.collect_goal else "-",
            s.body or "(touching objects)",
        )
    media = Table(title="Media", title_justify="left", show_edge=False)
    for column in ("name", "kind", "surface", "particles"):
        media.add_column(column)
    for m in spec.media:
        source = m.particles.file or m.particles.distribution
        _add_row(
            media,
            m.name,
            m.kind,
            m.surface,
            f"{checked.particle_counts[m.name]} ({source})",
        )
    obstacles = Table(title="Scene objects", title_justify="left", show_edge=False)
    for column in ("name", "shape", "position [m]", "role"):
        obstacles.add_column(column)
    for obj in spec.scene:
        if obj.box is not None:
            shape = "box " + " x ".join(str(v) for v in obj.box)
        elif obj.cylinder is not None:
            shape = f"cylinder r {obj.cylinder.radius} h {obj.cylinder.height}"
        else:
            shape = f"mesh {obj.mesh}"
        roles = ", ".join(checked.roles[obj.name]) or "-"
        _add_row(obstacles, obj.name, shape, str(list(obj.pose.xyz)), roles)
    for table in (tools, surfaces, media, obstacles):
        stdout.print()
        stdout.print(table)
