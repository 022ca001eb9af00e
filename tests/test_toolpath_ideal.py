"""The ideal tool path (DESIGN §3): default yaw, kept yaw on short edges, branch waypoints."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from test_sdg_scenes import make_surface

from wipecli.medium import Particles
from wipecli.medium.contact import ToolSamples, apply_tool_path
from wipecli.outcome.replay import contact_flags, tool_samples
from wipecli.sdg.graph import Branch, make_sdg
from wipecli.toolpath.ideal import (
    PUSH_KEEP_RAD,
    branch_waypoints,
    branch_yaws,
    default_yaw,
    ideal_tool_path,
    tcp_rotations,
)
from wipecli.toolpath.path import Segment, ToolPath

SPONGE = (0.10, 0.07)


def _turning(first: np.ndarray, angle: float, length: float) -> np.ndarray:
    """Three waypoints: along ``first``, then turned by ``angle`` for ``length``."""
    d1 = np.asarray(first, dtype=float)
    d2 = np.array(
        [
            math.cos(angle) * d1[0] - math.sin(angle) * d1[1],
            math.sin(angle) * d1[0] + math.cos(angle) * d1[1],
        ]
    )
    start = np.array([0.2, 0.2])
    return np.array([start, start + 0.06 * d1, start + 0.06 * d1 + length * d2])


def test_first_edge_gets_the_default_yaw_with_tcp_y_along_the_motion():
    yaws = branch_yaws(np.array([[0.0, 0.0], [0.05, 0.0]]), 0.10, initial=1.0)
    assert yaws[0] == pytest.approx(default_yaw(np.array([1.0, 0.0]), 1.0))
    direction = np.array([math.cos(yaws[0] + math.pi / 2), math.sin(yaws[0] + math.pi / 2)])
    assert abs(direction @ (1.0, 0.0)) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("angle_deg", "length", "kept"),
    [(40.0, 0.06, True), (50.0, 0.06, False), (40.0, 0.15, False), (90.0, 0.06, False)],
)
def test_pushing_keeps_the_yaw_only_for_small_turns_on_short_edges(angle_deg, length, kept):
    """Below PUSH_KEEP_RAD on an edge shorter than the long side the pile is carried on unturned."""
    assert math.radians(40.0) < PUSH_KEEP_RAD < math.radians(50.0)
    points = _turning(np.array([1.0, 0.0]), math.radians(angle_deg), length)
    yaws = branch_yaws(points, SPONGE[0], 0.0)
    assert (yaws[1] == yaws[0]) == kept


@pytest.mark.parametrize("angle_deg", [45.0, 65.0, 90.0])
def test_absorbing_keeps_the_yaw_on_every_short_edge(angle_deg):
    """A sideways footprint still sweeps b > r_s wide; a turn in place absorbs nothing new."""
    points = _turning(np.array([0.0, 1.0]), math.radians(angle_deg), 0.06)
    assert branch_yaws(points, SPONGE[0], 0.0, keep_short=True)[1] == 0.0
    long_edge = _turning(np.array([0.0, 1.0]), math.radians(angle_deg), 0.15)
    turned = branch_yaws(long_edge, SPONGE[0], 0.0, keep_short=True)
    assert abs(turned[1]) == pytest.approx(math.radians(angle_deg))


def _tee():
    """A goal at the bottom, a through branch from the top and a side branch at 45°."""
    nodes = np.array(
        [
            [0.16, 0.34],  # 0 side leaf
            [0.23, 0.27],  # 1
            [0.30, 0.40],  # 2 through leaf
            [0.30, 0.30],  # 3
            [0.30, 0.20],  # 4 junction
            [0.30, 0.10],  # 5 goal
        ]
    )
    branches = [Branch((0, 1, 4)), Branch((2, 3, 4, 5), goal=5)]
    return nodes, branches


def test_a_branch_ending_at_a_junction_stops_half_the_short_side_before_it():
    nodes, branches = _tee()
    sdg = make_sdg("collect", nodes, ("coverage",) * 5 + ("goal",), branches)
    side = branch_waypoints(sdg, sdg.branches[0], SPONGE)
    last = nodes[4] - nodes[1]
    np.testing.assert_allclose(side[:-1], nodes[[0, 1]])
    np.testing.assert_allclose(side[-1], nodes[4] - last / np.linalg.norm(last) * SPONGE[1] / 2)
    # the branch that ends at its goal, and every absorb branch, run node to node
    np.testing.assert_allclose(branch_waypoints(sdg, sdg.branches[1], SPONGE), nodes[[2, 3, 4, 5]])
    tour = make_sdg("absorb", nodes, ("coverage",) * 6, [Branch((0, 1, 4))])
    np.testing.assert_allclose(branch_waypoints(tour, tour.branches[0], SPONGE), nodes[[0, 1, 4]])


def test_a_last_edge_shorter_than_half_the_short_side_is_not_swept_backwards():
    nodes = np.array([[0.2, 0.2], [0.2, 0.25], [0.2, 0.26], [0.2, 0.4]])
    sdg = make_sdg("skim", nodes, ("coverage",) * 3 + ("virtual_goal",), [Branch((0, 1, 2))])
    np.testing.assert_allclose(branch_waypoints(sdg, sdg.branches[0], SPONGE)[-1], nodes[1])


def test_the_pile_of_a_junction_branch_reaches_the_goal():
    """Replayed with the contact model, everything the side branch pushes ends at the goal."""
    surface, _ = make_surface((0.6, 0.6), [], collect_goal=(0.30, 0.10))
    nodes, branches = _tee()
    sdg = make_sdg("collect", nodes, ("coverage",) * 5 + ("goal",), branches)
    path = ideal_tool_path(sdg, surface, SPONGE, action="collect", medium="m")
    samples: ToolSamples = tool_samples(path, surface)
    # a band across the side branch's whole footprint width
    d = (nodes[1] - nodes[0]) / np.linalg.norm(nodes[1] - nodes[0])
    along, across = np.meshgrid(np.linspace(0.0, 1.0, 8), np.linspace(-0.045, 0.045, 7))
    crumbs = (
        nodes[0]
        + along.reshape(-1, 1) * (nodes[1] - nodes[0])
        + across.reshape(-1, 1) * np.array([-d[1], d[0]])
    )
    after, _ = apply_tool_path(
        Particles.from_positions(crumbs), samples, SPONGE, "push", surface.size
    )
    r_s = math.hypot(*SPONGE) / 2
    assert np.all(np.linalg.norm(after.xy - nodes[5], axis=1) <= r_s)


def test_a_tool_already_down_may_keep_its_yaw_on_a_short_first_edge():
    """Absorbing after touching down at an alternative yaw: no turn back to the default."""
    points = np.array([[0.0, 0.0], [0.06, 0.0], [0.12, 0.0]])
    assert branch_yaws(points, SPONGE[0], 0.7, keep_short=True, first_default=False) == [0.7, 0.7]
    down = branch_yaws(points, SPONGE[0], 0.7, keep_short=True)
    assert down[0] == pytest.approx(default_yaw(np.array([1.0, 0.0]), 0.7))


def test_the_replay_sweeps_onto_the_surface_from_beyond_its_reach():
    """Two samples on the plane, pushing: one 30 cm beyond the +x edge, one over the
    surface. Only the second is flagged in contact (beyond r_s no footprint touches the
    surface), but the move between them sweeps the surface all the same, as on DESIGN
    §3's unbounded plane: ending the replay at the reach would leave these crumbs alone."""
    surface, _ = make_surface((0.4, 0.3), [])
    surface = dataclasses.replace(surface, reach=math.hypot(*SPONGE) / 2)
    down = np.diag([1.0, -1.0, -1.0])  # TCP +z into the surface, +x along the surface's
    path = ToolPath(
        np.array([[0.7, 0.15, 0.0], [0.2, 0.15, 0.0]]),
        np.array([down, down]),
        np.full((2, 3), np.nan),
        (Segment("contact", 0, 1, "skim", "m", "s"),),
    )
    assert contact_flags(path, [surface]).tolist() == [False, True]
    samples = tool_samples(path, surface)
    assert samples.contact.tolist() == [True, True]
    crumbs = Particles.from_positions(np.array([[0.38, 0.15], [0.3, 0.16]]))
    after, _ = apply_tool_path(crumbs, samples, SPONGE, "push", surface.size)
    assert np.all(after.xy[:, 0] < 0.2)  # both carried along to the end pose's face


def test_tcp_rotations_face_into_a_tilted_surface_with_x_at_each_yaw(root):
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    task = load_task(root / "tasks" / "windshield.yaml")
    surface = next(iter(build_scene(task).surfaces.values()))
    frame = surface.transform[:3, :3]
    yaws = np.linspace(-7.0, 7.0, 29)
    rotations = tcp_rotations(surface, yaws)
    assert rotations.shape == (29, 3, 3)
    for yaw, r in zip(yaws, rotations, strict=True):
        assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
        assert np.allclose(r[:, 2], -frame[:, 2])  # +z into the surface
        assert np.allclose(frame.T @ r[:, 0], [math.cos(yaw), math.sin(yaw), 0.0])
    assert tcp_rotations(surface, np.array([])).shape == (0, 3, 3)
