"""``outcome.png``: per wiping action, the SDG over the medium before, and the medium after
(over the tool path in contact: the ideal one of ``--cartesian``, else the executed one);
under them, for a trajectory, a timeline of its segments.

matplotlib is imported here only, lazily, with the non-interactive Agg backend.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from wipecli.medium import ParticleState, collected
from wipecli.planning.result import PlanResult
from wipecli.report.summary import unreached_goals
from wipecli.sdg.graph import GOAL_KINDS
from wipecli.trajectory.time_shares import owned_interval, time_shares

_STATE_STYLE = {
    ParticleState.ON: ("#1f77b4", "on"),
    ParticleState.ABSORBED: ("#2ca02c", "absorbed"),
    ParticleState.OFF: ("#d62728", "off"),
}

_TIMELINE = {  # segment kind: colour, top to bottom: the moves off the surface, then contact
    "base": "#8c564b",
    "transit": "#7f7f7f",
    "retract": "#ff7f0e",
    "approach": "#17becf",
    "contact": "#2ca02c",
}


def outcome_png(result: PlanResult) -> bytes:
    """The outcome picture as PNG bytes (deterministic for the same plan)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
    from matplotlib.patches import Polygon, Rectangle

    rows = max(1, len(result.actions))
    # a timeline of the segments, when the trajectory labels any
    timeline = result.trajectory is not None and bool(result.trajectory.segments)
    # per action a row of surfaces and a row for their legends, where they cover nothing
    heights = [5.2, 0.55] * rows + ([2.0] if timeline else [])
    figure = plt.figure(figsize=(12, sum(heights)))
    grid = figure.add_gridspec(len(heights), 2, height_ratios=heights)
    axes = [[figure.add_subplot(grid[2 * r, c]) for c in range(2)] for r in range(rows)]
    legends = [[figure.add_subplot(grid[2 * r + 1, c]) for c in range(2)] for r in range(rows)]
    for row, plan in enumerate(result.actions):
        surface = result.scene.surfaces[plan.grounded.surface]
        sx, sy = surface.size
        low, high = _extent(plan, surface)
        for ax in axes[row]:
            ax.add_patch(Rectangle((0, 0), sx, sy, fill=False, lw=1.5, color="black"))
            for name, footprint in surface.footprints.items():
                ax.add_patch(Polygon(footprint, closed=True, color="#999999", alpha=0.6))
                centre = footprint.mean(axis=0)
                if 0 <= centre[0] <= sx and 0 <= centre[1] <= sy:
                    ax.annotate(name, centre, ha="center", va="center", fontsize=7)
            for k, edge in enumerate(surface.skim_edges if plan.grounded.name == "skim" else ()):
                label = "allowed edge" if k == 0 else None
                ax.plot(*_edge_line(edge, sx, sy), color="#ff7f0e", lw=4, alpha=0.6, label=label)
            ax.set_xlim(low[0], high[0])
            ax.set_ylim(low[1], high[1])
            ax.set_aspect("equal")
            ax.set_xlabel("surface x [m]")
            ax.set_ylabel("surface y [m]")
        before, after = axes[row]
        xy0 = plan.before.xy
        before.scatter(xy0[:, 0], xy0[:, 1], s=5, color="#1f77b4", alpha=0.5, label="particles")
        if plan.sdg is not None:
            motion = result.motions[row] if result.motions else None
            _draw_sdg(before, plan, motion)
            count = len(plan.sdg.branches)
            title = f"{result.strategy.upper()} SDG, {count} branch{'' if count == 1 else 'es'}"
        else:
            title = "before"
            _draw_tool_path(before, result, plan, surface)
        before.set_title(f"{plan.grounded.name} {plan.grounded.medium.name}: {title}", fontsize=10)
        _legend_under(before, legends[row][0])
        if plan.sdg is not None:  # the ideal path of --cartesian, or the executed one
            _draw_tool_path(after, result, plan, surface)
        for chosen, points, color, label in _after_groups(plan, surface):
            if chosen.any():
                after.scatter(
                    points[chosen, 0],
                    points[chosen, 1],
                    s=6,
                    color=color,
                    label=f"{label} ({int(chosen.sum())})",
                )
        if surface.collect_goal is not None and plan.grounded.name == "collect":
            goal = surface.collect_goal
            circle = plt.Circle(
                goal, plan.sphere_radius_m, fill=False, ls="--", color="#bcbd22",
                label="collect goal, r_s",
            )  # fmt: skip
            after.add_patch(circle)
        after.set_title(
            f"after: performance {100 * plan.outcome.performance:.1f} %, "
            f"{plan.outcome.cartesian_distance_m:.2f} m in contact",
            fontsize=10,
        )
        _legend_under(after, legends[row][1])
    if timeline:
        _draw_timeline(figure.add_subplot(grid[2 * rows, :]), result.trajectory)
    figure.suptitle(f"{result.task.name}: {result.symbolic.goal}", fontsize=12)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110, bbox_inches="tight", metadata={"Software": None})
    plt.close(figure)
    return buffer.getvalue()


def _extent(plan, surface) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """The corners of the area drawn: the surface and every particle after the action
    (those pushed off too), with a margin of 8 % of the surface's longer side."""
    margin = 0.08 * max(surface.size)
    final = plan.outcome.particles.xy
    low = final.min(axis=0, initial=0.0)
    high = np.maximum(np.asarray(surface.size, dtype=float), final.max(axis=0, initial=0.0))
    return low - margin, high + margin


def _after_groups(plan, surface) -> list[tuple[np.ndarray, np.ndarray, str, str]]:  # noqa: ANN001
    """The particles after the action as (mask, positions, colour, label) groups: one per
    state, a collect's ``on`` split into those Eq. 5 counts and the rest. An absorbed
    particle is drawn where it was absorbed from (its initial position)."""
    final = plan.outcome.particles
    groups = []
    for state, (color, label) in _STATE_STYLE.items():
        chosen = final.state == state
        points = final.xy if state != ParticleState.ABSORBED else final.xy0
        if state == ParticleState.ON and plan.grounded.name == "collect":
            near = collected(final, surface.collect_goal, plan.sphere_radius_m)
            groups.append((near, points, "#ff7f0e", "collected"))
            chosen = chosen & ~near
            label = "on, not collected"
        groups.append((chosen, points, color, label))
    return groups


def _legend_under(ax: Any, room: Any) -> None:
    """The legend of ``ax`` in ``room``, the blank axes under it."""
    room.axis("off")
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        room.legend(handles, labels, loc="upper center", ncol=4, fontsize=7, frameon=False)


def _edge_line(edge: str, sx: float, sy: float) -> tuple[list[float], list[float]]:
    return {
        "+x": ([sx, sx], [0, sy]),
        "-x": ([0, 0], [0, sy]),
        "+y": ([0, sx], [sy, sy]),
        "-y": ([0, sx], [0, 0]),
    }[edge]


def _draw_timeline(ax, trajectory) -> None:  # noqa: ANN001
    """The trajectory's segments over time, one row per kind, with each kind's seconds;
    with several wiping actions, one contact row per action."""
    t = trajectory.times - trajectory.times[0]
    shares = time_shares(trajectory)
    labels = _contact_rows(trajectory.segments)
    rows = [k for k in _TIMELINE if k != "contact"] + list(dict.fromkeys(labels.values()))
    spans: dict[str, list[tuple[float, float]]] = {row: [] for row in rows}
    for segment in trajectory.segments:
        begin, end = owned_interval(t, segment.start, segment.end)
        key = (segment.action, segment.medium, segment.surface)
        row = labels[key] if segment.kind == "contact" else segment.kind
        spans[row].append((begin, end - begin))
    for k, row in enumerate(rows):
        ax.broken_barh(spans[row], (k - 0.4, 0.8), color=_TIMELINE[row.split()[0]])
    seconds = {row: sum(d for _, d in spans[row]) for row in rows}
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"{row} {seconds[row]:.1f} s" for row in rows], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0.0, max(float(t[-1]), 1e-9))
    ax.set_xlabel("time [s]")
    runs = shares.contact_runs
    title = f"execution {float(t[-1]):.2f} s: {runs} contact run{'' if runs == 1 else 's'}"
    if runs > 1:
        title += f", {shares.between_runs_s:.1f} s between them"
    ax.set_title(title, fontsize=10)


def _contact_rows(segments) -> dict[tuple, str]:  # noqa: ANN001
    """The timeline row of each (action, medium, surface) that has contact segments:
    ``contact``, or where the segments name several of them (one that never touched
    its surface included) ``contact <action>`` (with its medium and surface where two
    share the action)."""
    keys = list(
        dict.fromkeys((s.action, s.medium, s.surface) for s in segments if s.kind == "contact")
    )
    labelled = list(dict.fromkeys((s.action, s.medium, s.surface) for s in segments if s.action))
    if len(set(labelled) | set(keys)) <= 1:
        return dict.fromkeys(keys, "contact")
    actions = [action for action, _, _ in dict.fromkeys(labelled + keys)]

    def row(key: tuple) -> str:
        named = key[:1] if actions.count(key[0]) == 1 else key
        return " ".join(["contact", *(str(name) for name in named if name)])

    return {key: row(key) for key in keys}


def _draw_tool_path(ax, result: PlanResult, plan, surface) -> None:  # noqa: ANN001
    """The TCP path in contact over the surface: a ``--cartesian`` plan's ideal one, a
    whole-body plan's or a replayed trajectory's executed one."""
    if plan.end < plan.start:
        return
    local = surface.to_surface(result.tool_path.positions[plan.start : plan.end + 1])
    contact = result.contact[plan.start : plan.end + 1]
    xy = np.where(contact[:, None], local[:, :2], np.nan)
    ax.plot(
        xy[:, 0], xy[:, 1], color="#444444", lw=0.8, alpha=0.7, zorder=0.5,
        label="tool path in contact",
    )  # fmt: skip


def _draw_sdg(ax, plan, motion) -> None:  # noqa: ANN001
    """The SDG's edges with their directions, its nodes and goals, the disconnected and
    the rejected nodes; for a whole-body plan (``motion``) the nodes it abandoned
    and those it never reached apart from the reached ones."""
    sdg = plan.sdg
    nodes = sdg.nodes
    kinds = np.array(sdg.node_kind)
    swept = [edge for branch in sdg.branches for edge in branch.edges]
    if swept:
        # one quiver for every edge: an annotation per edge took most of the picture's
        # time on a large SDG (the table's 700 edges: 1.0 of 2.0 s)
        ends = np.asarray(swept, dtype=int)
        tail, step = nodes[ends[:, 0]], nodes[ends[:, 1]] - nodes[ends[:, 0]]
        ax.quiver(
            tail[:, 0], tail[:, 1], step[:, 0], step[:, 1], angles="xy", scale_units="xy",
            scale=1.0, color="#444444", width=0.0025, headwidth=4.5, headlength=6.0,
            headaxislength=5.0, zorder=2,
        )  # fmt: skip
    ids = np.flatnonzero(kinds == "coverage")
    apart = {int(i) for i in sdg.disconnected}
    abandoned = set() if motion is None else set(motion.abandoned_of(ids))
    missed = set() if motion is None else set(ids) - motion.reached - abandoned - apart
    reached = [i for i in ids if i not in abandoned | missed | apart]
    styles = (
        (reached, {"color": "#2ca02c"}, "nodes" if motion is None else "nodes reached"),
        (sorted(missed), {"facecolor": "none", "edgecolor": "#2ca02c"}, "nodes not reached"),
        (sorted(abandoned), {"facecolor": "none", "edgecolor": "#7f7f7f"}, "abandoned"),
        (sorted(apart), {"facecolor": "none", "edgecolor": "#000000"}, "disconnected"),
    )
    for chosen, style, label in styles:
        if chosen:
            points = nodes[chosen]
            ax.scatter(points[:, 0], points[:, 1], s=14, zorder=3, label=label, **style)
    leads = nodes[kinds == "lead_in"]
    if len(leads):
        ax.scatter(
            leads[:, 0], leads[:, 1], s=6, color="#2ca02c", alpha=0.5, zorder=3,
            label="lead-ins",
        )  # fmt: skip
    rejected = plan.nodes.rejected
    if len(rejected):
        ax.scatter(
            rejected[:, 0],
            rejected[:, 1],
            s=18,
            marker="x",
            color="#d62728",
            zorder=3,
            label="rejected nodes",
        )
    goal_ids = np.flatnonzero(np.isin(kinds, GOAL_KINDS))
    unreached = set() if motion is None else set(unreached_goals(sdg, motion))
    for chosen, style, label in (
        ([i for i in goal_ids if i not in unreached], {"color": "#ffbf00"}, "goal"),
        # white inside, not hollow: the allowed edge's orange line under it looked filled
        (sorted(unreached), {"facecolor": "white"}, "goal not reached"),
    ):
        if chosen:
            points = nodes[chosen]
            ax.scatter(
                points[:, 0], points[:, 1], s=60, marker="*", edgecolor="black", zorder=4,
                label=label, **style,
            )  # fmt: skip
