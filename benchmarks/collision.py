"""Collision-check speed of TIAGo in the chopping-board scene: coal vs python-fcl.

Prints the median wall-clock time per ``in_collision`` and per ``check`` call for both
backends (several runs over the same configurations), the self-collision filter's
computation and cache-load times, and which backend wipecli uses and why.

    python benchmarks/collision.py [--samples 10000] [--runs 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from wipecli.collision import ToolShape, build_collision_model, self_collision_filter
from wipecli.collision.self_filter import sample_configurations
from wipecli.robot import load_robot_model
from wipecli.scene.build import build_scene
from wipecli.task import load_task

ROOT = Path(__file__).resolve().parents[1]


def configurations(robot, n: int, seed: int) -> np.ndarray:
    """Configurations a planner would check: near home (mostly free) and random arms."""
    rng = np.random.default_rng(seed)
    near = robot.home_q + rng.normal(0.0, 0.15, size=(n // 2, robot.nq))
    near[:, :3] = robot.home_q[:3] + rng.normal(0.0, 0.05, size=(n // 2, 3))
    random = sample_configurations(robot, n - n // 2, seed + 1)
    return np.vstack([near, random, robot.home_q, robot.stowed_q])


def per_call_us(function, qs: np.ndarray, runs: int) -> tuple[float, list[float]]:
    """Median time per call [µs] over all runs, and each run's median."""
    medians = []
    for _ in range(runs):
        times = []
        for q in qs:
            start = time.perf_counter()
            function(q)
            times.append(time.perf_counter() - start)
        medians.append(1e6 * statistics.median(times))
    return statistics.median(medians), medians


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000, help="filter samples")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--configurations", type=int, default=2000)
    args = parser.parse_args()

    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"{platform.system()} {platform.release()}, Python {platform.python_version()}"
    )
    task = load_task(ROOT / "tasks" / "chopping_board.yaml")
    robot = load_robot_model(task.robot)
    scene = build_scene(task)
    tool = ToolShape.from_task(task, "sponge")

    with tempfile.TemporaryDirectory() as cache:
        computed = self_collision_filter(robot, samples=args.samples, cache_dir=Path(cache))
        loads = [
            self_collision_filter(robot, samples=args.samples, cache_dir=Path(cache)).setup_time_s
            for _ in range(5)
        ]
    reasons = Counter(computed.disabled.values())
    n_links = len(computed.links)
    print(
        f"self-collision filter ({args.samples} samples): computed in "
        f"{computed.setup_time_s:.2f} s, loaded from cache in "
        f"{1e3 * statistics.median(loads):.2f} ms (median of 5)"
    )
    print(
        f"  {n_links} links, {n_links * (n_links - 1) // 2} pairs: "
        f"{len(computed.checked_pairs())} checked, disabled {dict(reasons)}"
    )

    start = time.perf_counter()
    models = {
        name: build_collision_model(robot, scene, tool, self_filter=computed, backend=name)
        for name in ("coal", "fcl")
    }
    print(
        f"model build (both backends): {time.perf_counter() - start:.2f} s; "
        f"geometry pairs {models['coal'].pair_counts}"
    )

    qs = configurations(robot, args.configurations, seed=0)
    verdicts = {name: [m.in_collision(q) for q in qs] for name, m in models.items()}
    agree = sum(a == b for a, b in zip(verdicts["coal"], verdicts["fcl"], strict=True))
    print(
        f"{len(qs)} configurations, {sum(verdicts['coal'])} in collision; backends agree on {agree}"
    )
    free = qs[~np.array(verdicts["coal"])]
    results = {}
    for name, model in models.items():
        for label, batch in (("all", qs), ("collision-free", free)):
            median, runs = per_call_us(model.in_collision, batch, args.runs)
            results[name, label] = median
            print(
                f"  {name:4s} in_collision  {label:15s} median {median:7.1f} µs "
                f"(runs: {', '.join(f'{r:.1f}' for r in runs)})"
            )
        median, _ = per_call_us(model.check, qs, args.runs)
        print(f"  {name:4s} check         all             median {median:7.1f} µs")
    median, _ = per_call_us(models["coal"].clearance, qs[:200], args.runs)
    print(f"  coal clearance    all             median {median:7.1f} µs")
    faster = min(("coal", "fcl"), key=lambda n: results[n, "collision-free"])
    ratio = results["fcl", "collision-free"] / results["coal", "collision-free"]
    print(
        f"used: coal — {faster} is faster on collision-free configurations "
        f"(fcl/coal = {ratio:.1f}x): pinocchio's broad phase runs FK, placement, pair "
        f"filter and GJK in C++, python-fcl needs Python calls per object and per pair."
    )


if __name__ == "__main__":
    main()
