"""The output of coverage: the nodes a strategy placed on a surface."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CoverageNodes:
    """Nodes of one coverage strategy on one surface (paper Sec. 4, Fig. 6).

    Attributes:
        strategy: The registry name of the strategy (``grid``, ``rrt``, ``kde``).
        valid: (K, 2) surface-frame positions [m] of the nodes whose collision
            sphere is free, in the order the strategy made them; read-only.
        rejected: (R, 2) positions of the nodes whose sphere touched an obstacle.
        rejected_by: Per rejected node, the obstacle that rejected it.
    """

    strategy: str
    valid: np.ndarray
    rejected: np.ndarray
    rejected_by: tuple[str, ...]

    def __post_init__(self) -> None:
        for array in (self.valid, self.rejected):
            array.setflags(write=False)

    @property
    def generated(self) -> int:
        """How many nodes the strategy produced before the collision check."""
        return len(self.valid) + len(self.rejected)


def split_by_sphere(strategy: str, xy: np.ndarray, blocking: list[str | None]) -> CoverageNodes:
    """Sort candidate nodes into valid and rejected by the sphere's verdict."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    keep = np.array([b is None for b in blocking], dtype=bool)
    return CoverageNodes(
        strategy=strategy,
        valid=xy[keep].copy(),
        rejected=xy[~keep].copy(),
        rejected_by=tuple(b for b in blocking if b is not None),
    )
