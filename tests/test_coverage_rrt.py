"""RRT coverage (paper Sec. 4): tree nodes with step q_delta = r_s, seeded from the planner."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.coverage import CollisionSphere, CoverageInput, cover
from wipecli.coverage.rrt import MIN_SPACING, REJECTED_SPACING
from wipecli.scene import Surface
from wipecli.scene.objects import build_scene_object
from wipecli.task.schema import PlannerSpec, SceneObjectSpec

SPONGE = (0.10, 0.07)
R_S = float(np.hypot(*SPONGE)) / 2.0


def rrt_input(size, objects=(), seed=0, **rrt_options) -> CoverageInput:
    surface = Surface("s", np.eye(4), size, (), None, (), tuple(o.name for o in objects), {})
    return CoverageInput(
        surface,
        CollisionSphere(surface, list(objects), SPONGE),
        np.zeros((0, 2)),
        PlannerSpec(rrt=rrt_options),
        np.random.default_rng(seed),
    )


def pairwise_min(xy: np.ndarray) -> float:
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    return float(d[np.triu_indices(len(xy), 1)].min())


def tall_box(u: float, v: float, half: float = 0.04):
    return build_scene_object(
        SceneObjectSpec(name="box", box=(2 * half, 2 * half, 0.2), pose={"xyz": (u, v, 0.1)})
    )


def test_same_seed_same_nodes_other_seed_other_nodes():
    box = [tall_box(0.1, 0.1)]
    first = cover(rrt_input((0.4, 0.28), box, seed=7), "rrt")
    again = cover(rrt_input((0.4, 0.28), box, seed=7), "rrt")
    other = cover(rrt_input((0.4, 0.28), box, seed=8), "rrt")
    np.testing.assert_array_equal(first.valid, again.valid)
    np.testing.assert_array_equal(first.rejected, again.rejected)
    assert first.rejected_by == again.rejected_by
    assert first.valid.shape != other.valid.shape or not np.array_equal(first.valid, other.valid)


def test_root_is_the_surface_centre_when_it_is_free():
    nodes = cover(rrt_input((0.4, 0.28)), "rrt")
    np.testing.assert_allclose(nodes.valid[0], (0.2, 0.14))


def test_root_searches_outward_when_the_centre_is_blocked():
    nodes = cover(rrt_input((0.6, 0.4), [tall_box(0.3, 0.2)]), "rrt")
    assert nodes.rejected_by[0] == "box"
    np.testing.assert_allclose(nodes.rejected[0], (0.3, 0.2))
    # the box's half-width plus about r_s: the nearest free point lies just beyond it
    root_gap = np.abs(nodes.valid[0] - (0.3, 0.2)).max()
    assert 0.04 + R_S * 0.9 < root_gap < 0.04 + R_S + 0.02


@settings(max_examples=20, deadline=None)
@given(
    size=st.tuples(st.floats(0.2, 1.2), st.floats(0.2, 0.8)),
    step=st.one_of(st.none(), st.floats(0.03, 0.12)),
    seed=st.integers(0, 1000),
)
def test_nodes_are_spaced_at_least_0_7_q_delta_and_rejections_deduplicated(size, step, seed):
    q_delta = step or R_S
    box = [tall_box(size[0] / 3, size[1] / 2)]
    nodes = cover(rrt_input(size, box, seed=seed, iterations=300, step=step), "rrt")
    assert 1 <= len(nodes.valid) <= 301
    if len(nodes.valid) > 1:
        assert pairwise_min(nodes.valid) >= MIN_SPACING * q_delta - 1e-12
    if len(nodes.rejected) > 1:
        assert pairwise_min(nodes.rejected) >= REJECTED_SPACING * q_delta - 1e-12


def test_node_count_is_comparable_to_grid_and_covers_a_free_board():
    """On a free 0.40 x 0.28 board (GRID: 35 nodes) every point lies within q_delta of a node."""
    nodes = cover(rrt_input((0.4, 0.28), iterations=2000), "rrt")
    assert 20 <= len(nodes.valid) <= 60
    probe = np.random.default_rng(0).random((2000, 2)) * (0.4, 0.28)
    gap = np.linalg.norm(probe[:, None] - nodes.valid[None], axis=2).min(axis=1)
    assert gap.max() <= R_S


def test_a_fully_blocked_surface_gives_no_valid_node():
    nodes = cover(rrt_input((0.2, 0.2), [tall_box(0.1, 0.1, half=0.15)]), "rrt")
    assert len(nodes.valid) == 0
    assert nodes.rejected_by == ("box",)


def test_sampling_biased_to_unexplored_space_covers_a_large_surface_better(monkeypatch):
    """On a table-sized surface, 400 biased iterations leave fewer points beyond r_s of any node."""
    import wipecli.coverage.rrt as rrt

    size = (1.6, 0.9)
    probe = np.stack(np.meshgrid(np.linspace(0, 1.6, 81), np.linspace(0, 0.9, 46)), -1)
    probe = probe.reshape(-1, 2)

    def uncovered(nodes) -> float:
        d = np.linalg.norm(probe[:, None] - nodes.valid[None], axis=2).min(axis=1)
        return float(np.mean(d > R_S))

    biased = [uncovered(cover(rrt_input(size, seed=s), "rrt")) for s in range(3)]
    monkeypatch.setattr(rrt, "REDRAWS", 1)
    uniform = [uncovered(cover(rrt_input(size, seed=s), "rrt")) for s in range(3)]
    assert np.mean(biased) < 0.5 * np.mean(uniform)
