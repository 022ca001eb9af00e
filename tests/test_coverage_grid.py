"""GRID coverage (paper Sec. 4): a cell-centred grid at spacing r_s over the surface bounds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.coverage import CollisionSphere, CoverageInput, cover
from wipecli.coverage.grid import cells, grid_points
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
    assert first.generated == 35
    assert len(first.rejected) > 0 and set(first.rejected_by) == {"box"}
    # the rejected nodes are the ones whose sphere reaches the box (a 3 cm half-width)
    distance = np.abs(first.rejected - (0.2, 0.14)).max(axis=1)
    assert np.all(distance < 0.03 + R_S)
