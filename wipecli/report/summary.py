"""The plan report (DESIGN §2.5) as plain JSON data."""

from __future__ import annotations

from importlib import metadata
from typing import TYPE_CHECKING, Any

from wipecli.outcome.replay import state_counts
from wipecli.outcome.spans import action_spans, segment_owners
from wipecli.planning.result import ActionPlan, PlanResult
from wipecli.trajectory.time_shares import owned_interval, time_shares

if TYPE_CHECKING:
    from wipecli.motion.action_motion import ActionMotion
    from wipecli.sdg.graph import Sdg

_PACKAGES = (
    "wipecli", "numpy", "scipy", "pin", "coal", "python-fcl", "trimesh", "toppra",
    "unified-planning", "up-pyperplan",
)  # fmt: skip


def versions() -> dict[str, str]:
    """Installed versions of wipecli and the libraries that shape its results."""
    found = {}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def _execution(plan: ActionPlan, trajectory: Any) -> float | None:
    """The seconds of the action's own segments (:func:`segment_owners`), each with the
    motion into its first point; of its samples where the file has no segments."""
    if plan.end < plan.start:
        return None
    times, segments = trajectory.times, trajectory.segments
    spans = action_spans(segments)  # the action's contact runs lie within its samples
    index = next(
        (i for i, span in enumerate(spans) if plan.start <= span.start <= span.end <= plan.end),
        None,
    )
    if index is None:
        begin, end = owned_interval(times, plan.start, plan.end)
        return end - begin
    total = 0.0
    for s, owner in zip(segments, segment_owners(segments), strict=True):
        if owner == index:
            begin, end = owned_interval(times, s.start, s.end)
            total += end - begin
    return total


def _action(plan: ActionPlan, motion: Any | None, trajectory: Any | None) -> dict[str, Any]:
    g = plan.grounded
    execution = None if trajectory is None else _execution(plan, trajectory)
    entry: dict[str, Any] = {
        "action": g.name,
        "tool": g.tool.name,
        "medium": g.medium.name,
        "surface": g.surface,
        "metrics": {
            "performance": plan.outcome.performance,
            "cartesian_distance_m": plan.outcome.cartesian_distance_m,
            "execution_time_s": execution,
        },
    }
    if g.name == "skim":
        entry["performance_allowed_edges"] = plan.outcome.performance_allowed_edges
        entry["off_by_edge"] = dict(plan.outcome.off_by_edge)
    if plan.sdg is None or plan.nodes is None:  # a replayed trajectory: no graph
        return entry
    sdg = plan.sdg
    coverage = set(sdg.coverage_ids)
    if motion is None:
        reached = sorted({i for b in sdg.branches for i in b.node_ids} & coverage)
        abandoned: list[int] = []
    else:
        reached = sorted(motion.reached & coverage)
        abandoned = motion.abandoned_of(coverage)
    entry["nodes"] = {
        "generated": plan.nodes.generated,
        "valid": len(plan.nodes.valid),
        "rejected": len(plan.nodes.rejected),
        "reached": len(reached),
        "abandoned": len(abandoned),
    }
    entry["rejected_by"] = _counts(plan.nodes.rejected_by)
    entry["disconnected_nodes"] = [int(i) for i in sdg.disconnected]
    entry["branches"] = len(sdg.branches)
    entry["tree"] = sdg.tree
    entry["abandoned_nodes"] = abandoned
    if motion is not None:
        entry["abandoned_why"] = motion.abandoned_why(coverage)
        entry["unswept_edges"] = [list(e) for e in motion.unswept_edges]
        entry["cut_edges"] = [list(e) for e in motion.cut_edges]
        # valid nodes with an IK solution the tool still never touched: those a branch was
        # cut back from (it could not rise from its end), so the counts add up
        left = coverage - set(reached) - set(abandoned) - set(entry["disconnected_nodes"])
        entry["unreached_nodes"] = sorted(int(i) for i in left)
        entry["unreached_goals"] = unreached_goals(sdg, motion)
    entry["clusters"] = _clusters(trajectory, plan, abandoned)
    entry["unreachable_nodes"] = abandoned
    return entry


def unreached_goals(sdg: Sdg, motion: ActionMotion) -> list[int]:
    """The goal nodes of ``sdg`` the tool never reached, sorted: the collect goal, and the
    skim goals a branch leads to."""
    ends = {b.goal for b in sdg.branches if b.goal is not None}
    ends |= {i for i, kind in enumerate(sdg.node_kind) if kind == "goal"}
    return sorted(int(i) for i in ends - motion.reached)


def _clusters(
    trajectory: Any | None, plan: ActionPlan, unreachable: list[int]
) -> list[dict[str, Any]]:
    """Until capability maps land, one cluster per action: one base pose, and its coverage
    nodes but the ``unreachable`` ones, which no base pose serves (DESIGN §2.5)."""
    if trajectory is None or plan.end < plan.start:
        return []
    names = trajectory.joint_names
    if names[:3] != ("base_x", "base_y", "base_yaw"):
        return []
    base = [float(v) for v in trajectory.positions[plan.start, :3]]
    left_out = set(unreachable)
    nodes = [
        i for i, kind in enumerate(plan.sdg.node_kind) if kind == "coverage" and i not in left_out
    ]
    return [{"base_pose": base, "nodes": nodes}]


def _counts(names: tuple[str, ...]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for name in names:
        counts[name] = counts.get(name, 0) + 1
    return dict(sorted(counts.items()))


def _mode(result: PlanResult) -> str:
    if result.cartesian:
        return "cartesian"
    return "replay" if result.strategy == "replay" else "whole-body"


def report(result: PlanResult) -> dict[str, Any]:
    """The report object that ``report.json`` holds and ``--json`` prints."""
    timings = result.timings_s
    data: dict[str, Any] = {
        "task": result.task.name,
        "goal": result.symbolic.goal,
        "plan": [f"{s.name}({', '.join(s.args)})" for s in result.symbolic.actions],
        "mode": _mode(result),
        "strategy": result.strategy,
        "seed": result.task.seed,
        "versions": versions(),
        "ok": result.ok,
        "problems": list(result.problems),
        "actions": [
            _action(a, result.motions[i] if result.motions else None, result.trajectory)
            for i, a in enumerate(result.actions)
        ],
        "metrics": {
            "performance": result.performance,
            "cartesian_distance_m": result.cartesian_distance_m,
            "computation_time_s": timings.get("computation"),
            "validation_time_s": timings.get("validation"),
            "execution_time_s": result.execution_time_s,
            "setup_time_s": {
                "model_load": timings.get("model_load"),
                "planner_load": timings.get("planner_load"),
                "collision_filter": timings.get("collision_filter"),
                "reach_map": timings.get("reach_map"),
                "capability_map": None,
            },
        },
        "validation": None if result.validation is None else result.validation.to_json(),
        "particles": {name: state_counts(p) for name, p in result.final.items()},
    }
    if result.trajectory is not None:
        # turning on the forward kinematics' TCP path: a file may have none of its own
        data["execution"] = time_shares(result.trajectory, result.tool_path.positions).to_json()
    if result.motion_stats:
        data["motion"] = dict(result.motion_stats)
    if result.alternatives:
        data["alternatives"] = [dict(a) for a in result.alternatives]
    return data
