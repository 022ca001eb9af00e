"""Scenes for the SDG tests, and the checks they share; plus the edge-check and goal helpers.

Surfaces lie in the world's xy plane (surface frame = world frame) with boxes
and cylinders standing on them; nodes are a grid filtered by the collision
sphere, thinned at random so gaps and islands occur.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.coverage.collision_sphere import CollisionSphere
from wipecli.scene.objects import build_scene_object
from wipecli.scene.surface import EDGES, Surface, convex_hull_2d
from wipecli.sdg import Sdg
from wipecli.sdg.edges import candidate_edges, free_edges, node_blocking
from wipecli.sdg.skim import virtual_goals
from wipecli.task.schema import CylinderSpec, PoseSpec, SceneObjectSpec

FOOTPRINT = (0.10, 0.07)
D_S = math.hypot(*FOOTPRINT)
R_S = D_S / 2.0


def make_surface(
    size: tuple[float, float],
    obstacles: list[tuple[str, float, float, float, float]],
    skim_edges: tuple[str, ...] = ("-y",),
    collect_goal: tuple[float, float] | None = None,
) -> tuple[Surface, CollisionSphere]:
    """A surface with obstacles ``(kind, x, y, half_or_radius, height)`` standing on it.

    A ``wall`` is a box across the whole surface along x (and 5 cm beyond each side),
    ``2 * half`` thick, centred at ``y`` (its ``x`` is ignored).
    """
    objects = []
    for k, (kind, x, y, r, h) in enumerate(obstacles):
        pose = PoseSpec(xyz=(x, y, h / 2.0))
        if kind == "box":
            spec = SceneObjectSpec(name=f"o{k}", box=(2 * r, 2 * r, h), pose=pose)
        elif kind == "wall":
            pose = PoseSpec(xyz=(size[0] / 2.0, y, h / 2.0))
            spec = SceneObjectSpec(name=f"o{k}", box=(size[0] + 0.1, 2 * r, h), pose=pose)
        else:
            spec = SceneObjectSpec(
                name=f"o{k}", cylinder=CylinderSpec(radius=r, height=h), pose=pose
            )
        objects.append(build_scene_object(spec))
    transform = np.eye(4)
    transform.setflags(write=False)
    goal = collect_goal if collect_goal is not None else (size[0] / 2.0, 0.05)
    surface = Surface(
        name="s",
        transform=transform,
        size=size,
        skim_edges=skim_edges,
        collect_goal=goal,
        body=(),
        obstacles=tuple(o.name for o in objects),
        footprints={o.name: convex_hull_2d(o.vertices[:, :2]) for o in objects},
    )
    return surface, CollisionSphere(surface, objects, FOOTPRINT)


def grid(size: tuple[float, float], spacing: float, margin: float | None = None) -> np.ndarray:
    """A regular grid of nodes over the surface, ``margin`` from its edges (default spacing/2)."""
    m = spacing / 2.0 if margin is None else margin
    xs = np.arange(m, size[0] - m + 1e-9, spacing)
    ys = np.arange(m, size[1] - m + 1e-9, spacing)
    return np.array([(x, y) for x in xs for y in ys], dtype=float).reshape(-1, 2)


@st.composite
def scenes(draw: st.DrawFn) -> tuple[Surface, CollisionSphere, np.ndarray, np.ndarray]:
    """A random surface, obstacles, valid nodes and start position."""
    size = (draw(st.floats(0.3, 0.8)), draw(st.floats(0.25, 0.6)))
    obstacles = [
        (
            draw(st.sampled_from(["box", "cylinder"])),
            draw(st.floats(0.0, size[0])),
            draw(st.floats(0.0, size[1])),
            draw(st.floats(0.02, 0.12)),
            draw(st.floats(0.01, 0.2)),
        )
        for _ in range(draw(st.integers(0, 3)))
    ]
    edges = tuple(e for e in EDGES if draw(st.booleans())) or ("-y",)
    goal = (draw(st.floats(0.0, size[0])), draw(st.floats(0.0, size[1])))
    surface, sphere = make_surface(size, obstacles, edges, goal)
    nodes = grid(size, draw(st.floats(0.6, 1.0)) * R_S)
    nodes = nodes[sphere.valid(nodes)]
    keep = draw(st.lists(st.booleans(), min_size=len(nodes), max_size=len(nodes)))
    if not all(keep) and draw(st.booleans()):
        nodes = nodes[np.array(keep, dtype=bool)]
    start = np.array([draw(st.floats(-0.5, 1.0)), draw(st.floats(-0.5, 1.0))])
    return surface, sphere, nodes, start


@st.composite
def walled_scenes(draw: st.DrawFn) -> tuple[Surface, CollisionSphere, np.ndarray, np.ndarray]:
    """A surface cut in two by a wall taller than the collision sphere, nodes on both sides.

    No edge crosses the wall, so a tour must be cut there and a goal's tree cannot
    reach the far side: the cases the blocking and disconnection checks are about.
    """
    size = (draw(st.floats(0.3, 0.6)), draw(st.floats(0.5, 0.8)))
    wall_y = draw(st.floats(0.35, 0.65)) * size[1]
    obstacles = [("wall", 0.0, wall_y, draw(st.floats(0.005, 0.03)), 0.3)]
    goal_y = draw(st.sampled_from([0.05, size[1] - 0.05]))
    goal = (draw(st.floats(0.05, size[0] - 0.05)), goal_y)
    edges = tuple(e for e in EDGES if draw(st.booleans())) or ("-y",)
    surface, sphere = make_surface(size, obstacles, edges, goal)
    nodes = grid(size, draw(st.floats(0.6, 1.0)) * R_S)
    nodes = nodes[sphere.valid(nodes)]
    start = np.array([draw(st.floats(-0.5, 1.0)), draw(st.floats(-0.5, 1.0))])
    return surface, sphere, nodes, start


def assert_swept_edges_free(sdg: Sdg, sphere: CollisionSphere) -> None:
    """No swept edge crosses an obstacle: the collision sphere's own check, edge by edge."""
    for a, b in sdg.edges:
        assert sphere.edge_blocking(sdg.nodes[a], sdg.nodes[b]) is None, (a, b)


def assert_same(one: Sdg, other: Sdg) -> None:
    """Two SDGs are identical."""
    assert one.to_json() == other.to_json()
    assert np.array_equal(one.nodes, other.nodes)


def assert_tree_sweep(sdg: Sdg) -> dict[int, int]:
    """Edges form a forest swept once each, in post-order; returns child -> parent."""
    parent: dict[int, int] = {}
    for child, up in sdg.edges:
        assert child not in parent, f"node {child} leaves twice"
        assert sdg.node_kind[child] == "coverage"
        parent[child] = up
    # every edge into a node is swept before the edge out of it
    index = {edge: k for k, edge in enumerate(sdg.edges)}
    for (child, up), k in index.items():
        for (c2, u2), k2 in index.items():
            if u2 == child:
                assert k2 < k, f"edge {(c2, u2)} after {(child, up)}"
    for b in sdg.branches:
        assert len(b.node_ids) >= 2
    return parent


def root_of(parent: dict[int, int], node: int) -> int:
    while node in parent:
        node = parent[node]
    return node


def assert_no_node_dropped(sdg: Sdg) -> None:
    """Every coverage node is in a branch or reported as disconnected, never both."""
    in_branch = {i for b in sdg.branches for i in b.node_ids}
    for i in sdg.coverage_ids:
        assert (i in in_branch) != (i in sdg.disconnected), i


# --- the helpers themselves -----------------------------------------------------------------


@settings(max_examples=15, deadline=None)
@given(scenes())
def test_batched_edge_check_agrees_with_the_collision_sphere(scene):
    """free_edges gives the collision sphere's own verdict on every pair."""
    surface, sphere, nodes, _ = scene
    pts = np.vstack([nodes, grid(surface.size, 3 * R_S, margin=0.0)])
    pairs = np.array([(i, j) for i in range(0, len(pts), 3) for j in range(i + 1, len(pts), 7)])
    if len(pairs) == 0:
        return
    got = free_edges(pts, pairs, sphere, ~node_blocking(pts, sphere))
    want = [sphere.edge_blocking(pts[i], pts[j]) is None for i, j in pairs]
    assert got.tolist() == want


def test_candidate_edges_are_free_short_and_skip_no_node():
    """Candidates are free pairs within d_s; a straight edge over a node is split in two."""
    surface, sphere = make_surface((0.6, 0.4), [("cylinder", 0.3, 0.2, 0.05, 0.1)])
    pts = grid(surface.size, 0.06)
    free = ~node_blocking(pts, sphere)
    pairs = candidate_edges(pts, sphere, D_S, free, np.zeros(len(pts), dtype=bool))
    lengths = np.linalg.norm(pts[pairs[:, 1]] - pts[pairs[:, 0]], axis=1)
    assert lengths.max() <= D_S + 1e-9
    assert not np.any(np.isclose(lengths, 0.12))  # the 2-step edges pass over a node
    assert np.any(np.isclose(lengths, 0.06)) and np.any(np.isclose(lengths, 0.06 * math.sqrt(2)))
    for i, j in pairs:
        assert sphere.edge_valid(pts[i], pts[j])


@given(st.floats(0.2, 2.0), st.floats(0.2, 2.0), st.floats(0.03, 0.2))
def test_virtual_goals_are_spaced_within_the_long_side(sx, sy, spacing):
    """Virtual goals lie on their edge, at most ``spacing`` apart, half a step from corners."""
    xy, edge_of, _ = virtual_goals((sx, sy), EDGES, spacing)
    for edge in EDGES:
        pts = xy[[e == edge for e in edge_of]]
        axis = 1 if edge in ("-y", "+y") else 0
        line = {"-y": 0.0, "+y": sy, "-x": 0.0, "+x": sx}[edge]
        assert np.all(pts[:, axis] == line)
        along = np.sort(pts[:, 1 - axis])
        length = sx if axis == 1 else sy
        steps = np.diff(np.concatenate([[0.0], along, [length]]))
        assert np.all(np.diff(along) <= spacing + 1e-12)
        assert steps[0] <= spacing / 2 + 1e-12 and steps[-1] <= spacing / 2 + 1e-12
        assert np.allclose(steps[1:-1], steps[1])
