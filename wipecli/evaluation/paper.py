"""Table 1 of the paper (Leidner et al.), the figures wipecli measures itself against.

Rollin' Justin, OpenRAVE collision checks, averaged over five particle
distributions (DESIGN §5). Performance as a fraction, times in s, distance in m.
"""

from __future__ import annotations

from typing import NamedTuple


class PaperCell(NamedTuple):
    """One cell of Table 1."""

    cartesian_distance_m: float
    computation_time_s: float
    execution_time_s: float
    performance: float


def _cell(dist: float, comp: float, exe: float, perf_pct: float) -> PaperCell:
    return PaperCell(dist, comp, exe, perf_pct / 100.0)


TABLE_1: dict[tuple[str, str, str], PaperCell] = {
    ("chopping_board", "absorb", "grid"): _cell(1.52, 45.96, 18.01, 84.25),
    ("chopping_board", "absorb", "rrt"): _cell(1.41, 57.12, 25.92, 85.00),
    ("chopping_board", "absorb", "kde"): _cell(1.90, 62.00, 27.71, 95.75),
    ("chopping_board", "collect", "grid"): _cell(1.54, 69.89, 16.17, 86.50),
    ("chopping_board", "collect", "rrt"): _cell(1.45, 68.48, 32.42, 86.75),
    ("chopping_board", "collect", "kde"): _cell(1.90, 72.24, 43.28, 90.50),
    ("chopping_board", "skim", "grid"): _cell(1.81, 107.17, 32.11, 88.00),
    ("chopping_board", "skim", "rrt"): _cell(1.62, 44.25, 26.51, 80.25),
    ("chopping_board", "skim", "kde"): _cell(2.01, 90.57, 45.81, 97.00),
    ("table", "absorb", "grid"): _cell(4.34, 144.47, 41.30, 77.00),
    ("table", "absorb", "rrt"): _cell(4.10, 312.45, 66.96, 79.50),
    ("table", "absorb", "kde"): _cell(3.24, 169.92, 52.485, 70.50),
    ("table", "collect", "grid"): _cell(3.68, 110.92, 65.71, 70.25),
    ("table", "collect", "rrt"): _cell(3.60, 161.60, 83.36, 69.25),
    ("table", "collect", "kde"): _cell(2.92, 270.56, 62.14, 41.75),
    ("table", "skim", "grid"): _cell(5.48, 211.14, 113.37, 71.75),
    ("table", "skim", "rrt"): _cell(4.95, 260.34, 122.76, 66.50),
    ("table", "skim", "kde"): _cell(3.75, 255.58, 102.48, 53.00),
    ("windshield", "absorb", "grid"): _cell(4.44, 314.04, 77.59, 90.13),
    ("windshield", "absorb", "rrt"): _cell(4.84, 423.21, 111.90, 90.50),
    ("windshield", "absorb", "kde"): _cell(4.69, 417.66, 66.11, 91.00),
    ("windshield", "collect", "grid"): _cell(4.97, 885.45, 112.47, 48.50),
    ("windshield", "collect", "rrt"): _cell(4.76, 262.55, 116.26, 39.25),
    ("windshield", "collect", "kde"): _cell(4.22, 428.05, 97.56, 62.75),
    ("windshield", "skim", "grid"): _cell(5.58, 325.97, 108.18, 94.50),
    ("windshield", "skim", "rrt"): _cell(5.65, 212.34, 103.29, 88.50),
    ("windshield", "skim", "kde"): _cell(5.89, 199.03, 96.03, 88.50),
}
"""(scenario, action, strategy) → the paper's cell."""

SCENARIOS: tuple[str, ...] = ("chopping_board", "table", "windshield")
ACTIONS: tuple[str, ...] = ("absorb", "collect", "skim")
GOAL_PREDICATE = {"absorb": "absorbed", "collect": "collected", "skim": "skimmed"}
"""The goal predicate each wiping action achieves (tasks/domain.pddl)."""
