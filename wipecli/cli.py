"""The ``wipe`` command line: parses arguments, calls the library, renders with rich.

Errors are mapped to exit codes (DESIGN §2.1): 2 for bad input, 1 for a plan
that failed; a user sees one clear message and no traceback unless ``--debug``.
"""

from __future__ import annotations

import json
import logging
import sys
from collections.abc import Callable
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


def _run(debug: bool, work: Callable[[], T]) -> T:
    """Run ``work``; map a WipeError to its message and exit code."""
    logging.basicConfig(
        level=logging.DEBUG if debug else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )
    try:
        return work()
    except WipeError as e:
        if debug:
            stderr.print_exception()
        stderr.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True)
        raise typer.Exit(e.exit_code) from None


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
        from wipecli.symbolic import plan_symbolic
        from wipecli.task import load_task

        loaded = load_task(task, goal=goal)
        symbolic = plan_symbolic(loaded)
        _print_summary(loaded)
        stdout.print(f"\n[bold]Goal[/] ({symbolic.goal_source}): {symbolic.goal}", highlight=False)
        plan = Table(title="Symbolic plan", title_justify="left", show_edge=False)
        plan.add_column("#", justify="right")
        plan.add_column("action")
        for i, step in enumerate(symbolic.actions, 1):
            _add_row(plan, str(i), str(step))
        stdout.print(plan)

    _run(debug, work)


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


def _print_summary(task: Any) -> None:
    from wipecli.planning.particles import initial_particles
    from wipecli.scene import build_scene

    spec = task.spec
    scene = build_scene(task)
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
            f"{len(initial_particles(task, m.name, scene.surfaces[m.surface]))} ({source})",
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
        roles = [f"carries {s.name}" for s in scene.surfaces.values() if obj.name in s.body]
        roles += [
            f"obstacle to {s.name}" for s in scene.surfaces.values() if obj.name in s.obstacles
        ]
        _add_row(obstacles, obj.name, shape, str(list(obj.pose.xyz)), ", ".join(roles) or "-")
    for table in (tools, surfaces, media, obstacles):
        stdout.print()
        stdout.print(table)
