"""The contact model of DESIGN §3: contact test, sub-steps, absorb and push."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.medium import (
    CONTACT_ANGLE_RAD,
    CONTACT_DISTANCE_M,
    NO_EDGE,
    SURFACE_EDGES,
    Particles,
    ParticleState,
    ToolSamples,
    apply_tool_path,
    footprint_yaw,
    in_contact,
)
from wipecli.medium.footprint import exit_edges, interpolate_substeps, wrap_angle

FOOT = (0.10, 0.06)  # a along TCP +x, b along TCP +y [m]
SIZE = (1.0, 1.0)


def path(*poses: tuple[float, float, float], contact=True) -> ToolSamples:
    """Samples at the given (x, y, yaw) poses, all in contact unless told otherwise."""
    x, y, yaw = (np.array(v, dtype=float) for v in zip(*poses, strict=True))
    flags = np.broadcast_to(np.asarray(contact, dtype=bool), x.shape)
    return ToolSamples(x=x, y=y, yaw=yaw, contact=flags)


def medium(*points: tuple[float, float]) -> Particles:
    return Particles.from_positions(np.array(points, dtype=float).reshape(-1, 2))


def to_footprint(xy: np.ndarray, cx: float, cy: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    r = xy - (cx, cy)
    return np.column_stack((c * r[:, 0] + s * r[:, 1], -s * r[:, 0] + c * r[:, 1]))


def from_footprint(local: np.ndarray, cx: float, cy: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack(
        (cx + c * local[:, 0] - s * local[:, 1], cy + s * local[:, 0] + c * local[:, 1])
    )


# --- contact test -------------------------------------------------------------------------


def test_in_contact_uses_distance_and_tilt_bounds():
    """Contact iff |z| <= 5 mm and TCP +z within 15 degrees of -normal."""
    down = (0.0, 0.0, -1.0)
    tilt = 0.999 * CONTACT_ANGLE_RAD
    over = 1.001 * CONTACT_ANGLE_RAD
    positions = [
        (0.1, 0.2, 0.0),
        (0.1, 0.2, -0.0049),
        (0.1, 0.2, 0.0051),
        (0.1, 0.2, 0.0),
        (0.1, 0.2, 0.0),
        (0.1, 0.2, 0.0),
    ]
    axes = [
        down,
        down,
        down,
        (math.sin(tilt), 0.0, -math.cos(tilt)),
        (0.0, math.sin(over), -math.cos(over)),
        (0.0, 0.0, 1.0),
    ]
    assert in_contact(positions, axes).tolist() == [True, True, False, True, False, False]
    assert CONTACT_DISTANCE_M == 0.005


def test_contact_ends_at_the_surface_reach_beyond_its_bounds():
    """On the plane and facing it, the TCP touches the surface only within its reach of
    the rectangle: a far surface whose plane passes through the hand is not touched."""
    reach = 0.06
    positions = [
        (0.5, 0.5, 0.0),  # inside
        (1.0 + 0.99 * reach, 0.5, 0.0),  # just within reach beside an edge
        (1.0 + 1.01 * reach, 0.5, 0.0),
        (-0.04, -0.04, 0.0),  # beside a corner: 5.7 cm from it
        (-0.05, -0.05, 0.0),  # 7.1 cm from it
        (3.0, 2.0, 0.0),  # across the room
    ]
    down = [(0.0, 0.0, -1.0)] * len(positions)
    touching = in_contact(positions, down, SIZE, reach).tolist()
    assert touching == [True, True, False, True, False, False]
    assert in_contact(positions, down).all()  # the unbounded plane of DESIGN §3


def test_footprint_yaw_is_the_projected_tcp_x_angle():
    yaw = footprint_yaw([(math.cos(0.7), math.sin(0.7), 0.3), (0.0, -2.0, 0.1)])
    np.testing.assert_allclose(yaw, [0.7, -math.pi / 2])


def test_samples_from_tcp_poses_take_contact_and_yaw_from_geometry():
    flip = np.diag([1.0, -1.0, -1.0])  # TCP +z points into the surface
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    samples = ToolSamples.from_tcp_poses(
        [(0.1, 0.1, 0.0), (0.2, 0.1, 0.02)], [turn @ flip, turn @ flip]
    )
    assert samples.contact.tolist() == [True, False]
    np.testing.assert_allclose(samples.yaw, [math.pi / 2, math.pi / 2])
    np.testing.assert_allclose(samples.z, [0.0, 0.02])


# --- sub-steps ----------------------------------------------------------------------------


def test_substeps_are_equal_and_no_longer_than_a_quarter_of_the_short_side():
    steps = interpolate_substeps(
        np.array([0.2, 0.3]), np.array([0.5, 0.5]), np.zeros(2), np.ones(2, bool), 0.06
    )
    assert len(steps) == math.ceil(0.1 / 0.015) == 7
    np.testing.assert_allclose(np.diff(np.concatenate(([0.2], steps.x))), 0.1 / 7)
    assert steps.x[-1] == pytest.approx(0.3)


def test_zero_length_move_is_one_substep_at_the_end_pose():
    steps = interpolate_substeps(
        np.array([0.2, 0.2]), np.array([0.5, 0.5]), np.array([0.0, 1.0]), np.ones(2, bool), 0.06
    )
    assert len(steps) == 1
    assert (steps.x[0], steps.yaw[0], steps.dx[0]) == (0.2, 1.0, 0.0)


def test_yaw_interpolates_the_short_way():
    """179 deg -> -179 deg turns through 180 deg, not through 0."""
    start, end = math.radians(179.0), math.radians(-179.0)
    steps = interpolate_substeps(
        np.array([0.0, 0.1]), np.array([0.0, 0.0]), np.array([start, end]), np.ones(2, bool), 0.02
    )
    assert len(steps) == 20
    assert np.all(np.abs(wrap_angle(steps.yaw)) >= math.radians(179.0) - 1e-12)
    assert wrap_angle(steps.yaw[-1]) == pytest.approx(end)


def test_short_way_yaw_leaves_a_particle_beside_a_thin_footprint_alone():
    """A long thin footprint turning the long way (through 90 deg) would sweep this particle."""
    thin = (0.3, 0.02)
    samples = path((0.5, 0.5, math.radians(179.0)), (0.6, 0.5, math.radians(-179.0)))
    after, _ = apply_tool_path(medium((0.55, 0.6)), samples, thin, "absorb", SIZE)
    assert after.count(ParticleState.ON) == 1
    # Control: a turn from 179 deg to -7 deg (short way: +174 deg, through 270) sweeps it.
    long_way = path((0.5, 0.5, math.radians(179.0)), (0.6, 0.5, math.radians(-7.0)))
    after, _ = apply_tool_path(medium((0.55, 0.6)), long_way, thin, "absorb", SIZE)
    assert after.count(ParticleState.ABSORBED) == 1


# --- absorb -------------------------------------------------------------------------------


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.1])
def test_footprint_absorbs_exactly_the_particles_inside_boundary_included(yaw):
    a, b = FOOT
    inside = [(0.0, 0.0), (a / 2, 0.0), (0.0, -b / 2), (-a / 2, b / 2), (0.02, 0.01)]
    outside = [(a / 2 + 1e-6, 0.0), (0.0, b / 2 + 1e-6), (-a / 2 - 1e-6, -b / 2), (0.2, 0.0)]
    local = np.array(inside + outside)
    particles = Particles.from_positions(from_footprint(local, 0.5, 0.4, yaw))
    after, _ = apply_tool_path(particles, path((0.5, 0.4, yaw)), FOOT, "absorb", SIZE)
    expected = [ParticleState.ABSORBED] * len(inside) + [ParticleState.ON] * len(outside)
    assert after.state.tolist() == expected
    np.testing.assert_array_equal(after.xy, particles.xy)


def test_long_single_move_absorbs_the_whole_corridor():
    """Samples 0.5 m apart: every particle in the swept corridor is absorbed, none beside it."""
    xs = np.linspace(0.15, 0.75, 61)
    corridor = [(x, y) for x in xs for y in (0.47, 0.5, 0.53)]
    beside = [(0.4, 0.531), (0.4, 0.469), (0.751, 0.5), (0.149, 0.5)]
    samples = path((0.2, 0.5, 0.0), (0.7, 0.5, 0.0))
    after, record = apply_tool_path(medium(*corridor, *beside), samples, FOOT, "absorb", SIZE)
    assert record.substeps == math.ceil(0.5 / 0.015)
    assert after.count(ParticleState.ABSORBED) == len(corridor)
    assert after.state[-len(beside) :].tolist() == [ParticleState.ON] * len(beside)


def test_non_contact_samples_affect_nothing():
    particles = medium((0.3, 0.5), (0.5, 0.5), (0.7, 0.5))
    poses = ((0.3, 0.5, 0.0), (0.5, 0.5, 0.0), (0.7, 0.5, 0.0))
    for effect in ("absorb", "push"):
        after, record = apply_tool_path(particles, path(*poses, contact=False), FOOT, effect, SIZE)
        assert record.substeps == 0
        np.testing.assert_array_equal(after.state, particles.state)
        np.testing.assert_array_equal(after.xy, particles.xy)


def test_no_interpolation_across_a_sample_out_of_contact():
    """Runs [0] and [2] absorb at their first samples; the gap between them is untouched."""
    particles = medium((0.3, 0.5), (0.5, 0.5), (0.7, 0.5))
    samples = path((0.3, 0.5, 0.0), (0.5, 0.8, 0.0), (0.7, 0.5, 0.0), contact=[True, False, True])
    after, _ = apply_tool_path(particles, samples, FOOT, "absorb", SIZE)
    assert after.state.tolist() == [1, 0, 1]


def test_only_on_particles_are_affected():
    particles = medium((0.4, 0.5), (0.4, 0.5)).with_updates(state=[ParticleState.ABSORBED, 0])
    after, _ = apply_tool_path(
        particles, path((0.3, 0.5, 0.0), (0.5, 0.5, 0.0)), FOOT, "push", SIZE
    )
    assert after.xy[0].tolist() == [0.4, 0.5]
    assert after.xy[1].tolist() == pytest.approx([0.55, 0.5])


def test_absorbing_leaves_off_and_absorbed_particles_as_they_are():
    """Only ON particles under the footprint are absorbed; OFF and ABSORBED ones keep their
    state (an OFF one is not absorbed back) and their place."""
    states = [ParticleState.OFF, ParticleState.ABSORBED, ParticleState.ON, ParticleState.OFF]
    particles = medium((0.4, 0.5), (0.42, 0.51), (0.41, 0.49), (0.45, 0.5)).with_updates(
        state=states
    )
    for samples in (path((0.4, 0.5, 0.0)), path((0.3, 0.5, 0.0), (0.5, 0.5, 0.0))):
        after, record = apply_tool_path(
            particles, samples, FOOT, "absorb", SIZE, prior_exit_edges=[0, NO_EDGE, NO_EDGE, 2]
        )
        assert after.state.tolist() == [
            ParticleState.OFF,
            ParticleState.ABSORBED,
            ParticleState.ABSORBED,
            ParticleState.OFF,
        ]
        np.testing.assert_array_equal(after.xy, particles.xy)
        assert record.exit_edges.tolist() == [0, NO_EDGE, NO_EDGE, 2]


# --- push ---------------------------------------------------------------------------------


def test_push_moves_particles_to_the_leading_edge():
    ahead = [(0.36, 0.5), (0.4, 0.52), (0.45, 0.47), (0.32, 0.5)]
    untouched = [(0.2, 0.5), (0.4, 0.54), (0.6, 0.5)]
    samples = path((0.3, 0.5, 0.0), (0.5, 0.5, 0.0))
    after, _ = apply_tool_path(medium(*ahead, *untouched), samples, FOOT, "push", SIZE)
    np.testing.assert_allclose(after.xy[:4, 0], 0.55)
    np.testing.assert_allclose(after.xy[:4, 1], [0.5, 0.52, 0.47, 0.5])
    np.testing.assert_array_equal(after.xy[4:], untouched)
    assert after.count(ParticleState.ON) == 7


def test_push_along_a_turned_footprint_carries_particles_on_its_side_edges():
    """Moving along TCP +y (long side leading): particles on the side edges ride along too."""
    yaw = 0.4
    heading = yaw + math.pi / 2
    start, length = np.array([0.3, 0.3]), 0.3
    end = start + length * np.array([math.cos(heading), math.sin(heading)])
    a, b = FOOT
    local = np.array([(0.0, b / 2 + 0.01), (a / 2, b / 2 + 0.05), (-a / 2, 0.1), (0.01, 0.2)])
    particles = Particles.from_positions(from_footprint(local, *start, yaw))
    samples = path((*start, yaw), (*end, yaw))
    after, _ = apply_tool_path(particles, samples, FOOT, "push", SIZE)
    final = to_footprint(after.xy, *end, yaw)
    np.testing.assert_allclose(final[:, 1], b / 2, atol=1e-12)
    np.testing.assert_allclose(final[:, 0], local[:, 0], atol=1e-12)


@pytest.mark.parametrize(
    ("start", "end", "particle", "edge"),
    [
        ((0.5, 0.5), (0.98, 0.5), (0.7, 0.5), "+x"),
        ((0.5, 0.5), (0.02, 0.5), (0.3, 0.51), "-x"),
        ((0.5, 0.5), (0.5, 0.99), (0.49, 0.7), "+y"),
        ((0.5, 0.5), (0.5, 0.01), (0.5, 0.3), "-y"),
    ],
)
def test_particles_pushed_over_an_edge_become_off_with_that_edge(start, end, particle, edge):
    yaw = math.atan2(end[1] - start[1], end[0] - start[0])
    samples = path((*start, yaw), (*end, yaw))
    after, record = apply_tool_path(medium(particle, (0.1, 0.9)), samples, FOOT, "push", SIZE)
    assert after.state.tolist() == [ParticleState.OFF, ParticleState.ON]
    assert record.exit_edges.tolist() == [SURFACE_EDGES.index(edge), NO_EDGE]
    x, y = after.xy[0]
    assert not (0.0 <= x <= 1.0 and 0.0 <= y <= 1.0)


def test_exit_edge_is_the_first_boundary_line_crossed():
    start = np.array([[0.99, 0.02], [0.98, 0.01], [0.01, 0.5]])
    end = start + np.array([[0.05, -0.05], [0.05, -0.05], [-0.02, 0.0]])
    codes = exit_edges(start, end, SIZE)
    assert [SURFACE_EDGES[c] for c in codes] == ["+x", "-y", "-x"]


def test_a_particle_on_the_surface_boundary_stays_on():
    """Eq. 6 counts a particle off only strictly beyond the boundary."""
    samples = path((0.9, 0.5, 0.0), (0.95, 0.5, 0.0))
    after, _ = apply_tool_path(medium((0.96, 0.5)), samples, FOOT, "push", SIZE)
    assert after.state.tolist() == [ParticleState.ON]
    assert after.xy[0, 0] == pytest.approx(1.0)


def test_a_turn_in_place_pushes_nothing():
    particles = medium((0.5, 0.5), (0.53, 0.52), (0.46, 0.49))
    turn = path((0.5, 0.5, 0.0), (0.5, 0.5, 1.2), (0.5, 0.5, 2.5))
    creep = path((0.5, 0.5, 0.0), (0.5 + 5e-5, 0.5, 0.0), (0.5 + 9e-5, 0.5, 1.0))
    for samples in (turn, creep):
        after, _ = apply_tool_path(particles, samples, FOOT, "push", SIZE)
        np.testing.assert_array_equal(after.xy, particles.xy)


def test_prior_exit_edges_are_kept():
    particles = medium((0.5, 0.5), (1.2, 0.5)).with_updates(state=[0, ParticleState.OFF])
    _, record = apply_tool_path(
        particles, path((0.2, 0.2, 0.0)), FOOT, "push", SIZE, prior_exit_edges=[NO_EDGE, 0]
    )
    assert record.exit_edges.tolist() == [NO_EDGE, 0]


def test_bad_effect_and_footprint_are_rejected():
    with pytest.raises(ValueError, match="unknown effect 'wipe'"):
        apply_tool_path(medium((0.5, 0.5)), path((0.5, 0.5, 0.0)), FOOT, "wipe", SIZE)
    with pytest.raises(ValueError, match="footprint"):
        apply_tool_path(medium((0.5, 0.5)), path((0.5, 0.5, 0.0)), (0.1, 0.0), "push", SIZE)


# --- properties ---------------------------------------------------------------------------

sweeps = st.fixed_dictionaries(
    {
        "a": st.floats(0.02, 0.15),
        "b": st.floats(0.02, 0.15),
        "yaw": st.floats(-math.pi, math.pi),
        "heading": st.floats(-math.pi, math.pi),
        "x0": st.floats(0.1, 0.9),
        "y0": st.floats(0.1, 0.9),
        "length": st.floats(0.001, 0.6),
        "seed": st.integers(0, 2**32 - 1),
    }
)


def random_medium(seed: int, count: int = 300) -> Particles:
    return Particles.from_positions(np.random.default_rng(seed).random((count, 2)))


@settings(max_examples=60, deadline=None)
@given(sweeps)
def test_push_sweep_invariants(sweep):
    """After a straight push sweep no ON particle is strictly inside the final footprint,
    N is conserved, ON particles stay on the surface and OFF ones lie beyond their edge."""
    start = np.array([sweep["x0"], sweep["y0"]])
    end = start + sweep["length"] * np.array(
        [math.cos(sweep["heading"]), math.sin(sweep["heading"])]
    )
    particles = random_medium(sweep["seed"])
    samples = path((*start, sweep["yaw"]), (*end, sweep["yaw"]))
    after, record = apply_tool_path(particles, samples, (sweep["a"], sweep["b"]), "push", SIZE)
    assert len(after) == len(particles)
    assert sum(after.count(s) for s in ParticleState) == len(particles)
    assert after.count(ParticleState.ABSORBED) == 0
    on = after.state == ParticleState.ON
    local = to_footprint(after.xy[on], *end, sweep["yaw"])
    strictly = (np.abs(local[:, 0]) < sweep["a"] / 2 - 1e-9) & (
        np.abs(local[:, 1]) < sweep["b"] / 2 - 1e-9
    )
    assert not strictly.any()
    assert np.all((after.xy[on] >= 0.0) & (after.xy[on] <= 1.0))
    off = np.flatnonzero(after.state == ParticleState.OFF)
    assert np.all(record.exit_edges[off] != NO_EDGE)
    assert np.all(record.exit_edges[on] == NO_EDGE)
    for i in off:
        x, y = after.xy[i]
        edge = SURFACE_EDGES[record.exit_edges[i]]
        assert {"+x": x > 1.0, "-x": x < 0.0, "+y": y > 1.0, "-y": y < 0.0}[edge]


@settings(max_examples=60, deadline=None)
@given(sweeps, st.floats(0.0, 1.0), st.booleans())
def test_absorb_covers_the_swept_corridor_and_grows_with_length(sweep, shorter, along_y):
    """Moving along a footprint axis, the absorbed set is the swept corridor, so it only grows."""
    a, b, yaw = sweep["a"], sweep["b"], sweep["yaw"]
    heading = yaw + (math.pi / 2 if along_y else 0.0)
    unit = np.array([math.cos(heading), math.sin(heading)])
    start = np.array([sweep["x0"], sweep["y0"]])
    particles = random_medium(sweep["seed"])
    absorbed = []
    for length in (shorter * sweep["length"], sweep["length"]):
        samples = path((*start, yaw), (*(start + length * unit), yaw))
        after, _ = apply_tool_path(particles, samples, (a, b), "absorb", SIZE)
        hit = after.state == ParticleState.ABSORBED
        local = to_footprint(particles.xy, *start, yaw)
        along, across = (local[:, 1], local[:, 0]) if along_y else (local[:, 0], local[:, 1])
        lead, side = (b / 2, a / 2) if along_y else (a / 2, b / 2)
        clearly_in = (np.abs(across) < side - 1e-9) & (along > -lead + 1e-9)
        clearly_in &= along < length + lead - 1e-9
        clearly_out = (np.abs(across) > side + 1e-9) | (along < -lead - 1e-9)
        clearly_out |= along > length + lead + 1e-9
        assert np.all(hit[clearly_in])
        assert not np.any(hit[clearly_out])
        absorbed.append(hit)
    assert np.all(absorbed[1][absorbed[0]])
