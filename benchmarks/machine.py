"""How fast the machine was while a benchmark ran, so that runs of different hours compare.

A shared VM's speed swings within a day: on the 2-core VM these benchmarks were
written on, the same 10⁷-step Python loop took 0.91 s at one hour and 1.45–1.86 s
two hours later. A computation time is only comparable with another measured at a
similar speed, so the planning benchmarks measure :func:`loop_ms` before and after
their plans and print both beside their figures.
"""

from __future__ import annotations

import os
import platform
import statistics
import time

LOOP_STEPS = 2_000_000
"""Steps of the reference loop; 33–64 ms on that VM on 2026-12-25."""


def loop_ms(repeats: int = 5) -> float:
    """Median wall-clock [ms] of a plain Python loop of :data:`LOOP_STEPS` steps."""
    runs = []
    for _ in range(repeats):
        started = time.perf_counter()
        for _ in range(LOOP_STEPS):
            pass
        runs.append(1e3 * (time.perf_counter() - started))
    return statistics.median(runs)


def describe() -> str:
    """The platform, core count and Python version, for a results file's header."""
    return f"{platform.platform()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def speed_note(before_ms: float, after_ms: float) -> str:
    """A sentence with the reference loop's time before and after the plans ran."""
    return (
        f"Machine speed: a {LOOP_STEPS:,}-step Python loop took {before_ms:.0f} ms before the "
        f"plans and {after_ms:.0f} ms after (median of 5; compare computation times only "
        "between runs of similar speed)."
    )
