"""KDE coverage (paper Sec. 4, Eq. 3): nodes at the greedily selected density peaks."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.coverage import CollisionSphere, CoverageInput, cover
from wipecli.coverage.kde import REFINE_M, density
from wipecli.scene import Surface
from wipecli.scene.objects import build_scene_object
from wipecli.task.schema import PlannerSpec, SceneObjectSpec

SPONGE = (0.10, 0.07)
R_S = float(np.hypot(*SPONGE)) / 2.0
C_R = min(SPONGE) / 2.0  # the footprint's inscribed circle: what a node covers
H = 0.03


def kde_input(size, particles, objects=(), footprint=SPONGE, **kde_options) -> CoverageInput:
    surface = Surface("s", np.eye(4), size, (), None, (), tuple(o.name for o in objects), {})
    return CoverageInput(
        surface,
        CollisionSphere(surface, list(objects), footprint),
        particles,
        PlannerSpec(kde=kde_options),
        np.random.default_rng(0),
    )


def gaps(particles: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Distance [m] of each particle to its nearest node."""
    return np.linalg.norm(particles[:, None] - nodes[None], axis=2).min(axis=1)


def test_density_on_the_grid_is_eq_3():
    rng = np.random.default_rng(1)
    particles = rng.random((30, 2)) * (0.4, 0.3)
    xs, ys = np.linspace(0, 0.4, 9), np.linspace(0, 0.3, 7)
    k = density(particles, xs, ys, H)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            direct = np.mean(np.exp(-np.sum((particles - (x, y)) ** 2, axis=1) / H**2))
            assert np.isclose(k[j, i], direct, rtol=1e-12, atol=0)


def test_a_tight_cluster_gives_one_node_at_its_centre():
    particles = (0.23, 0.11) + 0.005 * np.random.default_rng(2).standard_normal((200, 2))
    nodes = cover(kde_input((0.4, 0.28), particles), "kde")
    assert len(nodes.valid) == 1
    assert np.linalg.norm(nodes.valid[0] - particles.mean(axis=0)) < H / 3


def test_the_first_node_is_the_densest_of_two_clusters():
    rng = np.random.default_rng(4)
    # each cluster fits within c_r of its centre
    big = (0.3, 0.2) + 0.006 * rng.standard_normal((150, 2))
    small = (0.1, 0.08) + 0.006 * rng.standard_normal((50, 2))
    nodes = cover(kde_input((0.4, 0.28), np.vstack([small, big])), "kde")
    assert len(nodes.valid) == 2
    assert np.linalg.norm(nodes.valid[0] - (0.3, 0.2)) < H
    assert np.linalg.norm(nodes.valid[1] - (0.1, 0.08)) < H


@settings(max_examples=40, deadline=None)
@given(
    size=st.tuples(st.floats(0.1, 1.0), st.floats(0.1, 0.8)),
    count=st.integers(1, 300),
    seed=st.integers(0, 1000),
    footprint=st.sampled_from([SPONGE, (0.10, 0.01), (0.30, 0.02), (0.04, 0.04)]),
    bandwidth=st.sampled_from([0.03, 0.2]),
)
def test_without_obstacles_every_particle_lies_within_r_s_of_a_node(
    size, count, seed, footprint, bandwidth
):
    particles = np.random.default_rng(seed).random((count, 2)) * size
    nodes = cover(kde_input(size, particles, footprint=footprint, bandwidth=bandwidth), "kde")
    r_s = float(np.hypot(*footprint)) / 2.0
    assert len(nodes.valid) > 0
    assert gaps(particles, nodes.valid).max() <= r_s
    assert len(nodes.rejected) == 0
    # peaks closer than r_s (less half a candidate cell's diagonal) are merged
    half_cell = min(bandwidth / 3.0, r_s / 4.0, min(footprint) / 2.0) / np.sqrt(2.0)
    if len(nodes.valid) > 1:
        d = np.linalg.norm(nodes.valid[:, None] - nodes.valid[None], axis=2)
        assert d[np.triu_indices(len(nodes.valid), 1)].min() > r_s - half_cell


def test_a_node_covers_the_footprints_inscribed_circle_not_r_s():
    """Particles between c_r and r_s of the densest peak get a node of their own: a node
    covers only what lies inside the footprint whatever the yaw it is swept with."""
    rng = np.random.default_rng(3)
    cluster = (0.2, 0.14) + 0.004 * rng.standard_normal((100, 2))
    ring = (0.2, 0.14) + 0.05 * np.array([[1.0, 0.0], [0.0, 1.0], [-0.7, -0.7]])
    particles = np.vstack([cluster, ring])
    nodes = cover(kde_input((0.4, 0.28), particles), "kde")
    assert np.linalg.norm(nodes.valid[0] - (0.2, 0.14)) < 0.01
    assert gaps(ring, nodes.valid[:1]).min() > C_R  # beyond the first node's cover ...
    assert len(nodes.valid) == 4  # ... so each ring particle got a node of its own
    assert gaps(particles, nodes.valid).max() <= C_R


@settings(max_examples=15, deadline=None)
@given(peaks=st.integers(1, 6), seed=st.integers(0, 1000))
def test_peaks_bounds_the_node_count(peaks, seed):
    particles = np.random.default_rng(seed).random((300, 2)) * (0.8, 0.6)
    full = cover(kde_input((0.8, 0.6), particles), "kde")
    limited = cover(kde_input((0.8, 0.6), particles, peaks=peaks), "kde")
    assert len(full.valid) > 6
    assert len(limited.valid) == peaks
    np.testing.assert_array_equal(limited.valid, full.valid[:peaks])


def cluster_beside_box() -> tuple[CoverageInput, np.ndarray]:
    """A cluster whose peak's sphere touches a box beside it: the input and the particles."""
    box = build_scene_object(
        SceneObjectSpec(name="box", box=(0.04, 0.04, 0.1), pose={"xyz": (0.1, 0.14, 0.05)})
    )
    particles = (0.17, 0.14) + 0.008 * np.random.default_rng(5).standard_normal((100, 2))
    return kde_input((0.4, 0.28), particles, [box]), particles


def test_a_blocked_peak_is_rejected_and_replaced_by_a_free_point_within_r_s():
    """The peak's sphere touches the box; a free node beside it covers the cluster."""
    inp, particles = cluster_beside_box()
    nodes = cover(inp, "kde")
    assert nodes.rejected_by[0] == "box"
    assert np.linalg.norm(nodes.rejected[0] - (0.17, 0.14)) < H / 2
    assert np.linalg.norm(nodes.valid[0] - nodes.rejected[0]) <= R_S
    assert gaps(particles, nodes.valid).max() <= R_S


def test_a_replacement_node_sits_where_its_sphere_just_stays_free():
    """On the ray from the blocked peak: a little further towards it would touch."""
    inp, _ = cluster_beside_box()
    nodes = cover(inp, "kde")
    node, peak = nodes.valid[0], nodes.rejected[0]
    towards = (peak - node) / np.linalg.norm(peak - node)
    assert inp.sphere.blocking(node)[0] is None
    assert inp.sphere.blocking(node + 2 * REFINE_M * towards)[0] == "box"


def test_a_replacement_node_is_the_free_point_nearest_the_blocked_peak():
    """No free point within c_r of the rejected peak lies nearer it than the node that
    replaces it (a fine ring search; the node's rays are 32, bisected to 0.5 mm)."""
    inp, _ = cluster_beside_box()
    nodes = cover(inp, "kde")
    peak, node = nodes.rejected[0], nodes.valid[0]
    angles = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)
    ring = np.column_stack([np.cos(angles), np.sin(angles)])
    nearest = np.inf
    for radius in np.arange(0.001, C_R, 0.001):
        if inp.sphere.valid(peak + radius * ring).any():
            nearest = radius
            break
    assert np.linalg.norm(node - peak) <= nearest + 0.0015


def test_rejected_peaks_closer_than_peaks_merge_are_one():
    """A long wall rejects many candidates; those recorded lie r_s - c/2 apart or more."""
    wall = build_scene_object(
        SceneObjectSpec(name="wall", box=(0.4, 0.02, 0.1), pose={"xyz": (0.2, 0.14, 0.05)})
    )
    rng = np.random.default_rng(3)
    particles = np.column_stack([rng.uniform(0.0, 0.4, 300), rng.normal(0.14, 0.02, 300)])
    nodes = cover(kde_input((0.4, 0.28), particles, [wall]), "kde")
    rejected = nodes.rejected
    assert len(rejected) >= 2 and set(nodes.rejected_by) == {"wall"}
    gaps = np.linalg.norm(rejected[:, None] - rejected[None], axis=2)
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() >= R_S - 0.02


def test_particles_no_free_node_can_reach_end_the_selection():
    """Particles hugging a tall box (every candidate within r_s blocked) stay uncovered."""
    box = build_scene_object(
        SceneObjectSpec(name="box", box=(0.2, 0.2, 0.2), pose={"xyz": (0.2, 0.2, 0.1)})
    )
    rng = np.random.default_rng(6)
    hugging = np.column_stack([rng.uniform(0.15, 0.25, 40), rng.uniform(0.301, 0.31, 40)])
    free = (0.7, 0.2) + 0.01 * rng.standard_normal((40, 2))
    nodes = cover(kde_input((0.8, 0.31), np.vstack([hugging, free]), [box]), "kde")
    assert gaps(free, nodes.valid).max() <= R_S
    assert gaps(hugging, nodes.valid).min() > R_S
    assert set(nodes.rejected_by) == {"box"}


def test_no_particles_no_nodes():
    nodes = cover(kde_input((0.4, 0.28), np.zeros((0, 2))), "kde")
    assert nodes.generated == 0
