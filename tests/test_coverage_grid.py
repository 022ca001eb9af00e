"""GRID coverage (paper Sec. 4): a cell-centred grid at spacing r_s over the surface bounds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.coverage import CollisionSphere, CoverageInput, cover
from wipecli.coverage.grid import (
    HUG_GAP,
    HUG_WINDOW,
    SNAP_SUBDIVISIONS,
    cells,
    grid_points,
    snap_into_cells,
)
from wipecli.scene import Surface
from wipecli.scene.objects import build_scene_object
from wipecli.task.schema import PlannerSpec, SceneObjectSpec

SPONGE = (0.10, 0.07)
R_S = float(np.hypot(*SPONGE)) / 2.0


def flat_surface(size: tuple[float, float], obstacles: tuple[str, ...] = ()) -> Surface:
    return Surface("s", np.eye(4), size, (), None, (), obstacles, {})


def grid_input(size, objects=(), particles=None, **grid_options) -> CoverageInput:
    surface = flat_surface(size, tuple(o.name for o in objects))
    return CoverageInput(
        surface,
        CollisionSphere(surface, list(objects), SPONGE),
        np.zeros((0, 2)) if particles is None else particles,
        PlannerSpec(grid=grid_options),
        np.random.default_rng(0),
    )


def test_chopping_board_grid_is_7_by_5_at_r_s():
    """0.40 x 0.28 m at r_s = 0.0610 m: ceil gives 7 x 5 cells, spacing shrunk to size / n."""
    nodes = cover(grid_input((0.40, 0.28)), "grid")
    assert len(nodes.valid) == 35 and len(nodes.rejected) == 0
    xs, ys = np.unique(nodes.valid[:, 0]), np.unique(nodes.valid[:, 1])
    np.testing.assert_allclose(np.diff(xs), 0.40 / 7)
    np.testing.assert_allclose(np.diff(ys), 0.28 / 5)
    assert np.diff(xs)[0] <= R_S and np.diff(ys)[0] <= R_S


def test_exact_multiple_of_the_spacing_adds_no_cell():
    assert cells(0.4, 0.1) == 4
    assert cells(0.3, 0.1) == 3
    assert cells(0.05, 0.1) == 1
    assert len(grid_points((0.4, 0.2), 0.1)) == 8


def test_spacing_option_overrides_r_s():
    nodes = cover(grid_input((0.40, 0.28), spacing=0.02), "grid")
    assert len(nodes.valid) == 20 * 14


@settings(max_examples=50, deadline=None)
@given(size=st.tuples(st.floats(0.01, 2.0), st.floats(0.01, 2.0)), spacing=st.floats(0.01, 0.3))
def test_grid_is_symmetric_in_bounds_and_reaches_the_edges(size, spacing):
    """Nodes mirror about the centre; the outermost lie spacing'/2 <= spacing/2 from each edge."""
    xy = grid_points(size, spacing)
    for axis in (0, 1):
        values = np.unique(np.round(xy[:, axis], 12))
        n = cells(size[axis], spacing)
        assert len(values) == n
        np.testing.assert_allclose(np.sort(size[axis] - values), values, atol=1e-12)
        assert values.min() == pytest.approx(size[axis] / n / 2)
        assert values.min() <= spacing / 2 * (1 + 1e-9)
        assert np.all((values > 0) & (values < size[axis]))
    assert len(xy) == cells(size[0], spacing) * cells(size[1], spacing)


def test_grid_ignores_the_particles_and_rejects_nodes_at_an_obstacle():
    box = build_scene_object(
        SceneObjectSpec(name="box", box=(0.06, 0.06, 0.1), pose={"xyz": (0.2, 0.14, 0.05)})
    )
    rng = np.random.default_rng(3)
    first = cover(grid_input((0.40, 0.28), [box], rng.random((50, 2)) * 0.2), "grid")
    second = cover(grid_input((0.40, 0.28), [box], rng.random((80, 2)) * 0.2), "grid")
    np.testing.assert_array_equal(first.valid, second.valid)
    assert len(first.rejected) > 0 and set(first.rejected_by) == {"box"}
    # every cell centre is either valid or rejected; rejected cells may add one moved node
    on_centre = _is_centre(first.valid, grid_points((0.40, 0.28), R_S))
    assert len(first.rejected) + on_centre.sum() == 35
    # the rejected nodes are the ones whose sphere reaches the box (a 3 cm half-width)
    distance = np.abs(first.rejected - (0.2, 0.14)).max(axis=1)
    assert np.all(distance < 0.03 + R_S)


def _is_centre(points: np.ndarray, centres: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points[:, None] - centres[None], axis=2).min(axis=1) < 1e-12


def _cell_index(xy: np.ndarray, size, spacing) -> np.ndarray:
    n = [cells(s, spacing) for s in size]
    ix = np.clip((xy[:, 0] // (size[0] / n[0])).astype(int), 0, n[0] - 1)
    iy = np.clip((xy[:, 1] // (size[1] / n[1])).astype(int), 0, n[1] - 1)
    return iy * n[0] + ix


def test_a_blocked_cell_moves_its_node_to_the_nearest_free_point_of_the_cell():
    """At most one valid node per cell; each is free; blocked cells next to free space keep one."""
    size = (0.40, 0.28)
    box = build_scene_object(
        SceneObjectSpec(name="box", box=(0.06, 0.06, 0.1), pose={"xyz": (0.2, 0.14, 0.05)})
    )
    inp = grid_input(size, [box])
    nodes = cover(inp, "grid")
    index = _cell_index(nodes.valid, size, R_S)
    assert len(np.unique(index)) == len(index)
    assert inp.sphere.valid(nodes.valid).all()
    centres = grid_points(size, R_S)
    moved = nodes.valid[~_is_centre(nodes.valid, centres)]
    assert len(moved) > 0
    # a moved node lies in a rejected cell, nearer the box than any free centre could be
    assert set(_cell_index(moved, size, R_S)) <= set(_cell_index(nodes.rejected, size, R_S))
    free_centres = centres[inp.sphere.valid(centres)]
    gap = lambda p: np.abs(p - (0.2, 0.14)).max(axis=1)  # noqa: E731
    assert gap(moved).min() < gap(free_centres).min()
    # and it is the nearest free sub-grid point to its cell centre
    cell = np.array([s / cells(s, R_S) for s in size])
    for point in moved:
        centre = centres[_cell_index(point[None], size, R_S)[0]]
        k = np.arange(SNAP_SUBDIVISIONS) + 0.5
        fx, fy = np.meshgrid(k / SNAP_SUBDIVISIONS - 0.5, k / SNAP_SUBDIVISIONS - 0.5)
        options = centre + np.column_stack([fx.ravel(), fy.ravel()]) * cell
        options = options[inp.sphere.valid(options)]
        best = np.linalg.norm(options - centre, axis=1).min()
        assert np.linalg.norm(point - centre) == pytest.approx(best)


def test_moved_grid_nodes_reach_particles_hugging_an_obstacle():
    """Particles in the ring next to an obstacle that no free cell centre reaches are covered."""
    size = (0.40, 0.28)
    box = build_scene_object(
        SceneObjectSpec(name="box", box=(0.06, 0.06, 0.1), pose={"xyz": (0.2, 0.14, 0.05)})
    )
    inp = grid_input(size, [box])
    nodes = cover(inp, "grid")
    centres = grid_points(size, R_S)
    free_centres = centres[inp.sphere.valid(centres)]
    angle = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
    ring = (0.2, 0.14) + 0.05 * np.column_stack([np.cos(angle), np.sin(angle)])

    def reached(points: np.ndarray) -> np.ndarray:
        return np.linalg.norm(ring[:, None] - points[None], axis=2).min(axis=1) <= R_S

    assert reached(nodes.valid).sum() > reached(free_centres).sum()


def test_a_blocked_cell_without_a_free_point_takes_the_nearest_free_point_of_its_window():
    """Cells wholly inside a rejection zone reach out for a node, never crowding another."""
    size = (0.80, 0.60)
    box = build_scene_object(
        SceneObjectSpec(name="box", box=(0.3, 0.3, 0.1), pose={"xyz": (0.41, 0.3, 0.05)})
    )
    inp = grid_input(size, [box])
    centres = grid_points(size, R_S)
    blocking = inp.sphere.blocking(centres)
    cell = np.array([s / cells(s, R_S) for s in size])
    snapped = snap_into_cells(inp.sphere, centres, blocking, cell, size)
    reached_out = {i: p for i, p in snapped.items() if _cell_index(p[None], size, R_S)[0] != i}
    assert len(reached_out) > 0
    nodes = cover(inp, "grid")
    assert inp.sphere.valid(nodes.valid).all()
    for i, point in reached_out.items():
        assert blocking[i] is not None
        assert (np.abs(point - centres[i]) <= HUG_WINDOW / 2 * cell).all()
        assert ((point >= 0.0) & (point <= size)).all()
        # no free sub-grid point of its own cell, at least half a cell from every other node
        own = centres[i] + (np.random.default_rng(0).random((200, 2)) - 0.5) * cell
        assert not inp.sphere.valid(own).any()
        others = nodes.valid[np.linalg.norm(nodes.valid - point, axis=1) > 0]
        assert np.linalg.norm(others - point, axis=1).min() >= HUG_GAP * cell.min()
        assert any(np.array_equal(point, q) for q in nodes.valid)
