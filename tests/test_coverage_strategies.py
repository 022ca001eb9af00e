"""Properties every coverage strategy shares (stage 4; paper Sec. 4, Fig. 5-6).

Random surfaces with random box and cylinder obstacles standing on them, and
the three shipped scenarios. Collisions are re-checked here with fcl directly
(sphere vs each obstacle), independent of the collision sphere's prefilter.
"""

from __future__ import annotations

from pathlib import Path

import fcl
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wipecli.coverage import COVERAGE, CollisionSphere, CoverageInput, CoverageNodes, cover
from wipecli.coverage.collision_sphere import CLEARANCE_M
from wipecli.errors import InputError
from wipecli.scene import Surface, build_scene
from wipecli.scene.objects import SceneObject, build_scene_object
from wipecli.spatial import pose_matrix, transform_points
from wipecli.task.load import load_task
from wipecli.task.schema import PlannerSpec, SceneObjectSpec

TASKS = Path(__file__).resolve().parents[1] / "tasks"
SPONGE = (0.10, 0.07)


def make_surface(
    size: tuple[float, float], pose: tuple[float, float, float, float], obstacles: list[dict]
) -> tuple[Surface, list[SceneObject]]:
    """A horizontal surface at world (x, y, z, yaw) with obstacles standing on it.

    Each obstacle dict: ``u, v`` (surface-frame centre), ``yaw`` and ``box`` (dx, dy, dz)
    or ``cylinder`` (radius, height).
    """
    x, y, z, yaw = pose
    transform = pose_matrix((x, y, z), (0.0, 0.0, yaw))
    transform.setflags(write=False)
    objects = []
    for i, spec in enumerate(obstacles):
        height = spec["box"][2] if "box" in spec else spec["cylinder"][1]
        centre = transform_points(transform, np.array([[spec["u"], spec["v"], height / 2.0]]))[0]
        pose_spec = {"xyz": centre.tolist(), "rpy": [0.0, 0.0, yaw + spec["yaw"]]}
        if "box" in spec:
            shape = {"box": list(spec["box"])}
        else:
            shape = {"cylinder": {"radius": spec["cylinder"][0], "height": height}}
        objects.append(
            build_scene_object(SceneObjectSpec(name=f"obstacle_{i}", pose=pose_spec, **shape))
        )
    surface = Surface(
        name="surface",
        transform=transform,
        size=size,
        skim_edges=(),
        collect_goal=None,
        body=(),
        obstacles=tuple(o.name for o in objects),
        footprints={},
    )
    return surface, objects


def fcl_blocking(surface: Surface, objects: list[SceneObject], xy: np.ndarray) -> list[set[str]]:
    """Per node, the names of every obstacle its collision sphere touches (plain fcl)."""
    radius = float(np.hypot(*SPONGE)) / 2.0
    centres = surface.to_world(np.asarray(xy).reshape(-1, 2), radius + CLEARANCE_M)
    result = []
    for centre in centres:
        sphere = fcl.CollisionObject(fcl.Sphere(radius), fcl.Transform(centre))
        hits = set()
        for obj in objects:
            if fcl.collide(
                sphere, obj.collision_object(), fcl.CollisionRequest(), fcl.CollisionResult()
            ):
                hits.add(obj.name)
        result.append(hits)
    return result


def check_nodes(nodes: CoverageNodes, surface: Surface, objects: list[SceneObject]) -> None:
    """Valid nodes are free and in bounds; rejected nodes touch the obstacle that rejected them."""
    assert len(nodes.rejected) == len(nodes.rejected_by)
    for xy in (nodes.valid, nodes.rejected):
        assert xy.shape[1] == 2
        assert surface.contains(xy).all()
    assert all(hits == set() for hits in fcl_blocking(surface, objects, nodes.valid))
    for hits, name in zip(
        fcl_blocking(surface, objects, nodes.rejected), nodes.rejected_by, strict=True
    ):
        assert name in hits


obstacle = st.fixed_dictionaries(
    {"u": st.floats(0.0, 1.0), "v": st.floats(0.0, 1.0), "yaw": st.floats(-np.pi, np.pi)}
).flatmap(
    lambda base: st.one_of(
        st.tuples(st.floats(0.02, 0.2), st.floats(0.02, 0.2), st.floats(0.005, 0.2)).map(
            lambda box: {**base, "box": box}
        ),
        st.tuples(st.floats(0.01, 0.1), st.floats(0.005, 0.2)).map(
            lambda cyl: {**base, "cylinder": cyl}
        ),
    )
)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    size=st.tuples(st.floats(0.1, 0.8), st.floats(0.1, 0.6)),
    pose=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(0, 1), st.floats(-np.pi, np.pi)),
    obstacles=st.lists(obstacle, max_size=4),
    seed=st.integers(0, 2**16),
)
def test_every_strategy_keeps_valid_nodes_free_in_bounds_and_rejections_real(
    size, pose, obstacles, seed
):
    """On random surfaces with random obstacles, for GRID, RRT and KDE alike."""
    placed = [{**o, "u": o["u"] * size[0], "v": o["v"] * size[1]} for o in obstacles]
    surface, objects = make_surface(size, pose, placed)
    sphere = CollisionSphere(surface, objects, SPONGE)
    rng = np.random.default_rng(seed)
    particles = rng.random((100, 2)) * size
    options = PlannerSpec(rrt={"iterations": 150})
    for name in COVERAGE:
        nodes = cover(CoverageInput(surface, sphere, particles, options, rng), name)
        assert nodes.strategy == name
        check_nodes(nodes, surface, objects)


def test_cover_rejects_unknown_strategy_naming_the_valid_ones():
    surface, objects = make_surface((0.3, 0.2), (0, 0, 0, 0), [])
    inp = CoverageInput(
        surface,
        CollisionSphere(surface, objects, SPONGE),
        np.zeros((0, 2)),
        PlannerSpec(),
        np.random.default_rng(0),
    )
    with pytest.raises(InputError) as info:
        cover(inp, "auto")
    assert info.value.valid == ("grid", "rrt", "kde")
    assert "auto" in str(info.value)


def test_coverage_input_holds_a_read_only_copy_of_the_particles():
    surface, objects = make_surface((0.3, 0.2), (0, 0, 0, 0), [])
    particles = np.array([[0.1, 0.1], [0.2, 0.1]])
    inp = CoverageInput(
        surface,
        CollisionSphere(surface, objects, SPONGE),
        particles,
        PlannerSpec(),
        np.random.default_rng(0),
    )
    particles[0, 0] = 9.0
    assert inp.particles_xy[0, 0] == 0.1
    assert not inp.particles_xy.flags.writeable


def scenario_particles(task, surface: Surface, seed: int) -> np.ndarray:
    """Cluster particles as DESIGN §2.2 describes, drawn here with numpy (no medium package)."""
    spec = task.spec.media[0].particles
    rng = np.random.default_rng(seed)
    size = np.asarray(surface.size)
    margin = 2.0 * spec.sigma
    centres = []
    while len(centres) < spec.clusters:
        c = margin + rng.random(2) * (size - 2.0 * margin)
        if not surface.blocked(c)[0]:
            centres.append(c)
    points = []
    while len(points) < spec.count:
        if rng.random() < spec.uniform_fraction:
            p = rng.random(2) * size
        else:
            p = centres[rng.integers(len(centres))] + spec.sigma * rng.standard_normal(2)
        if surface.contains(p)[0] and not surface.blocked(p)[0]:
            points.append(p)
    return np.array(points)


@pytest.fixture(scope="module", params=["chopping_board", "table", "windshield"])
def scenario(request):
    task = load_task(TASKS / f"{request.param}.yaml")
    scene = build_scene(task)
    name = task.spec.surfaces[0].name
    surface = scene.surfaces[name]
    objects = scene.obstacles_of(name)
    sphere = CollisionSphere(surface, objects, task.spec.tools[0].area_of_effect)
    return request.param, task, surface, objects, sphere, scenario_particles(task, surface, 0)


@pytest.mark.parametrize("strategy", ["grid", "rrt", "kde"])
def test_shipped_scenarios_give_a_valid_node_set(scenario, strategy):
    """Each scenario x strategy: non-empty, free, in bounds; the heel rejects board nodes."""
    name, task, surface, objects, sphere, particles = scenario
    inp = CoverageInput(surface, sphere, particles, task.spec.planner, np.random.default_rng(0))
    nodes = cover(inp, strategy)
    assert len(nodes.valid) >= 10
    check_nodes(nodes, surface, objects)
    if name == "chopping_board":
        assert "bread_heel" in nodes.rejected_by
    if name == "windshield":
        assert len(nodes.rejected) == 0  # the car body never reaches above the pane


def test_a_turned_cylinders_bounding_box_holds_the_cylinder_not_just_its_facets():
    """The collision sphere's prefilter uses this box: a box of the 48 facets alone is up to
    r(1 − cos 3.75°) short where the rim lies between facet corners (found by hypothesis: a
    node whose sphere touched such a cylinder was kept)."""
    spec = SceneObjectSpec(
        name="glass",
        pose={"xyz": [0.1, -0.2, 0.3], "rpy": [0.3, -0.2, 0.0654]},  # 3.75° off a corner
        cylinder={"radius": 0.05, "height": 0.12},
    )
    glass = build_scene_object(spec)
    low, high = glass.aabb
    angles = np.linspace(0.0, 2.0 * np.pi, 7200, endpoint=False)
    rim = np.stack([0.05 * np.cos(angles), 0.05 * np.sin(angles), np.zeros_like(angles)], 1)
    points = np.vstack([rim + [0.0, 0.0, z] for z in (-0.06, 0.06)])
    world = points @ glass.transform[:3, :3].T + glass.transform[:3, 3]
    assert (world >= low - 1e-12).all() and (world <= high + 1e-12).all()
    np.testing.assert_allclose(low, world.min(axis=0), atol=1e-6)
    np.testing.assert_allclose(high, world.max(axis=0), atol=1e-6)
    facets_low = glass.vertices.min(axis=0)
    assert (facets_low > world.min(axis=0) + 1e-5).any()  # what the facets alone would miss
