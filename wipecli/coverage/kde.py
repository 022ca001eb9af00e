"""KDE coverage: nodes at the peaks of the particles' kernel density (paper Sec. 4, Eq. 3).

The density of the N particles P_i,

    K(x) = (1/N) sum_i exp(-||P_i - x||^2 / h^2)            (Eq. 3)

with bandwidth h = ``options.kde.bandwidth``, is evaluated on a cell-centred
candidate grid over the surface at spacing min(h / 3, r_s / 4, c_r) (c_r
below). The Gaussian kernel is separable, so K on the grid is one matrix
product of the per-axis kernels — exact, and cheap even for the 1.6 x 0.9 m
table.

A particle counts as covered by a node when it lies within c_r = min(a, b) / 2
of it, the footprint's inscribed circle: inside the footprint whatever the
yaw the tool sweeps the node with. (Covering by r_s, the circle through the
footprint's corners, left the particles between b/2 and r_s of a node to the
edges' sweeps; near obstacles and edges many of them were missed — measured
at the Cartesian level when this was introduced, seeds 0..4: chopping board
skim 94.8 → 96.2 %, table collect 61.5 → 75.9 %, table skim 67.8 → 86.7 %,
windshield skim 94.5 → 98.0 %, absorb −0.1 to +1.9 pp, for paths 6–28 %
longer.)

Peaks are selected greedily, highest K first:

- A candidate with no not-yet-covered particle within c_r is skipped (it
  would add a node that covers nothing new), and so is every candidate closer
  to it than its nearest uncovered particle's distance minus c_r.
- A free candidate (collision sphere valid) is accepted; the particles within
  c_r of it count as covered and the candidates within r_s - c/2 of it are
  suppressed (the paper's "peaks closer than r_s are merged"; c is the
  candidate cell's diagonal, so the cell holding a particle beyond r_s of
  every node is never suppressed).
- A blocked candidate is recorded as rejected with its obstacle, unless a
  rejected peak lies within r_s - c/2 of it (merged with that one, as free
  peaks are). Since a rejected peak next to an obstacle would leave its
  particles uncovered, the free point nearest it within c_r is accepted
  instead if it covers a new particle: searched along :data:`RAYS` directions
  from the peak, each bisected to within :data:`REFINE_M` of where the sphere
  starts to touch, so the node sits as close to the obstacle as the sphere
  allows, on the side nearest the peak. Measured at the Cartesian level (KDE,
  mean performance of the nine cells, 3 scenarios × 3 actions) against the
  best free candidate within c_r (highest K, moved towards the peak until its
  sphere would touch): seeds 0..4 95.19 → 95.72 % (chopping board absorb 96.8
  → 98.5 %, collect 96.4 → 96.65 %, skim 96.6 → 97.15 %, table collect 88.1 →
  89.0 %, skim 86.8 → 87.9 %, no cell lower); on seeds
  5..9, which the choice was not made on, 94.46 → 95.31 %, with 22 and 48
  rays 96.01 and 96.48 % (the table's collect moves most with the node
  positions: 73.2 → 78.0, 84.2, 88.5 %).

Default M (``options.kde.peaks`` is None): as many peaks as cover the medium —
selection stops when every particle is covered, or when no candidate remains
that could cover one of the rest. Each particle has a candidate within c/2 <
c_r of it, its own cell's centre (while the grid is not capped at
``MAX_CELLS_PER_AXIS``); a covering candidate is removed only by being
merged, so an uncovered particle whose cell was merged into a node lies within
r_s of that node, and particles whose candidates are blocked and that no free
point within c_r of a blocked peak covers (e.g. in the lee of an obstacle) stay
uncovered. Without obstacles, then, every
particle lies within r_s of a node. With ``peaks`` = M it also stops at M
accepted nodes. Every step removes at least one candidate, so it terminates.
Only the candidates actually selected (and the points searched around the
blocked ones) go through the collision check.
"""

from __future__ import annotations

import math

import numpy as np

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.coverage.grid import cells
from wipecli.coverage.nodes import CoverageNodes
from wipecli.coverage.strategy import CoverageInput

NAME = "kde"

_EPS_M = 1e-9
"""Slack [m] for distance comparisons on the boundary."""

RAYS = 32
"""Directions searched from a blocked peak for the free point nearest it: at c_r their
ends lie c_r·2π/32 apart (7 mm for the sponge), closer than the candidate grid's cells."""

REFINE_M = 5e-4
"""How close [m] a node replacing a blocked peak is moved to where its sphere would touch."""

MAX_CELLS_PER_AXIS = 1000
"""Cap on the candidate grid's resolution (for a tiny bandwidth on a large surface)."""


def candidate_axes(size: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Cell-centred candidate coordinates along x and y [m] at about ``spacing``."""
    axes = []
    for s in size:
        n = min(cells(float(s), spacing), MAX_CELLS_PER_AXIS)
        axes.append((np.arange(n) + 0.5) * (float(s) / n))
    return axes[0], axes[1]


def density(particles: np.ndarray, xs: np.ndarray, ys: np.ndarray, bandwidth: float) -> np.ndarray:
    """K (Eq. 3) on the grid ``xs`` x ``ys``.

    Args:
        particles: (N, 2) surface-frame positions [m].
        xs: Grid x coordinates [m].
        ys: Grid y coordinates [m].
        bandwidth: Kernel bandwidth h [m].

    Returns:
        (len(ys), len(xs)) densities, K[j, i] = K((xs[i], ys[j])); zeros for N = 0.
    """
    if len(particles) == 0:
        return np.zeros((len(ys), len(xs)))
    kx = np.exp(-(((particles[:, 0, None] - xs[None, :]) / bandwidth) ** 2))
    ky = np.exp(-(((particles[:, 1, None] - ys[None, :]) / bandwidth) ** 2))
    return (ky.T @ kx) / len(particles)


def kde_nodes(inp: CoverageInput) -> CoverageNodes:
    """KDE nodes at the greedily selected peaks of Eq. 3 (see the module docstring).

    Args:
        inp: The coverage input; ``particles_xy`` are the ``on`` particles.

    Returns:
        The accepted peaks (valid, in selection order) and the rejected ones.
    """
    return _PeakSelection(inp).run()


class _PeakSelection:
    """State of the greedy peak selection over the candidate grid."""

    def __init__(self, inp: CoverageInput) -> None:
        self.sphere: CollisionSphere = inp.sphere
        self.radius = inp.sphere.radius
        self.cover = min(inp.sphere.area_of_effect) / 2.0
        self.limit = inp.options.kde.peaks or math.inf
        h = inp.options.kde.bandwidth
        # a cell's half diagonal (≤ spacing / √2) stays below c_r: every particle has a
        # candidate within c_r, its own cell's centre
        xs, ys = candidate_axes(inp.size, min(h / 3.0, self.radius / 4.0, self.cover))
        cell_diagonal = math.hypot(inp.size[0] / len(xs), inp.size[1] / len(ys))
        self.merge = max(0.0, self.radius - cell_diagonal / 2.0)
        self.particles = inp.particles_xy
        self.surface = inp.surface
        self.xs, self.ys = xs, ys
        gx, gy = np.meshgrid(xs, ys, indexing="xy")
        self.candidates = np.column_stack([gx.ravel(), gy.ravel()])
        self.k = density(self.particles, xs, ys, h).ravel()
        # candidates farther than c_r from every particle can cover nothing: their K is below
        # this bound; the cell of each particle stays a candidate even if K underflows
        floor = 0.5 * math.exp(-((self.cover / h) ** 2)) / max(1, len(self.particles))
        self.score = np.where(self.k > floor, self.k, -np.inf)
        if len(self.particles):
            cell = inp.size / (len(xs), len(ys))
            ix = np.clip((self.particles[:, 0] // cell[0]).astype(int), 0, len(xs) - 1)
            iy = np.clip((self.particles[:, 1] // cell[1]).astype(int), 0, len(ys) - 1)
            own = iy * len(xs) + ix
            self.score[own] = np.maximum(self.k[own], np.finfo(float).tiny)
        self.uncovered = np.ones(len(self.particles), dtype=bool)
        self.valid: list[np.ndarray] = []
        self.rejected: list[np.ndarray] = []
        self.rejected_by: list[str] = []

    def run(self) -> CoverageNodes:
        while len(self.valid) < self.limit and self.uncovered.any():
            best = int(np.argmax(self.score))
            if self.score[best] == -np.inf:
                break
            point = self.candidates[best]
            gap = self._nearest_uncovered(point)
            if gap > self.cover:
                # by the triangle inequality no candidate this close to it covers one either
                self._suppress(point, gap - self.cover - _EPS_M)
                self.score[best] = -np.inf
                continue
            blocker = self.sphere.blocking(point)[0]
            if blocker is None:
                self._accept(point)
                continue
            self.score[best] = -np.inf
            if not self._merged_with_rejected(point):
                self.rejected.append(point.copy())
                self.rejected_by.append(blocker)
            self._replace(point)
        return CoverageNodes(
            strategy=NAME,
            valid=np.asarray(self.valid, dtype=float).reshape(-1, 2),
            rejected=np.asarray(self.rejected, dtype=float).reshape(-1, 2),
            rejected_by=tuple(self.rejected_by),
        )

    def _nearest_uncovered(self, point: np.ndarray) -> float:
        rest = self.particles[self.uncovered] - point
        return float(np.sqrt(np.einsum("ij,ij->i", rest, rest).min()))

    def _within(self, point: np.ndarray, radius: float) -> np.ndarray:
        """Flat indices of the candidates within ``radius`` of ``point`` (a grid window)."""
        x0, x1 = np.searchsorted(self.xs, [point[0] - radius, point[0] + radius], side="left")
        y0, y1 = np.searchsorted(self.ys, [point[1] - radius, point[1] + radius], side="left")
        x1 = min(x1 + 1, len(self.xs))
        y1 = min(y1 + 1, len(self.ys))
        index = (np.arange(y0, y1)[:, None] * len(self.xs) + np.arange(x0, x1)[None, :]).ravel()
        offsets = self.candidates[index] - point
        return index[np.einsum("ij,ij->i", offsets, offsets) <= radius * radius]

    def _suppress(self, point: np.ndarray, radius: float) -> None:
        if radius > 0.0:
            self.score[self._within(point, radius)] = -np.inf

    def _accept(self, point: np.ndarray) -> None:
        self.valid.append(point.copy())
        self._suppress(point, self.merge)
        offsets = self.particles - point
        self.uncovered &= np.einsum("ij,ij->i", offsets, offsets) > self.cover**2

    def _merged_with_rejected(self, point: np.ndarray) -> bool:
        """Whether a rejected peak lies closer to ``point`` than peaks are merged."""
        if not self.rejected:
            return False
        offsets = np.asarray(self.rejected) - point
        return bool(np.einsum("ij,ij->i", offsets, offsets).min() < self.merge**2)

    def _replace(self, peak: np.ndarray) -> None:
        """Accept the free point nearest a blocked peak, within c_r and on the surface, if
        it covers a new particle: searched along :data:`RAYS` directions, each bisected
        from its free end towards the peak (to :data:`REFINE_M`)."""
        angles = 2.0 * math.pi * np.arange(RAYS) / RAYS
        rays = np.column_stack([np.cos(angles), np.sin(angles)])
        # each ray ends c_r out, or where it leaves the surface
        ends = peak + np.minimum(self.cover, self.surface.room(peak, rays))[:, None] * rays
        free = np.array([name is None for name in self.sphere.blocking(ends)], dtype=bool)
        if not free.any():
            return
        outer = ends[free]
        inner = np.repeat(peak[None, :], len(outer), axis=0)
        for _ in range(math.ceil(math.log2(self.cover / REFINE_M))):
            middle = (outer + inner) / 2.0
            ok = np.array([name is None for name in self.sphere.blocking(middle)], dtype=bool)
            outer[ok] = middle[ok]
            inner[~ok] = middle[~ok]
        nearest = outer[int(np.argmin(np.linalg.norm(outer - peak, axis=1)))]
        rest = self.particles[self.uncovered] - nearest
        if np.einsum("ij,ij->i", rest, rest).min() <= self.cover**2:
            self._accept(nearest)
