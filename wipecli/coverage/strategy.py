"""What a coverage strategy receives and returns (stage 4; paper Sec. 4, Fig. 6).

A strategy is a plain function ``CoverageInput -> CoverageNodes``. The
registry :data:`wipecli.coverage.COVERAGE` maps its name (``grid``, ``rrt``,
``kde``) to it. A new strategy is one module and its registry entry here, plus
its name in the task file's schema (``Strategy`` and ``STRATEGIES`` in
:mod:`wipecli.task.schema`) and, if it takes options, a section of ``planner``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.coverage.nodes import CoverageNodes
from wipecli.scene.surface import Surface
from wipecli.task.schema import PlannerSpec


@dataclass(frozen=True)
class CoverageInput:
    """Everything a coverage strategy may use.

    Attributes:
        surface: The surface to cover; nodes lie in its frame, within
            ``[0, size_x] x [0, size_y]`` [m].
        sphere: The tool's collision sphere on that surface (radius r_s = d_s / 2);
            every candidate node is checked with it.
        particles_xy: (N, 2) surface-frame positions [m] of the medium's ``on``
            particles; read-only (a copy of what was passed). Uninformed
            strategies (GRID, RRT) ignore it.
        options: The planner options (``grid``, ``rrt``, ``kde``).
        rng: The generator of the randomised strategies (RRT), seeded from the
            planner seed; the only source of randomness.
    """

    surface: Surface
    sphere: CollisionSphere
    particles_xy: np.ndarray
    options: PlannerSpec
    rng: np.random.Generator

    def __post_init__(self) -> None:
        xy = np.array(self.particles_xy, dtype=float).reshape(-1, 2)
        xy.setflags(write=False)
        object.__setattr__(self, "particles_xy", xy)

    @property
    def size(self) -> np.ndarray:
        """The surface extent (size_x, size_y) [m] as an array."""
        return np.asarray(self.surface.size, dtype=float)


CoverageStrategy = Callable[[CoverageInput], CoverageNodes]
"""A coverage strategy: places candidate nodes, checks each with the collision sphere."""
