"""What ``wipe`` prints: a plan's or replay's table and summary, a task file's summary."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from rich.markup import escape
from rich.table import Table

from wipecli.cli.running import stderr, stdout


def add_row(table: Table, *cells: str) -> None:
    """Add a row of plain text (user names and paths are never read as rich markup)."""
    table.add_row(*(escape(cell) for cell in cells))


def print_summary(checked: Any) -> None:
    task = checked.task
    spec = task.spec
    stdout.print(f"[bold]Task[/] {escape(f'{spec.name}  ({task.file})')}", highlight=False)
    robot = task.robot
    about = (
        f"{robot.name}: {robot.base_type} base at {list(spec.robot.base)}, "
        f"{len(robot.active_joints)} active joints, tool mount '{robot.tool_mount_frame}'"
    )
    stdout.print(f"[bold]Robot[/] {escape(about)}", highlight=False)
    tools = Table(title="Tools", title_justify="left", show_edge=False)
    for column in ("name", "area of effect [m]", "free yaw [rad]", "absorbs", "pushes"):
        tools.add_column(escape(column))
    for tool in spec.tools:
        yaw = tool.free_dof.yaw
        add_row(
            tools,
            tool.name,
            f"{tool.area_of_effect[0]} x {tool.area_of_effect[1]}",
            f"{yaw.min:.3f} .. {yaw.max:.3f} step {yaw.step:.4f}" if yaw else "none",
            ", ".join(tool.can_absorb) or "-",
            ", ".join(tool.can_push) or "-",
        )
    surfaces = Table(title="Surfaces", title_justify="left", show_edge=False)
    for column in ("name", "size [m]", "skim edges", "collect goal", "body"):
        surfaces.add_column(escape(column))
    for s in spec.surfaces:
        add_row(
            surfaces,
            s.name,
            f"{s.size[0]} x {s.size[1]}",
            ", ".join(s.skim_edges) or "-",
            str(list(s.collect_goal)) if s.collect_goal else "-",
            s.body
            or ", ".join(o for o, r in checked.roles.items() if f"carries {s.name}" in r)
            or "none",
        )
    media = Table(title="Media", title_justify="left", show_edge=False)
    for column in ("name", "kind", "surface", "particles"):
        media.add_column(escape(column))
    for m in spec.media:
        source = m.particles.file or m.particles.distribution
        add_row(
            media,
            m.name,
            m.kind,
            m.surface,
            f"{checked.particle_counts[m.name]} ({source})",
        )
    obstacles = Table(title="Scene objects", title_justify="left", show_edge=False)
    for column in ("name", "shape", "position [m]", "role"):
        obstacles.add_column(escape(column))
    for obj in spec.scene:
        if obj.box is not None:
            shape = "box " + " x ".join(str(v) for v in obj.box)
        elif obj.cylinder is not None:
            shape = f"cylinder r {obj.cylinder.radius} h {obj.cylinder.height}"
        else:
            shape = f"mesh {obj.mesh}"
        roles = ", ".join(checked.roles[obj.name]) or "-"
        add_row(obstacles, obj.name, shape, str(list(obj.pose.xyz)), roles)
    for table in (tools, surfaces, media, obstacles):
        stdout.print()
        stdout.print(table)


def nodes_cell(action: dict[str, Any]) -> str:
    """``27 reached of 27 valid``, and the SDG edges and goal nodes a whole-body plan
    could not sweep or reach."""
    n = action.get("nodes")
    if n is None:
        return "–"
    unswept = len(action.get("unswept_edges", []))
    goals = len(action.get("unreached_goals", []))
    return (
        f"{n['reached']} reached of {n['valid']} valid"
        + (f", {unswept} edge{'' if unswept == 1 else 's'} unswept" if unswept else "")
        + (f", {goals} goal{'' if goals == 1 else 's'} unreached" if goals else "")
    )


def print_plan(data: dict[str, Any], folder: Path) -> None:
    # lazily: report.markdown brings the validation package (0.45 s) that `wipe --help` needs not
    from wipecli.report.markdown import nothing_wiped

    if not data["actions"]:
        text = f"{data['task']}: {data['goal']}: {nothing_wiped(data)}"
        stderr.print(escape(text), highlight=False)
    title = escape(f"{data['task']}: {data['goal']}")
    table = Table(title=title, title_justify="left", show_edge=False)
    for column in ("action", "medium", "performance", "contact path [m]", "execution [s]", "nodes"):
        table.add_column(escape(column))
    for a in data["actions"]:
        execution = a["metrics"]["execution_time_s"]
        add_row(
            table,
            a["action"],
            a["medium"],
            f"{100 * a['metrics']['performance']:.1f} %",
            f"{a['metrics']['cartesian_distance_m']:.2f}",
            "–" if execution is None else f"{execution:.2f}",
            nodes_cell(a),
        )
    if data["actions"]:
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
    print_problems(data)


def print_problems(data: Any) -> None:
    """Why a plan or replay failed, one line per problem (nothing when it succeeded)."""
    for problem in data["problems"]:
        stderr.print(f"[bold red]failed:[/] {escape(problem)}", highlight=False)


def print_validation(report: Any) -> None:
    """``wipe validate``'s verdict, the count of each kind, and the listed violations."""
    from wipecli.validation import Tolerances  # lazily: `wipe --help` needs none of it
    from wipecli.validation.report import TCP_DEVIATION, TCP_DEVIATION_BAND, UNCHECKED_TCP

    verdict = "[green]valid[/]" if report.ok else "[bold red]INVALID[/]"
    deviation = report.max_tcp_deviation_m
    deviation_text = (
        UNCHECKED_TCP
        if deviation is None
        else f"{TCP_DEVIATION} {1000 * deviation:.1f} mm (allowed "
        f"{1000 * Tolerances().tcp_deviation_m:g} mm; {TCP_DEVIATION_BAND})"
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
    if report.violations:
        stderr.print("the worst per point, kind and joint:", highlight=False)
    for v in report.violations:
        # each detail says what failed; most say where, the others get their point
        named = re.search(rf"\b(point {v.index}|from {v.index} to)\b", v.detail) is not None
        line = v.detail if named else f"point {v.index}: {v.detail}"
        stderr.print(f"  {escape(line)}", highlight=False)
    if report.unlisted:
        stderr.print(
            f"  ... and {report.unlisted} more (listed: the first {len(report.violations)} "
            "by point)",
            highlight=False,
        )
