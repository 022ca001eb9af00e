"""Benchmark of whole-body planning (issue 4) on the chopping board, TIAGo and Panda.

    python benchmarks/wholebody.py [--seeds 5] [--robots tiago,panda]

3 actions × 3 strategies × seeds 0..4 per robot: performance (and the Cartesian
level of the same cell), Cartesian distance, computation time (stages 2–8),
validation time, execution time and the validation verdict, beside the paper's
Table 1; plus the peak memory of one `wipe plan` (a separate process). Then where
the execution time goes: seconds per segment kind, the branch changes beside two
lower bounds, and the joint that bounds each contact segment with how far the arm's
redundancy can move it. Writes benchmarks/results/wholebody.md.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from machine import describe, loop_ms, speed_note  # noqa: E402  (benchmarks/machine.py)

from wipecli import load_task, plan  # noqa: E402
from wipecli.evaluation import ACTIONS, GOAL_PREDICATE, TABLE_1  # noqa: E402
from wipecli.motion.yaw_sequence import joint_rest_to_rest_s  # noqa: E402
from wipecli.robot import load_robot_file, load_robot_model  # noqa: E402
from wipecli.task.schema import STRATEGIES  # noqa: E402
from wipecli.trajectory.time_shares import time_shares as segment_time_shares  # noqa: E402

TASKS = {"tiago": "chopping_board.yaml", "panda": "chopping_board_panda.yaml"}


def run(robot: str, seeds: int) -> list[dict]:
    base = load_task(ROOT / "tasks" / TASKS[robot])
    robot_model = load_robot_model(load_robot_file(base.spec.robot.model))
    medium = base.spec.media[0]
    rows = []
    for action in ACTIONS:
        goal = f"({GOAL_PREDICATE[action]} {medium.name} {medium.surface})"
        for strategy in STRATEGIES:
            trials = []
            for seed in range(seeds):
                task = base.with_goal(goal).with_strategy(strategy).with_seed(seed)
                cartesian = plan(task, cartesian=True)
                body = plan(task)
                trials.append(
                    {
                        "performance": body.performance,
                        "cartesian_level": cartesian.performance,
                        "distance": body.cartesian_distance_m,
                        "computation": body.timings_s["computation"],
                        "validation": body.timings_s["validation"],
                        "execution": body.execution_time_s,
                        "valid": body.validation.ok,
                        "abandoned": sum(len(m.abandoned) for m in body.motions),
                        "yaw_switches": body.motion_stats["yaw_switches"],
                        "global_edges": body.motion_stats["global_edges"],
                        **time_shares(
                            body.trajectory, robot_model.velocity, robot_model.acceleration
                        ),
                        "runs": contact_run_joints(body.trajectory, robot_model),
                    }
                )
            rows.append({"robot": robot, "action": action, "strategy": strategy, "trials": trials})
            print(
                f"{robot} {action:8s} {strategy:5s} perf "
                f"{np.mean([t['performance'] for t in trials]):.3f} exec "
                f"{np.mean([t['execution'] for t in trials]):.1f} s valid "
                f"{sum(t['valid'] for t in trials)}/{len(trials)}",
                file=sys.stderr,
            )
    return rows


KINDS = ("base", "transit", "approach", "contact", "retract")


def shortest_move_s(
    distance: np.ndarray, v0: np.ndarray, v1: np.ndarray, v_max: np.ndarray, a_max: np.ndarray
) -> float:
    """A lower bound [s] on moving every joint its ``distance``, leaving at a speed of at
    most ``v0`` and arriving at most ``v1``, under its velocity and acceleration limits.

    Per joint, the boundary speeds are taken in the most helpful direction (along the
    move): accelerate to a peak speed (capped at ``v_max``), then decelerate. Where the
    distance is too short to go from one boundary speed to the other, the fastest move
    leaves at √(lo² + 2ad) and only decelerates to lo = min(v0, v1) (or the mirror
    image), which takes (√(lo² + 2ad) − lo) / a.
    """
    d, a = np.abs(distance), a_max
    v0, v1 = np.minimum(np.abs(v0), v_max), np.minimum(np.abs(v1), v_max)
    peak = np.sqrt(a * d + 0.5 * (v0**2 + v1**2))
    direct = (2.0 * peak - v0 - v1) / a
    cruise = d - (2.0 * v_max**2 - v0**2 - v1**2) / (2.0 * a)
    capped = (2.0 * v_max - v0 - v1) / a + cruise / v_max
    t = np.where(peak <= v_max, direct, capped)
    low = np.minimum(v0, v1)
    short = (np.sqrt(low**2 + 2.0 * a * d) - low) / a
    t = np.where(a * d >= 0.5 * np.abs(v0**2 - v1**2), t, short)
    return float(t.max(initial=0.0))


def _speed_at(q: np.ndarray, t: np.ndarray, i: int) -> np.ndarray:
    """Per joint, the larger |velocity| of the two segments meeting at point ``i``."""
    speeds = [
        np.abs(q[j + 1] - q[j]) / (t[j + 1] - t[j]) for j in (i - 1, i) if 0 <= j < len(q) - 1
    ]
    return np.max(speeds, axis=0)


def time_shares(trajectory, v_max: np.ndarray, a_max: np.ndarray) -> dict[str, float]:  # noqa: ANN001
    """Seconds per segment kind, contact branches, the contact seconds spent turning, and
    the branch changes' seconds beside two bounds.

    A branch change runs from one contact run's last point to the point before the next
    one's first (the motion into a run's first point counts as contact, as it does for
    each segment); no path between those two configurations, leaving and arriving no
    faster than this trajectory does there, takes less than :func:`shortest_move_s`
    (``change_bound``). The second bound (``transit_bound``) keeps the retract and the
    approach, moves along the normal that the change must make, as the trajectory times
    them and bounds only the move between their tops so; a change without both keeps
    the first bound.
    """
    t, q = trajectory.times, trajectory.positions
    segments = trajectory.segments
    runs = [k for k, s in enumerate(segments) if s.kind == "contact"]

    def bound(i: int, j: int) -> float:  # from point i to point j
        return shortest_move_s(q[j] - q[i], _speed_at(q, t, i), _speed_at(q, t, j), v_max, a_max)

    change_bound = transit_bound = 0.0
    for ka, kb in zip(runs[:-1], runs[1:], strict=True):
        # a change ends where the motion into the next contact run's first point begins
        start, end = segments[ka].end, segments[kb].start - 1
        loose = bound(start, end)
        change_bound += loose
        between = segments[ka + 1 : kb]
        retracts = [s for s in between if s.kind == "retract"]
        approaches = [s for s in between if s.kind == "approach"]
        if retracts and approaches and all(s.kind != "base" for s in between):
            top, down = retracts[-1].end, approaches[0].start
            transit_bound += float(t[top] - t[start] + t[end] - t[down]) + bound(top, down)
        else:
            transit_bound += loose
    shares = segment_time_shares(trajectory)
    return {
        **{f"t_{k}": shares.by_kind_s[k] for k in KINDS},
        "turning": shares.turning_s,
        "branches": shares.contact_runs,
        "change": shares.between_runs_s,
        "change_bound": change_bound,
        "transit_bound": transit_bound,
    }


def contact_run_joints(trajectory, robot_model) -> list[tuple[str, float]]:  # noqa: ANN001
    """Per contact segment, the joint that bounds its time and how far the arm's
    self-motion can move that joint.

    The binding joint is the one whose travel over the segment takes longest at rest at
    both ends under its limits. The self-motion is the null space of the TCP Jacobian
    over the joints that move in contact (the base and the torso stand still), at the
    segment's middle point; with one redundant joint it is one direction, and the number
    is that direction's component on the binding joint over its largest component. A
    small number means that no redundancy resolution can shorten the segment much: to
    move the binding joint less, the others must move many times more.
    """
    import pinocchio as pin

    q = trajectory.positions
    v, a = robot_model.velocity, robot_model.acceleration
    found = []
    for segment in trajectory.segments:
        if segment.kind != "contact" or segment.end - segment.start < 2:
            continue
        path = q[segment.start : segment.end + 1]
        travel = np.abs(np.diff(path, axis=0)).sum(axis=0)
        moving = np.flatnonzero(travel > 1e-9)
        if len(moving) == 0:
            continue
        seconds = joint_rest_to_rest_s(v, a, travel)
        binding = int(moving[np.argmax(seconds[moving])])
        middle = path[len(path) // 2]
        jacobian = pin.computeFrameJacobian(
            robot_model.model, robot_model.data, middle, robot_model.tcp_frame_id,
            pin.LOCAL_WORLD_ALIGNED,
        )[:, moving]  # fmt: skip
        if len(moving) - np.linalg.matrix_rank(jacobian) != 1:
            continue  # not one redundant joint: no single self-motion to report
        direction = np.linalg.svd(jacobian)[2][-1]
        ratio = abs(direction[list(moving).index(binding)]) / np.abs(direction).max()
        found.append((robot_model.joint_names[binding], float(ratio)))
    return found


def binding_lines(rows: list[dict]) -> list[str]:
    """Per robot, which joints bound its contact segments, how often, and how little the
    arm's self-motion moves each (:func:`contact_run_joints`)."""
    lines = []
    for robot in dict.fromkeys(r["robot"] for r in rows):
        runs = [run for r in rows if r["robot"] == robot for t in r["trials"] for run in t["runs"]]
        ratios: dict[str, list[float]] = {}
        for name, ratio in runs:
            ratios.setdefault(name, []).append(ratio)
        if not ratios:
            continue
        ranked = sorted(ratios.items(), key=lambda item: (-len(item[1]), item[0]))
        parts = [
            f"{name} {len(values)} (self-motion {np.median(values):.2f}, at most {max(values):.2f})"
            for name, values in ranked
        ]
        lines.append(f"- {robot}, {len(runs)} contact segments: " + "; ".join(parts))
    return lines


def peak_memory_mb(task: Path) -> float:
    """Peak resident memory [MB] of one `wipe plan` run in a child process."""
    code = (
        "import resource, sys; from wipecli.cli import app\n"
        "try:\n    app(['plan', sys.argv[1], '-o', sys.argv[2], '--quiet'])\n"
        "except SystemExit:\n    pass\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(task), "/tmp/wipecli-benchmark-memory"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    return int(out.stdout.strip().splitlines()[-1]) / 1024.0


def mean(trials: list[dict], key: str) -> float:
    return float(np.mean([t[key] for t in trials]))


def paper_execution_s(row: dict) -> float:
    """The paper's execution time [s] for the row's action and strategy (Table 1)."""
    return TABLE_1[("chopping_board", row["action"], row["strategy"])].execution_time_s


def slower_cells(rows: list[dict]) -> list[str]:
    """Target lines on the cells slower than the paper: what the same plan would take with
    every branch change at its lower bound, and how the time in contact alone compares."""
    lines = []
    unreachable = above_transit = 0
    for r in rows:
        trials, paper = r["trials"], paper_execution_s(r)
        exec_s = mean(trials, "execution")
        if exec_s <= paper:
            continue
        at_bound = exec_s - mean(trials, "change") + mean(trials, "change_bound")
        at_transit = exec_s - mean(trials, "change") + mean(trials, "transit_bound")
        unreachable += at_bound > paper
        above_transit += at_transit > paper
        per_seed = ", ".join(f"{t['execution']:.1f}" for t in trials)
        lines.append(
            f"  - {r['robot']} {r['action']} {r['strategy']}: {exec_s:.1f} s (paper "
            f"{paper:.1f} s; per seed {per_seed}); with every branch change at its bound "
            f"{at_bound:.1f} s"
            + (": still above" if at_bound > paper else "")
            + f"; with every transit at its bound {at_transit:.1f} s"
            + (": still above" if at_transit > paper else "")
        )
    if lines:
        lines.insert(
            0,
            f"- the cells above the paper ({unreachable} of them stay above even with "
            f"every branch change at its lower bound, {above_transit} with every transit "
            "between the tops of its retract and approach at its bound, see below):",
        )
    in_contact = sum(mean(r["trials"], "t_contact") <= paper_execution_s(r) for r in rows)
    lines.append(
        f"- time in contact alone at or below the paper's execution time: {in_contact} of "
        f"{len(rows)} cells"
    )
    return lines


def render(
    rows: list[dict], seeds: int, wall_s: float, memory: dict[str, float], speed: str
) -> str:
    times = [t["computation"] for r in rows for t in r["trials"]]
    lines = [
        "# Whole-body planning on the chopping board vs the paper's Table 1",
        "",
        f"`python benchmarks/wholebody.py` — {describe()}; seeds 0..{seeds - 1}; "
        f"{len(times)} whole-body plans (plus the Cartesian level of each) in {wall_s:.0f} s "
        "wall.",
        "",
        speed,
        "",
        "Means over the seeds; the paper's values in brackets. *Cartesian* is the ideal-pose "
        "performance of the same task and seed (`--cartesian`); comp. is the median of stages "
        "2–8 per plan, valid. the median validation time.",
        "",
        "| robot | action | strategy | performance (paper) | Cartesian | Δ pp | Cart. dist. m "
        "(paper) | comp. s (paper) | valid. s | exec. s (paper) | valid | abandoned | "
        "yaw switches | global edges |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        trials = r["trials"]
        paper = TABLE_1[("chopping_board", r["action"], r["strategy"])]
        perf, cart = mean(trials, "performance"), mean(trials, "cartesian_level")
        lines.append(
            f"| {r['robot']} | {r['action']} | {r['strategy']} | {100 * perf:.1f} % "
            f"({100 * paper.performance:.2f}) | {100 * cart:.1f} % | {100 * (perf - cart):+.1f} "
            f"| {mean(trials, 'distance'):.2f} ({paper.cartesian_distance_m:.2f}) "
            f"| {statistics.median(t['computation'] for t in trials):.2f} "
            f"({paper.computation_time_s:.0f}) "
            f"| {statistics.median(t['validation'] for t in trials):.2f} "
            f"| {mean(trials, 'execution'):.1f} ({paper.execution_time_s:.1f}) "
            f"| {sum(t['valid'] for t in trials)}/{len(trials)} "
            f"| {sum(t['abandoned'] for t in trials)} | {sum(t['yaw_switches'] for t in trials)} "
            f"| {sum(t['global_edges'] for t in trials)} |"
        )
    all_valid = all(t["valid"] for r in rows for t in r["trials"])
    within = all(
        abs(mean(r["trials"], "performance") - mean(r["trials"], "cartesian_level")) <= 0.03
        for r in rows
    )
    slower = [r for r in rows if mean(r["trials"], "execution") > paper_execution_s(r)]
    lines += [
        "",
        "## Targets",
        "",
        f"- every plan validates: **{'yes' if all_valid else 'NO'}**",
        f"- performance within 3 pp of the Cartesian level in every cell: "
        f"**{'yes' if within else 'NO'}**",
        f"- median computation time per plan: **{statistics.median(times):.2f} s** "
        f"(target ≤ 2 s; max {max(times):.2f} s)",
        f"- execution time at or below the paper's in every cell: "
        f"**{'yes' if not slower else 'NO'}** ({len(slower)} of {len(rows)} cells above)",
    ]
    lines += [f"- peak memory of one `wipe plan` ({name}): **{mb:.0f} MB** (target < 1 GB)"
              for name, mb in memory.items()]  # fmt: skip
    lines += slower_cells(rows)
    lines += [
        "",
        "## Where the execution time goes",
        "",
        "Mean seconds per plan by segment kind; *branches* is the number of contact runs "
        "(each one touch-down, sweep and lift-off), *turning* the contact seconds spent "
        "turning the tool in place at a node. *Branch changes* is the time from each "
        "contact run's last point to the motion into the next one's first (retract, transit, "
        "approach and any base move), and in brackets two lower bounds. The first: no path "
        "between the same two configurations, leaving and arriving at most as fast as this "
        "one, moves every joint that far in less time under its limits. The second keeps "
        "the retract and the approach (the 5 cm moves along the normal every change makes) "
        "as timed and bounds only the transit between their tops so.",
        "",
        "| robot | action | strategy | exec. s (paper) | base | transit | approach | contact "
        "(turning) | retract | branches | branch changes (bound, transit bound) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        trials = r["trials"]
        paper = TABLE_1[("chopping_board", r["action"], r["strategy"])]
        lines.append(
            f"| {r['robot']} | {r['action']} | {r['strategy']} "
            f"| {mean(trials, 'execution'):.1f} ({paper.execution_time_s:.1f}) "
            + " ".join(
                f"| {mean(trials, 't_' + k):.1f}"
                + (f" ({mean(trials, 'turning'):.1f})" if k == "contact" else "")
                for k in KINDS
            )
            + f" | {mean(trials, 'branches'):.1f} "
            f"| {mean(trials, 'change'):.1f} ({mean(trials, 'change_bound'):.1f}, "
            f"{mean(trials, 'transit_bound'):.1f}) |"
        )
    lines += [
        "",
        "## What bounds the contact segments",
        "",
        "Per contact segment, the joint whose travel takes longest under its limits, and how "
        "far the arm's one redundant direction (the null space of the TCP Jacobian over the "
        "joints that move in contact, at the segment's middle) moves that joint, against "
        "the joint it moves most. Where that is small, resolving the redundancy otherwise "
        "cannot make the segment much faster: the binding joint's travel is set by the "
        "tool's path relative to the shoulder, that is by the base pose, the torso height "
        "and the SDG.",
        "",
        *binding_lines(rows),
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--robots", default="tiago,panda")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/wholebody.md")
    args = parser.parse_args()
    before = loop_ms()
    started = time.perf_counter()
    rows = []
    for robot in args.robots.split(","):
        rows += run(robot, args.seeds)
    wall = time.perf_counter() - started
    speed = speed_note(before, loop_ms())
    memory = {
        robot: peak_memory_mb(ROOT / "tasks" / TASKS[robot]) for robot in args.robots.split(",")
    }
    text = render(rows, args.seeds, wall, memory, speed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
