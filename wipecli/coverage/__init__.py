"""Coverage (stage 4): valid nodes on a surface by GRID, RRT or KDE (paper Sec. 4, Fig. 5-6).

Each strategy is one module and one entry of :data:`COVERAGE`; every node it
makes is checked with the tool's :class:`CollisionSphere`, and the rejected
ones are kept with the obstacle that rejected them.
"""

from __future__ import annotations

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.coverage.grid import grid_nodes
from wipecli.coverage.kde import kde_nodes
from wipecli.coverage.nodes import CoverageNodes, split_by_sphere
from wipecli.coverage.rrt import rrt_nodes
from wipecli.coverage.strategy import CoverageInput, CoverageStrategy
from wipecli.errors import InputError

COVERAGE: dict[str, CoverageStrategy] = {"grid": grid_nodes, "rrt": rrt_nodes, "kde": kde_nodes}
"""The coverage strategies by name (``--strategy``, ``--all-strategies``)."""


def cover(inp: CoverageInput, strategy_name: str) -> CoverageNodes:
    """Nodes of the strategy ``strategy_name`` for ``inp``.

    Raises:
        InputError: ``strategy_name`` is not in :data:`COVERAGE` (the error lists the valid names).
    """
    try:
        strategy = COVERAGE[strategy_name]
    except KeyError as e:
        raise InputError(
            f"unknown coverage strategy '{strategy_name}'",
            key_path=("planner", "strategy"),
            valid=tuple(COVERAGE),
        ) from e
    return strategy(inp)


__all__ = [
    "COVERAGE",
    "CollisionSphere",
    "CoverageInput",
    "CoverageNodes",
    "CoverageStrategy",
    "cover",
    "grid_nodes",
    "kde_nodes",
    "rrt_nodes",
    "split_by_sphere",
]
