"""Benchmark of the damped-least-squares IK (Sec. 5.1, Eq. 7): success rate and timing.

Cold: targets are the TCP poses of random configurations of the movable joints (base
fixed), solved from the home posture with random restarts. Warm: the start is a random
configuration and the target the TCP pose of a nearby one, 1 cm away at the TCP, as in
path following. Prints one line per robot and case.

    python benchmarks/ik.py [--poses 1000] [--restarts 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from wipecli.motion import movable_joints, sample_configuration, solve_ik, solve_ik_local
from wipecli.robot import RobotModel, load_robot_file, load_robot_model

log = logging.getLogger("benchmarks.ik")


def nearby_target(
    robot: RobotModel, rng: np.random.Generator, q: np.ndarray, mask: np.ndarray, step_m: float
) -> np.ndarray:
    """TCP pose of a configuration near ``q`` (within limits) whose TCP is ``step_m`` away."""
    direction = np.where(mask, rng.normal(size=robot.nq), 0.0)
    origin = robot.tcp_pose(q)[:3, 3]
    scale = 0.01
    for _ in range(30):  # secant-free rescaling: TCP distance is ~linear in a small joint step
        q_near = np.clip(q + scale * direction, robot.lower, robot.upper)
        moved = float(np.linalg.norm(robot.tcp_pose(q_near)[:3, 3] - origin))
        if abs(moved - step_m) < 0.05 * step_m or moved == 0.0:
            break
        scale *= step_m / moved
    return robot.tcp_pose(q_near)


def run(name: str, poses: int, restarts: int, seed: int) -> None:
    robot = load_robot_model(load_robot_file(name))
    rng = np.random.default_rng(seed)
    mask = movable_joints(robot)
    home = robot.home()
    cases = []
    for _ in range(poses):
        q = sample_configuration(robot, rng, mask, home)
        cases.append((q, robot.tcp_pose(q), nearby_target(robot, rng, q, mask, 0.01)))

    solve_ik_local(robot, cases[0][1], home, mask)  # imports out of the clock
    cold_t, cold_ok, cold_first, cold_it = [], 0, 0, []
    for _, target, _ in cases:
        start = time.perf_counter()
        result = solve_ik(robot, target, home, mask, restarts=restarts, rng=rng)
        cold_t.append(time.perf_counter() - start)
        cold_ok += result.success and robot.within_limits(result.q)
        cold_first += solve_ik_local(robot, target, home, mask).success
        cold_it.append(result.iterations)
    warm_t, warm_ok, warm_it = [], 0, []
    for q, _, target in cases:
        start = time.perf_counter()
        result = solve_ik_local(robot, target, q, mask)
        warm_t.append(time.perf_counter() - start)
        warm_ok += result.success and robot.within_limits(result.q)
        warm_it.append(result.iterations)
    log.info(
        "%-6s cold: success %.1f %% (%.1f %% without restarts), median %.2f ms, mean %.2f ms, "
        "p90 %.2f ms, mean %.1f iterations",
        name, 100 * cold_ok / poses, 100 * cold_first / poses, 1e3 * np.median(cold_t),
        1e3 * np.mean(cold_t), 1e3 * np.percentile(cold_t, 90), np.mean(cold_it),
    )  # fmt: skip
    log.info(
        "%-6s warm 1 cm: success %.1f %%, median %.3f ms, p90 %.3f ms, "
        "median %d / max %d iterations",
        name, 100 * warm_ok / poses, 1e3 * np.median(warm_t), 1e3 * np.percentile(warm_t, 90),
        np.median(warm_it), np.max(warm_it),
    )  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000)
    parser.add_argument("--restarts", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robots", default="tiago,panda")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for name in args.robots.split(","):
        run(name, args.poses, args.restarts, args.seed)


if __name__ == "__main__":
    main()
