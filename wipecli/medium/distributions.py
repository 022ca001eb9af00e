"""Initial particle distributions of a medium (Sec. 3, Eq. 1; DESIGN §2.2).

Every generator draws from the ``np.random.Generator`` it is given, which the
caller seeds with the medium's seed (``np.random.default_rng(seed)``), so the
same seed gives the same positions bit for bit. Positions are in the surface
frame [m]; "inside the surface" is the closed rectangle ``[0, size_x] x [0, size_y]``.

Rejected draws are redrawn in vectorised rounds (only the rejected ones); a
particle that is still rejected after :data:`MAX_ATTEMPTS` rounds raises
``ValueError`` (e.g. when obstacles cover the whole surface).
"""

from __future__ import annotations

import csv
import math
import operator
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

BlockedFn = Callable[[np.ndarray], np.ndarray]
"""``(M, 2)`` surface-frame points [m] -> ``(M,)`` bool, True under an obstacle footprint."""

MAX_ATTEMPTS = 10_000
"""Draws per particle (and per cluster centre) before giving up."""


class PlacementError(ValueError):
    """Particles that could not be placed on the surface off the obstacles' footprints."""


class ParticleFileError(ValueError):
    """An invalid particle file; ``path`` and 1-based ``line`` say where."""

    def __init__(self, message: str, *, path: Path, line: int | None = None) -> None:
        self.path = path
        self.line = line
        self.reason = message
        where = f"{path}, line {line}" if line is not None else str(path)
        super().__init__(f"{where}: {message}")


def _check_size(size: tuple[float, float]) -> np.ndarray:
    size_array = np.asarray(size, dtype=np.float64)
    if size_array.shape != (2,) or not np.all(np.isfinite(size_array)) or np.any(size_array <= 0):
        raise ValueError(f"surface size must be two positive lengths [m], got {size!r}")
    return size_array


def _check_count(count: int, name: str = "count") -> int:
    value = operator.index(count)
    if value < 0:
        raise ValueError(f"{name} must be >= 0, got {value}")
    return value


def _accepted(points: np.ndarray, size: np.ndarray, blocked: BlockedFn | None) -> np.ndarray:
    ok = np.all((points >= 0.0) & (points <= size), axis=1)
    if blocked is not None and ok.any():
        under = np.asarray(blocked(points), dtype=bool)
        if under.shape != (len(points),):
            raise ValueError(
                f"blocked() must return shape ({len(points)},) for {len(points)} points, "
                f"got {under.shape}"
            )
        ok &= ~under
    return ok


def _fill(
    count: int,
    draw: Callable[[np.ndarray], np.ndarray],
    size: np.ndarray,
    blocked: BlockedFn | None,
    what: str,
) -> np.ndarray:
    """Draw ``count`` points with ``draw(indices)``, redrawing the rejected ones."""
    out = np.empty((count, 2), dtype=np.float64)
    pending = np.arange(count)
    for _ in range(MAX_ATTEMPTS):
        if pending.size == 0:
            return out
        points = draw(pending)
        ok = _accepted(points, size, blocked)
        out[pending[ok]] = points[ok]
        pending = pending[~ok]
    if pending.size == 0:
        return out
    raise PlacementError(
        f"could not place {pending.size} of {count} {what} inside the surface and off the "
        f"obstacle footprints in {MAX_ATTEMPTS} attempts each; is the surface (nearly) "
        "all blocked?"
    )


def uniform(
    count: int, size: tuple[float, float], blocked: BlockedFn | None, rng: np.random.Generator
) -> np.ndarray:
    """Particles drawn uniformly over the surface, redrawn while under an obstacle.

    Args:
        count: Number of particles N.
        size: Surface extent ``(size_x, size_y)`` [m].
        blocked: Which surface-frame points lie under an obstacle footprint, or
            None for no obstacles.
        rng: Generator seeded with the medium's seed.

    Returns:
        (N, 2) positions in the surface frame [m].
    """
    count = _check_count(count)
    size_array = _check_size(size)
    return _fill(
        count,
        lambda idx: rng.random((len(idx), 2)) * size_array,
        size_array,
        blocked,
        "particles",
    )


def clusters(
    count: int,
    size: tuple[float, float],
    clusters: int,
    sigma: float,
    uniform_fraction: float,
    blocked: BlockedFn | None,
    rng: np.random.Generator,
) -> np.ndarray:
    """Gaussian clusters plus a uniform share, exactly as DESIGN §2.2 specifies.

    Cluster centres are drawn uniformly from the part of the surface at least
    2 sigma from its edges, redrawn while under an obstacle. Each particle then
    picks its source once: with probability ``uniform_fraction`` the whole
    surface (uniform), otherwise a uniformly chosen cluster (isotropic normal,
    standard deviation ``sigma`` around the centre). Its position is redrawn
    from that same source while it falls outside the surface or under an
    obstacle, so the cluster sizes stay as drawn.

    Draw order (for reproducibility): centres, then per-particle uniform/cluster
    choice (``rng.random(N)``), cluster index (``rng.integers(clusters, size=N)``),
    then rounds of positions for the still-pending particles.

    Args:
        count: Number of particles N.
        size: Surface extent ``(size_x, size_y)`` [m].
        clusters: Number of clusters (>= 1).
        sigma: Cluster standard deviation [m] (>= 0).
        uniform_fraction: Probability in [0, 1] that a particle is uniform instead.
        blocked: Which surface-frame points lie under an obstacle footprint, or None.
        rng: Generator seeded with the medium's seed.

    Returns:
        (N, 2) positions in the surface frame [m].
    """
    count = _check_count(count)
    if not 0.0 <= uniform_fraction <= 1.0:
        raise ValueError(f"uniform_fraction must lie in [0, 1], got {uniform_fraction!r}")
    centres = cluster_centres(size, clusters, sigma, blocked, rng)
    size_array = _check_size(size)
    n_clusters = len(centres)
    from_surface = rng.random(count) < uniform_fraction
    which = rng.integers(n_clusters, size=count)

    def draw(idx: np.ndarray) -> np.ndarray:
        flat = rng.random((len(idx), 2)) * size_array
        around = centres[which[idx]] + sigma * rng.standard_normal((len(idx), 2))
        return np.where(from_surface[idx, None], flat, around)

    return _fill(count, draw, size_array, blocked, "particles")


def cluster_centres(
    size: tuple[float, float],
    clusters: int,
    sigma: float,
    blocked: BlockedFn | None,
    rng: np.random.Generator,
) -> np.ndarray:
    """The cluster centres :func:`clusters` would draw from a generator in this state.

    ``clusters(...)`` draws its centres first, so calling this on a generator
    seeded like the one given to ``clusters`` returns exactly its centres (for
    plots and tests).

    Args:
        size: Surface extent ``(size_x, size_y)`` [m].
        clusters: Number of clusters (>= 1).
        sigma: Cluster standard deviation [m]; centres keep 2 sigma from the edges.
        blocked: Which surface-frame points lie under an obstacle footprint, or None.
        rng: Generator seeded with the medium's seed.

    Returns:
        (clusters, 2) centres in the surface frame [m].
    """
    size_array = _check_size(size)
    n_clusters = _check_count(clusters, "clusters")
    if n_clusters < 1:
        raise ValueError("clusters must be >= 1")
    if not (math.isfinite(sigma) and sigma >= 0.0):
        raise ValueError(f"sigma must be a length >= 0 [m], got {sigma!r}")
    margin = 2.0 * sigma
    span = size_array - 2.0 * margin
    if np.any(span < 0.0):
        raise ValueError(
            f"a surface of {size_array[0]:g} x {size_array[1]:g} m has no room for cluster "
            f"centres 2 sigma = {margin:g} m from its edges"
        )
    return _fill(
        n_clusters,
        lambda idx: margin + rng.random((len(idx), 2)) * span,
        size_array,
        blocked,
        "cluster centres",
    )


def _rows(reader: Iterator[list[str]], max_count: int | None, path: Path) -> list[list[str]]:
    """The header and the rows of a CSV reader, refusing more than ``max_count`` non-blank
    rows after the header."""
    rows: list[list[str]] = []
    filled = 0
    for row in reader:
        rows.append(row)
        if len(rows) > 1 and any(cell.strip() for cell in row):
            filled += 1
            if max_count is not None and filled > max_count:
                raise ParticleFileError(
                    f"more than {max_count} particles: a medium has at most {max_count}",
                    path=path,
                    line=len(rows),
                )
    return rows


def from_file(
    path: str | Path, *, size: tuple[float, float] | None = None, max_count: int | None = None
) -> np.ndarray:
    """Particles read from a CSV file with a header naming columns ``x`` and ``y``.

    Columns other than x and y are ignored, but every row has as many cells as the
    header; blank lines are skipped. Positions are in the
    surface frame [m]. A medium has at least one particle.

    Args:
        path: The CSV file.
        size: Surface extent ``(size_x, size_y)`` [m]; if given, every particle
            must lie inside the closed surface rectangle.
        max_count: The most particles the file may hold (reading stops at the row
            beyond them).

    Returns:
        (N, 2) positions in the surface frame [m].

    Raises:
        ParticleFileError: (a ``ValueError``) naming the file and the line of the
            offending row; also for a file that cannot be read.
    """
    path = Path(path)
    size_array = None if size is None else _check_size(size)
    try:
        # utf-8-sig: a byte-order mark (spreadsheet exports write one) is no part of the header
        with path.open(newline="", encoding="utf-8-sig") as handle:
            rows = _rows(csv.reader(handle), max_count, path)
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise ParticleFileError(f"cannot read particle file: {e}", path=path) from e
    if not rows:
        raise ParticleFileError("empty file; expected a header 'x,y'", path=path, line=1)
    header = [name.strip() for name in rows[0]]
    if "x" not in header or "y" not in header:
        raise ParticleFileError(
            f"the header must name columns 'x' and 'y', got {','.join(header)!r}",
            path=path,
            line=1,
        )
    ix, iy = header.index("x"), header.index("y")
    points = []
    for line, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise ParticleFileError(
                f"expected {len(header)} columns, got {len(row)}", path=path, line=line
            )
        values = []
        for column, index in (("x", ix), ("y", iy)):
            cell = row[index].strip()
            try:
                value = float(cell)
            except ValueError as e:
                raise ParticleFileError(
                    f"{column} must be a number [m], got {cell!r}", path=path, line=line
                ) from e
            if not math.isfinite(value):
                raise ParticleFileError(
                    f"{column} must be finite, got {cell!r}", path=path, line=line
                )
            values.append(value)
        if size_array is not None and not (
            0.0 <= values[0] <= size_array[0] and 0.0 <= values[1] <= size_array[1]
        ):
            raise ParticleFileError(
                f"particle ({values[0]:g}, {values[1]:g}) lies outside the surface "
                f"[0, {size_array[0]:g}] x [0, {size_array[1]:g}] m",
                path=path,
                line=line,
            )
        points.append(values)
    if not points:
        raise ParticleFileError("the file has a header but no particles", path=path, line=1)
    return np.array(points, dtype=np.float64).reshape(-1, 2)
