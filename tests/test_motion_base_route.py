"""Routes for the base around floor footprints: hulls, clearance, the visibility graph."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.motion.base_route import (
    OUTER_DIRECTIONS,
    WAYPOINT_MARGIN_M,
    RouteMap,
    clearance,
    floor_footprints,
    footprint,
)

ROOT = Path(__file__).resolve().parents[1]
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_a_footprint_is_the_counter_clockwise_hull_with_outward_normals():
    inside = np.array([[0.5, 0.5], [0.2, 0.7]])
    f = footprint("box", np.vstack([SQUARE[::-1], inside]))
    assert len(f.vertices) == 4
    area = 0.5 * np.sum(
        f.vertices[:, 0] * np.roll(f.vertices[:, 1], -1)
        - np.roll(f.vertices[:, 0], -1) * f.vertices[:, 1]
    )
    assert math.isclose(area, 1.0)  # positive: counter-clockwise
    centre = f.vertices.mean(axis=0)
    mid = 0.5 * (f.vertices + np.roll(f.vertices, -1, axis=0))
    assert np.all(np.sum((mid - centre) * f.normals, axis=1) > 0.0)


def test_clearance_is_the_distance_beside_an_edge_and_negative_inside():
    f = footprint("box", SQUARE)
    got = f.clearance(np.array([[1.3, 0.5], [0.5, -0.2], [0.5, 0.5], [0.9, 0.5]]))
    assert np.allclose(got, [0.3, 0.2, -0.5, -0.1])


def test_a_grown_corner_keeps_the_distance_from_both_edges():
    f = footprint("box", SQUARE)
    corners = f.corners(0.25)
    assert np.allclose(f.clearance(corners), 0.25)
    assert {tuple(c) for c in np.round(corners, 9)} == {
        (-0.25, -0.25), (1.25, -0.25), (1.25, 1.25), (-0.25, 1.25)
    }  # fmt: skip


def test_an_object_seen_edge_on_is_still_a_polygon():
    f = footprint("plate", np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]]))
    assert len(f.vertices) == 4
    assert np.all(f.clearance(np.array([[0.5, 0.0]])) < 0.0)
    assert np.all(f.clearance(np.array([[0.5, 0.1]])) > 0.09)


def test_every_scene_object_is_a_footprint_even_a_rug(tmp_path):
    from conftest import TASKS

    from wipecli.scene import build_scene
    from wipecli.task import load_task

    text = (TASKS / "chopping_board.yaml").read_text().replace("../meshes/", f"{ROOT}/meshes/")
    rug = "  - {name: rug, box: [1.0, 0.6, 0.01], pose: {xyz: [-0.8, 0.0, 0.005]}}\n"
    task = tmp_path / "rug.yaml"
    task.write_text(text.replace("scene:\n", "scene:\n" + rug))
    scene = build_scene(load_task(task))
    footprints = floor_footprints(scene.objects.values())
    assert {f.name for f in footprints} == set(scene.objects)  # the rug too: wheels touch it
    table = next(f for f in footprints if f.name == "table")
    assert np.allclose(np.sort(table.vertices[:, 0]), [0.55, 0.55, 1.35, 1.35])


def test_a_sharp_corner_gets_a_waypoint_off_each_edge():
    wedge = footprint("wedge", np.array([[0.0, 0.0], [2.0, 0.2], [2.0, -0.2]]))
    corners = wedge.corners(0.3)
    assert len(corners) == 4  # two mitred corners, the 11° tip bevelled
    assert np.allclose(wedge.clearance(corners), 0.3)
    assert np.all(np.linalg.norm(corners - [0.0, 0.0], axis=1).min() < 0.31)


def test_a_point_or_a_many_cornered_object_is_a_small_polygon_around_it():
    point = footprint("pin", np.array([[1.0, 2.0], [1.0, 2.0]]))
    assert len(point.vertices) == 4
    assert point.clearance(np.array([[1.0, 2.0]]))[0] < 0.0
    assert point.clearance(np.array([[1.0, 50.0]]))[0] > 47.0  # no endless wall
    angles = np.linspace(0.0, 2.0 * np.pi, 48, endpoint=False)
    rim = 0.25 * np.column_stack([np.cos(angles), np.sin(angles)])
    stool = footprint("stool", rim)
    assert len(stool.vertices) == OUTER_DIRECTIONS
    gaps = stool.clearance(rim)
    assert np.all(gaps <= 1e-8) and np.all(gaps >= -0.021)  # around the rim, within 2 cm


def test_a_footprint_inside_another_is_left_out_and_legs_are_checked_once(monkeypatch):
    table = footprint("table", SQUARE)
    board = footprint("board", 0.5 + 0.2 * (SQUARE - 0.5))
    routes = RouteMap([table, board], radius=0.3, speed=0.5)
    assert [f.name for f in routes.footprints] == ["table"]
    checked = []
    leg_clear = routes.leg_clear
    monkeypatch.setattr(routes, "leg_clear", lambda a, b: checked.append(1) or leg_clear(a, b))
    start, goal = np.array([-1.0, 0.5]), np.array([2.0, 0.5])
    first = routes.shortest(start, goal)
    once = len(checked)
    assert first is not None and routes.shortest(start + [0.0, 0.1], goal) is not None
    # the second search checks only the legs out of its start and into its goal
    assert len(checked) - once <= 2 * (len(routes.waypoints) + 1)
    assert len(checked) - once < once


def test_the_route_around_a_box_runs_corner_to_corner_and_keeps_clear():
    routes = RouteMap([footprint("box", SQUARE)], radius=0.3, speed=0.5)
    start, goal = np.array([-1.0, 0.5]), np.array([2.0, 0.5])
    assert not routes.leg_clear(start, goal)
    route = routes.shortest(start, goal)
    assert route is not None and route[0] == 0 and route[-1] == 1
    points = routes.points(start, goal, route)
    assert len(points) == 4  # start, two corners on one side, goal
    grown = 0.3 + WAYPOINT_MARGIN_M
    assert np.allclose(clearance(routes.footprints, points[1:-1]), grown)
    for a, b in zip(points[:-1], points[1:], strict=True):
        assert routes.leg_clear(a, b)
    # leaving the first leg out, the route goes another way
    again = routes.shortest(start, goal, {(route[0], route[1]), (route[1], route[0])})
    assert again is not None and again[1] != route[1]


def test_a_leg_may_start_as_close_as_its_start_but_get_no_closer():
    routes = RouteMap([footprint("box", SQUARE)], radius=0.3, speed=0.5)
    close = np.array([1.1, 0.5])  # 0.1 m from the box, closer than the radius
    assert routes.leg_clear(close, np.array([2.0, 0.5]))  # moving away
    assert not routes.leg_clear(close, np.array([1.05, 2.0]))  # closer on the way
    assert routes.leg_clear(close, np.array([1.1, 2.0]))  # along the edge, as close


def test_no_route_when_the_goal_is_walled_in():
    walls = [
        footprint("w1", np.array([[-2.0, 1.0], [2.0, 1.0], [2.0, 1.1], [-2.0, 1.1]])),
        footprint("w2", np.array([[-2.0, -1.1], [2.0, -1.1], [2.0, -1.0], [-2.0, -1.0]])),
        footprint("w3", np.array([[1.0, -2.0], [1.1, -2.0], [1.1, 2.0], [1.0, 2.0]])),
        footprint("w4", np.array([[-1.1, -2.0], [-1.0, -2.0], [-1.0, 2.0], [-1.1, 2.0]])),
    ]
    routes = RouteMap(walls, radius=0.3, speed=0.5)
    assert routes.shortest(np.array([0.0, 0.0]), np.array([3.0, 0.0])) is None


@settings(max_examples=40, deadline=None)
@given(
    boxes=st.lists(
        st.tuples(
            st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(0.1, 1.0), st.floats(0.1, 1.0)
        ),
        min_size=1,
        max_size=4,
    ),
    start=st.tuples(st.floats(-4.0, 4.0), st.floats(-4.0, 4.0)),
    goal=st.tuples(st.floats(-4.0, 4.0), st.floats(-4.0, 4.0)),
)
def test_every_leg_keeps_from_each_obstacle_the_radius_or_its_ends_distance(boxes, start, goal):
    footprints = [
        footprint(f"b{i}", np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]]))
        for i, (x, y, w, h) in enumerate(boxes)
    ]
    routes = RouteMap(footprints, radius=0.3, speed=0.5)
    start, goal = np.array(start), np.array(goal)
    route = routes.shortest(start, goal)
    if route is None:
        return
    points = routes.points(start, goal, route)
    assert np.allclose(points[0], start) and np.allclose(points[-1], goal)
    # a footprint the map leaves out lies within one it keeps
    for f in footprints:
        assert any(np.all(k.clearance(f.vertices) <= 1e-9) for k in routes.footprints)
    for a, b in zip(points[:-1], points[1:], strict=True):
        n = int(np.ceil(np.linalg.norm(b - a) / 0.005)) + 2
        samples = a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]
        for f in routes.footprints:
            gaps = f.clearance(samples)
            ends = min(float(gaps[0]), float(gaps[-1]))
            # sampled four times as densely as the route map: within what a 2 cm step hides
            assert np.all(gaps >= max(0.0, min(0.3, ends)) - 0.01)


def test_a_door_a_little_wider_than_the_base_is_used_when_the_way_round_is_long():
    """A 6 m wall with a 0.62 m door (4 cm to spare each side of a 0.27 m radius): the
    wide waypoints leave no way through it (only round the wall, 7.7 m), the narrow ones
    do, at a small cost."""
    wall = [
        footprint("left", np.array([[-0.05, -3.0], [0.05, -3.0], [0.05, -0.31], [-0.05, -0.31]])),
        footprint("right", np.array([[-0.05, 0.31], [0.05, 0.31], [0.05, 3.0], [-0.05, 3.0]])),
    ]
    routes = RouteMap(wall, radius=0.27, speed=0.5)
    start, goal = np.array([-1.0, 1.0]), np.array([1.0, -1.0])  # no straight way through
    route = routes.shortest(start, goal)
    points = routes.points(start, goal, route)
    assert any(routes._penalty[k] > 0.0 for k in route)  # by a narrow waypoint
    crossing = np.flatnonzero(np.diff(np.sign(points[:, 0])))[0]
    a, b = points[crossing], points[crossing + 1]
    assert abs(a[1] + (b[1] - a[1]) * (-a[0]) / (b[0] - a[0])) < 0.31  # through the door
    length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    assert length < 3.5
    # a door the base does not fit through is not taken
    tight = [footprint(f.name, f.vertices * [1.0, 0.85]) for f in wall]  # 0.53 m
    tight_routes = RouteMap(tight, radius=0.27, speed=0.5)
    # and footprints far from every other get no narrow waypoints
    assert len(RouteMap([footprint("box", SQUARE)], 0.27, 0.5).waypoints) == 4
    around = tight_routes.points(start, goal, tight_routes.shortest(start, goal))
    assert np.max(np.abs(around[:, 1])) > 2.5
