"""``outcome.png``: per wiping action, the SDG over the medium before, and the medium after
(with the executed tool path of a whole-body plan); under them, for a trajectory, a
timeline of its segments.

matplotlib is imported here only, lazily, with the non-interactive Agg backend.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from wipecli.medium import ParticleState, collected
from wipecli.planning.result import PlanResult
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
    heights = [5.2] * rows + ([2.0] if timeline else [])
    figure = plt.figure(figsize=(12, sum(heights)))
    grid = figure.add_gridspec(len(heights), 2, height_ratios=heights)
    axes = [[figure.add_subplot(grid[r, c]) for c in range(2)] for r in range(rows)]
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
            for edge in surface.skim_edges if plan.grounded.name == "skim" else ():
                ax.plot(*_edge_line(edge, sx, sy), color="#ff7f0e", lw=4, alpha=0.6)
            ax.set_xlim(low[0], high[0])
            ax.set_ylim(low[1], high[1])
            ax.set_aspect("equal")
            ax.set_xlabel("surface x [m]")
            ax.set_ylabel("surface y [m]")
        before, after = axes[row]
        xy0 = plan.before.xy
        before.scatter(xy0[:, 0], xy0[:, 1], s=5, color="#1f77b4", alpha=0.5, label="particles")
        if plan.sdg is not None:
            _draw_sdg(before, plan)
            count = len(plan.sdg.branches)
            title = f"{result.strategy.upper()} SDG, {count} branch{'' if count == 1 else 'es'}"
        else:
            title = "before"
            _draw_tool_path(before, result, plan, surface)
        before.set_title(f"{plan.grounded.name} {plan.grounded.medium.name}: {title}", fontsize=10)
        _legend_below(before)
        if plan.sdg is not None and result.trajectory is not None:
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
            circle = plt.Circle(goal, plan.sphere_radius_m, fill=False, ls="--", color="#bcbd22")
            after.add_patch(circle)
        after.set_title(
            f"after: performance {100 * plan.outcome.performance:.1f} %, "
            f"{plan.outcome.cartesian_distance_m:.2f} m in contact",
            fontsize=10,
        )
        if after.get_legend_handles_labels()[0]:
            _legend_below(after)
    if timeline:
        _draw_timeline(figure.add_subplot(grid[rows, :]), result.trajectory)
    figure.suptitle(f"{result.task.name}: {result.symbolic.goal}", fontsize=12)
    figure.tight_layout()
    if timeline:  # room for the legends under the surfaces, which tight_layout leaves out
        figure.subplots_adjust(hspace=0.32 if rows == 1 else 0.25)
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


def _legend_below(ax: Any) -> None:
    """The legend in a row under the axes, where it covers no particle or node."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4, fontsize=7, frameon=False)


def _edge_line(edge: str, sx: float, sy: float) -> tuple[list[float], list[float]]:
    return {
        "+x": ([sx, sx], [0, sy]),
        "-x": ([0, 0], [0, sy]),
        "+y": ([0, sx], [sy, sy]),
        "-y": ([0, sx], [0, 0]),
    }[edge]


def _draw_timeline(ax, trajectory) -> None:  # noqa: ANN001
    """The trajectory's segments over time, one row per kind, with each kind's seconds."""
    t = trajectory.times - trajectory.times[0]
    spans: dict[str, list[tuple[float, float]]] = {kind: [] for kind in _TIMELINE}
    shares = time_shares(trajectory)
    for segment in trajectory.segments:
        begin, end = owned_interval(t, segment.start, segment.end)
        spans[segment.kind].append((begin, end - begin))
    kinds = list(_TIMELINE)
    for row, kind in enumerate(kinds):
        ax.broken_barh(spans[kind], (row - 0.4, 0.8), color=_TIMELINE[kind])
    ax.set_yticks(range(len(kinds)))
    ax.set_yticklabels([f"{k} {shares.by_kind_s[k]:.1f} s" for k in kinds], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0.0, max(float(t[-1]), 1e-9))
    ax.set_xlabel("time [s]")
    runs = shares.contact_runs
    title = f"execution {float(t[-1]):.2f} s: {runs} contact run{'' if runs == 1 else 's'}"
    if runs > 1:
        title += f", {shares.between_runs_s:.1f} s between them"
    ax.set_title(title, fontsize=10)


def _draw_tool_path(ax, result: PlanResult, plan, surface) -> None:  # noqa: ANN001
    """The executed TCP path in contact over the surface (a whole-body plan's or a
    replayed trajectory's)."""
    if plan.end < plan.start:
        return
    local = surface.to_surface(result.tool_path.positions[plan.start : plan.end + 1])
    contact = result.contact[plan.start : plan.end + 1]
    xy = np.where(contact[:, None], local[:, :2], np.nan)
    ax.plot(
        xy[:, 0], xy[:, 1], color="#444444", lw=0.8, alpha=0.7, zorder=0.5,
        label="tool path in contact",
    )  # fmt: skip


def _draw_sdg(ax, plan) -> None:  # noqa: ANN001
    sdg = plan.sdg
    nodes = sdg.nodes
    kinds = np.array(sdg.node_kind)
    for branch in sdg.branches:
        points = nodes[list(branch.node_ids)]
        for a, b in zip(points[:-1], points[1:], strict=True):
            ax.annotate(
                "",
                xy=b,
                xytext=a,
                arrowprops={"arrowstyle": "->", "color": "#444444", "lw": 0.9},
            )
    coverage = nodes[kinds == "coverage"]
    if len(coverage):
        ax.scatter(coverage[:, 0], coverage[:, 1], s=14, color="#2ca02c", zorder=3, label="nodes")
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
    goals = nodes[(kinds == "goal") | (kinds == "virtual_goal")]
    if len(goals):
        ax.scatter(
            goals[:, 0],
            goals[:, 1],
            s=60,
            marker="*",
            color="#ffbf00",
            edgecolor="black",
            zorder=4,
            label="goal",
        )
