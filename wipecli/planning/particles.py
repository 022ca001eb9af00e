"""The initial particles of a medium, from its task entry (DESIGN §2.2)."""

from __future__ import annotations

import logging

import numpy as np

from wipecli.errors import TaskFileError
from wipecli.medium import Particles
from wipecli.medium import distributions as dist
from wipecli.scene.surface import Surface, points_in_convex_polygon
from wipecli.task.schema import MAX_PARTICLES
from wipecli.task.task import Task

logger = logging.getLogger(__name__)


def initial_particles(task: Task, medium: str, surface: Surface) -> Particles:
    """Place the particles of ``medium`` on ``surface``, seeded by the medium's seed.

    Generated particles are never under an obstacle's footprint; particles read
    from a file are taken as they are but must lie within the surface (those under
    a footprint are kept, with a warning: the tool cannot reach them).

    Raises:
        TaskFileError: the particle file is invalid, or the distribution cannot be
            drawn (e.g. obstacles cover the whole surface).
    """
    index = next(i for i, m in enumerate(task.spec.media) if m.name == medium)
    spec = task.spec.media[index].particles
    key_path = ("media", index, "particles")
    try:
        if spec.file is not None:
            xy = dist.from_file(task.resolve(spec.file), size=surface.size, max_count=MAX_PARTICLES)
            _warn_under_obstacles(xy, surface, medium, spec.file)
        else:
            rng = np.random.default_rng(spec.seed)
            count = int(spec.count or 0)
            if spec.distribution == "uniform":
                xy = dist.uniform(count, surface.size, surface.blocked, rng)
            else:
                xy = dist.clusters(
                    count,
                    surface.size,
                    spec.clusters,
                    spec.sigma,
                    spec.uniform_fraction,
                    surface.blocked,
                    rng,
                )
    except dist.ParticleFileError as e:
        where = f"{e.path}" + (f", line {e.line}" if e.line is not None else "")
        file_key = key_path + ("file",)
        raise TaskFileError(
            f"{e.reason} (in {where})",
            file=task.file,
            key_path=file_key,
            line=task.line_of(file_key),
        ) from e
    except ValueError as e:
        note = _footprints_over(surface) if isinstance(e, dist.PlacementError) else ""
        raise TaskFileError(
            f"{e}{note}",
            file=task.file,
            key_path=key_path,
            line=task.line_of(key_path),
        ) from e
    return Particles.from_positions(xy)


def _warn_under_obstacles(xy: np.ndarray, surface: Surface, medium: str, file: str) -> None:
    under = {
        name: points_in_convex_polygon(xy, polygon) for name, polygon in surface.footprints.items()
    }
    listed = ", ".join(f"{int(m.sum())} under '{name}'" for name, m in under.items() if m.any())
    if listed:
        logger.warning(
            "%s: %s of the %d particles of medium '%s' lie under obstacles (%s); the tool "
            "cannot reach them there",
            file,
            int(np.logical_or.reduce(list(under.values())).sum()),
            len(xy),
            medium,
            listed,
        )


def _footprints_over(surface: Surface) -> str:
    """Which obstacles' footprints cover how much of ``surface`` (for an error message)."""
    gx, gy = np.meshgrid(
        (np.arange(50) + 0.5) * surface.size[0] / 50, (np.arange(50) + 0.5) * surface.size[1] / 50
    )
    probe = np.column_stack([gx.ravel(), gy.ravel()])
    shares = {}
    for name, polygon in surface.footprints.items():
        shares[name] = float(points_in_convex_polygon(probe, polygon).mean())
    listed = sorted((s, n) for n, s in shares.items() if s > 0.0)[::-1]
    if not listed:
        return ""
    over = ", ".join(f"'{n}' {100 * s:.0f} %" for s, n in listed)
    return (
        f" (obstacle footprints over surface '{surface.name}': {over}; an object reaching into "
        "the space above the surface where the tool works, 1 mm to one collision-sphere "
        "diameter above its plane, is an obstacle: check its pose and the surface's)"
    )
