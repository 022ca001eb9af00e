"""The plan report (DESIGN §2.5) as plain JSON data."""

from __future__ import annotations

from importlib import metadata
from typing import Any

from wipecli.outcome.replay import state_counts
from wipecli.planning.result import ActionPlan, PlanResult

_PACKAGES = ("wipecli", "numpy", "scipy", "python-fcl", "pin", "unified-planning", "up-pyperplan")


def versions() -> dict[str, str]:
    """Installed versions of wipecli and the libraries that shape its results."""
    found = {}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def _action(plan: ActionPlan) -> dict[str, Any]:
    g = plan.grounded
    sdg = plan.sdg
    reached = sorted(
        {i for b in sdg.branches for i in b.node_ids if sdg.node_kind[i] == "coverage"}
    )
    entry: dict[str, Any] = {
        "action": g.name,
        "tool": g.tool.name,
        "medium": g.medium.name,
        "surface": g.surface,
        "metrics": {
            "performance": plan.outcome.performance,
            "cartesian_distance_m": plan.outcome.cartesian_distance_m,
            "execution_time_s": None,
        },
    }
    if g.name == "skim":
        entry["performance_allowed_edges"] = plan.outcome.performance_allowed_edges
        entry["off_by_edge"] = dict(plan.outcome.off_by_edge)
    entry["nodes"] = {
        "generated": plan.nodes.generated,
        "valid": len(plan.nodes.valid),
        "rejected": len(plan.nodes.rejected),
        "reached": len(reached),
        "abandoned": 0,
    }
    entry["rejected_by"] = _counts(plan.nodes.rejected_by)
    entry["disconnected_nodes"] = [int(i) for i in sdg.disconnected]
    entry["branches"] = len(sdg.branches)
    entry["tree"] = sdg.tree
    entry["clusters"] = []
    entry["unreachable_nodes"] = []
    return entry


def _counts(names: tuple[str, ...]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for name in names:
        counts[name] = counts.get(name, 0) + 1
    return dict(sorted(counts.items()))


def report(result: PlanResult) -> dict[str, Any]:
    """The report object that ``report.json`` holds and ``--json`` prints."""
    timings = result.timings_s
    data: dict[str, Any] = {
        "task": result.task.name,
        "goal": result.symbolic.goal,
        "plan": [f"{s.name}({', '.join(s.args)})" for s in result.symbolic.actions],
        "mode": "cartesian" if result.cartesian else "whole-body",
        "strategy": result.strategy,
        "seed": result.task.seed,
        "versions": versions(),
        "ok": result.ok,
        "problems": list(result.problems),
        "actions": [_action(a) for a in result.actions],
        "metrics": {
            "performance": result.performance,
            "cartesian_distance_m": result.cartesian_distance_m,
            "computation_time_s": timings["computation"],
            "validation_time_s": None,
            "execution_time_s": None,
            "setup_time_s": {
                "model_load": timings.get("model_load"),
                "planner_load": timings.get("planner_load"),
                "collision_filter": None,
                "capability_map": None,
            },
        },
        "validation": None,
        "particles": {name: state_counts(p) for name, p in result.final.items()},
    }
    if result.alternatives:
        data["alternatives"] = [dict(a) for a in result.alternatives]
    return data


TIMING_KEYS = ("computation_time_s", "validation_time_s", "setup_time_s")
"""Report fields that vary between identical runs (besides ``versions``)."""
