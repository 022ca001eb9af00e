"""Benchmark stage 8 (timing): a 3 000-waypoint, 11-joint path, discrete vs toppra.

Prints the machine, the median wall-clock of several runs for each method, the
durations they produce and toppra's own (spline) duration. Run:
``python benchmarks/timing.py``. Target: ≤ 0.2 s per 3 000-waypoint path.
"""

from __future__ import annotations

import os
import platform
import statistics
import time

import numpy as np

from wipecli.timing import TimingMethod, check_limits, time_parameterize
from wipecli.timing.toppra_law import toppra_duration

# TIAGo: base_x, base_y, base_yaw, torso, arm_1..7 (DESIGN §2.3)
V_MAX = np.array([0.5, 0.5, 1.0, 0.07, 1, 1, 1, 1, 1, 1, 1])
A_MAX = np.array([1.0, 1.0, 2.0, 0.1, 2, 2, 2, 2, 2, 2, 2])


def smooth_path(points: int, seed: int) -> np.ndarray:
    """A smooth random 11-joint path, steps ≤ ~0.01 rad at 3 000 waypoints."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, points)[:, None]
    coef = rng.normal(size=(4, 11))
    return 0.8 * sum(coef[k] * np.sin((k + 1) * 1.3 * np.pi * s + k) for k in range(4))


def cornered_path(points: int, seed: int) -> np.ndarray:
    """Piecewise-linear 11-joint path through 30 random vertices (sharp corners)."""
    rng = np.random.default_rng(seed)
    vertices = np.cumsum(rng.normal(scale=0.3, size=(30, 11)), axis=0)
    s = np.linspace(0.0, len(vertices) - 1, points)
    return np.column_stack([np.interp(s, np.arange(len(vertices)), v) for v in vertices.T])


def median_time(fn, runs: int = 7) -> float:
    samples = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    print(f"machine: {platform.platform()}, {platform.processor() or '?'}, cpus={os.cpu_count()}")
    print(f"python {platform.python_version()}, numpy {np.__version__}")
    for name, make in (("smooth", smooth_path), ("cornered", cornered_path)):
        q = make(3000, 0)
        print(f"\n{name} path: 3000 waypoints x 11 joints")
        for method in TimingMethod:
            timed = time_parameterize(q, V_MAX, A_MAX, method)
            bad = len(check_limits(q, timed, V_MAX, A_MAX, tolerance=0.0))
            runs = 7 if method == TimingMethod.DISCRETE else 3
            t = median_time(lambda m=method, q=q: time_parameterize(q, V_MAX, A_MAX, m), runs)
            print(
                f"  {method.value:8s}: duration {timed.duration:8.3f} s, "
                f"violations (0 % tol.) {bad}, median time {t * 1e3:7.1f} ms"
            )
        alone = toppra_duration(q, V_MAX, A_MAX)
        print(f"  toppra alone (spline law, not post-processed): {alone:.3f} s")


if __name__ == "__main__":
    main()
