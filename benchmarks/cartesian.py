"""Benchmark of the Cartesian level (issue 3): 3 scenarios × 3 actions × 3 strategies × 5 seeds.

    python benchmarks/cartesian.py [--seeds 5] [--out benchmarks/results/cartesian.md]

Each plan runs ``wipecli.plan`` with the ideal tool pose (``--cartesian``),
trial i with ``--seed i``. Prints the mean performance, Cartesian distance and
the median computation time beside the paper's Table 1, the same with the
paper's plain MST for collect and skim, where the lost particles went, and
writes it all as Markdown.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from machine import describe, loop_ms, speed_note  # noqa: E402  (benchmarks/machine.py)

from wipecli import load_task, plan  # noqa: E402
from wipecli.evaluation import ACTIONS, GOAL_PREDICATE, SCENARIOS, TABLE_1  # noqa: E402
from wipecli.medium import ParticleState  # noqa: E402
from wipecli.task.schema import STRATEGIES  # noqa: E402

TARGETS = {  # best strategy per scenario and action must reach these (issue 3)
    "chopping_board": {"absorb": 0.97, "collect": 0.90, "skim": 0.95},
    "table": {"absorb": 0.93, "collect": 0.85, "skim": 0.90},
    "windshield": {"absorb": 0.97, "collect": 0.90, "skim": 0.95},
}


def with_tree(task, tree: str):  # noqa: ANN001, ANN201
    planner = task.spec.planner.model_copy(update={"tree": tree})
    return dataclasses.replace(task, spec=task.spec.model_copy(update={"planner": planner}))


def losses(action_plan, scene) -> dict[str, int]:  # noqa: ANN001
    """Where the particles went that the metric does not count."""
    g = action_plan.grounded
    surface = scene.surfaces[g.surface]
    final = action_plan.outcome.particles
    r_s = action_plan.sphere_radius_m
    xy0 = final.xy0
    if g.name == "absorb":
        lost = final.state != ParticleState.ABSORBED
    elif g.name == "collect":
        near_goal = np.linalg.norm(final.xy - np.asarray(surface.collect_goal), axis=1) <= r_s
        lost = ~((final.state == ParticleState.ON) & near_goal)
    else:
        lost = final.state != ParticleState.OFF
    nodes = action_plan.nodes.valid
    if len(nodes):
        reach = np.min(np.linalg.norm(xy0[:, None, :] - nodes[None, :, :], axis=2), axis=1)
    else:
        reach = np.full(len(xy0), np.inf)
    unreached = lost & (reach > r_s)
    near_obstacle = np.zeros(len(xy0), dtype=bool)
    for polygon in surface.footprints.values():
        d = np.min(np.linalg.norm(xy0[:, None, :] - polygon[None, :, :], axis=2), axis=1)
        near_obstacle |= d <= 2 * r_s
    result = {
        "lost": int(lost.sum()),
        "beyond r_s of every node": int(unreached.sum()),
        "near an obstacle": int((lost & ~unreached & near_obstacle).sum()),
        "pushed off": int((lost & (final.state == ParticleState.OFF)).sum()),
    }
    if g.name == "skim":
        allowed = set(surface.skim_edges)
        result["off by a wrong edge"] = sum(
            n for edge, n in action_plan.outcome.off_by_edge.items() if edge not in allowed
        )
    result["other"] = result["lost"] - (
        result["beyond r_s of every node"] + result["near an obstacle"] + result["pushed off"]
    )
    return result


def run(seeds: int) -> list[dict]:
    rows = []
    for scenario in SCENARIOS:
        base = load_task(ROOT / "tasks" / f"{scenario}.yaml")
        medium = base.spec.media[0]
        for action in ACTIONS:
            goal = f"({GOAL_PREDICATE[action]} {medium.name} {medium.surface})"
            for strategy in STRATEGIES:
                for tree in ("goal_directed", "mst") if action != "absorb" else ("goal_directed",):
                    trials = []
                    for seed in range(seeds):
                        task = base.with_goal(goal).with_strategy(strategy).with_seed(seed)
                        result = plan(with_tree(task, tree), cartesian=True)
                        a = result.actions[0]
                        trials.append(
                            {
                                "performance": a.outcome.performance,
                                "distance": a.outcome.cartesian_distance_m,
                                "computation": result.timings_s["computation"],
                                "allowed": a.outcome.performance_allowed_edges,
                                "losses": losses(a, result.scene),
                            }
                        )
                    rows.append(
                        {
                            "scenario": scenario,
                            "action": action,
                            "strategy": strategy,
                            "tree": tree,
                            "trials": trials,
                        }
                    )
                    print(
                        f"{scenario:15s} {action:8s} {strategy:5s} {tree:13s} "
                        f"perf {np.mean([t['performance'] for t in trials]):.3f}",
                        file=sys.stderr,
                    )
    return rows


def mean(trials: list[dict], key: str) -> float:
    return float(np.mean([t[key] for t in trials]))


def render(rows: list[dict], seeds: int, wall_s: float, speed: str) -> str:
    by = {(r["scenario"], r["action"], r["strategy"], r["tree"]): r for r in rows}
    times = [t["computation"] for r in rows for t in r["trials"] if r["tree"] == "goal_directed"]
    lines = [
        "# Cartesian level vs the paper's Table 1",
        "",
        f"`python benchmarks/cartesian.py` — {describe()}; seeds 0..{seeds - 1}; "
        f"{len(times)} plans (default goal-directed trees) in {wall_s:.0f} s wall including "
        "the MST comparison.",
        "",
        speed,
        "",
        "Performance is the mean over the seeds; the paper's in brackets. Computation time is "
        "the median per plan (stages 2–5 and the ideal tool path, DESIGN §3).",
        "",
        "| scenario | action | strategy | performance (paper) | plain MST | Cart. dist. m (paper) "
        "| comp. s median (paper) | ≥ paper |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for scenario in SCENARIOS:
        for action in ACTIONS:
            for strategy in STRATEGIES:
                r = by[(scenario, action, strategy, "goal_directed")]
                paper = TABLE_1[(scenario, action, strategy)]
                perf = mean(r["trials"], "performance")
                mst = by.get((scenario, action, strategy, "mst"))
                mst_text = f"{100 * mean(mst['trials'], 'performance'):.1f} %" if mst else "–"
                comp = statistics.median(t["computation"] for t in r["trials"])
                lines.append(
                    f"| {scenario} | {action} | {strategy} | {100 * perf:.1f} % "
                    f"({100 * paper.performance:.2f}) | {mst_text} "
                    f"| {mean(r['trials'], 'distance'):.2f} ({paper.cartesian_distance_m:.2f}) "
                    f"| {comp:.3f} ({paper.computation_time_s:.0f}) "
                    f"| {'yes' if perf >= paper.performance else 'NO'} |"
                )
    lines += ["", "## Targets", ""]
    lines += [
        f"Median computation time of one plan: **{statistics.median(times):.3f} s** "
        f"(target ≤ 0.3 s; max {max(times):.3f} s).",
        "",
    ]
    lines += [
        "| scenario | action | best strategy | performance | target | met |",
        "|---|---|---|---|---|---|",
    ]
    for scenario in SCENARIOS:
        for action in ACTIONS:
            best = max(
                STRATEGIES,
                key=lambda s: mean(
                    by[(scenario, action, s, "goal_directed")]["trials"], "performance"
                ),
            )
            perf = mean(by[(scenario, action, best, "goal_directed")]["trials"], "performance")
            target = TARGETS[scenario][action]
            lines.append(
                f"| {scenario} | {action} | {best} | {100 * perf:.1f} % | {100 * target:.0f} % "
                f"| {'yes' if perf >= target else f'NO (−{100 * (target - perf):.1f} pp)'} |"
            )
    below = [
        (scenario, action, strategy)
        for scenario in SCENARIOS
        for action in ACTIONS
        for strategy in STRATEGIES
        if mean(by[(scenario, action, strategy, "goal_directed")]["trials"], "performance")
        < TABLE_1[(scenario, action, strategy)].performance
    ]
    cells = len(SCENARIOS) * len(ACTIONS) * len(STRATEGIES)
    lines += ["", f"Cells below the paper's performance: **{len(below)}** of {cells}."]
    for scenario, action, strategy in below:
        trials = by[(scenario, action, strategy, "goal_directed")]["trials"]
        gap = TABLE_1[(scenario, action, strategy)].performance - mean(trials, "performance")
        seeds_text = ", ".join(f"{100 * t['performance']:.1f}" for t in trials)
        others = "; ".join(
            f"{other} "
            + ", ".join(
                f"{100 * t['performance']:.1f}"
                for t in by[(scenario, action, other, "goal_directed")]["trials"]
            )
            + " %"
            for other in STRATEGIES
            if other != strategy
        )
        worst = min(range(len(trials)), key=lambda i: trials[i]["performance"])
        lost = ", ".join(f"{v} {k}" for k, v in trials[worst]["losses"].items() if k != "lost")
        lines.append(
            f"- {scenario} {action} {strategy}: −{100 * gap:.1f} pp (per seed: {seeds_text} %; "
            f"on the same seeds {others}). Its worst seed, {worst}, loses "
            f"{trials[worst]['losses']['lost']} particles: {lost}. All seeds' losses are "
            "broken down below."
        )
    lines += [
        "",
        "## Where the lost particles went (sum over seeds, goal-directed trees)",
        "",
        "| scenario | action | strategy | lost | beyond r_s of every node | near an obstacle "
        "| pushed off | off by a wrong edge (skim) | other (left on the surface) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for scenario in SCENARIOS:
        for action in ACTIONS:
            for strategy in STRATEGIES:
                r = by[(scenario, action, strategy, "goal_directed")]
                total: dict[str, int] = {}
                for t in r["trials"]:
                    for k, v in t["losses"].items():
                        total[k] = total.get(k, 0) + v
                lines.append(
                    f"| {scenario} | {action} | {strategy} | {total['lost']} "
                    f"| {total['beyond r_s of every node']} | {total['near an obstacle']} "
                    f"| {total['pushed off']} | {total.get('off by a wrong edge', '–')} "
                    f"| {total['other']} |"
                )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/cartesian.md")
    args = parser.parse_args()
    before = loop_ms()
    started = time.perf_counter()
    rows = run(args.seeds)
    wall = time.perf_counter() - started
    text = render(rows, args.seeds, wall, speed_note(before, loop_ms()))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
