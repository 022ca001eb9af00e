"""Task performance (Eq. 4-6) and Cartesian distance (Sec. 6)."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.medium import (
    NO_EDGE,
    SURFACE_EDGES,
    Particles,
    ParticleState,
    ToolSamples,
    absorb_performance,
    cartesian_distance,
    collect_performance,
    collected,
    skim_performance,
)

ON, ABSORBED, OFF = ParticleState.ON, ParticleState.ABSORBED, ParticleState.OFF


def particles(xy, state) -> Particles:
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return Particles(xy0=xy, xy=xy, state=state)


def test_absorb_performance_is_the_absorbed_fraction():
    medium = particles(np.zeros((4, 2)), [ABSORBED, ON, ABSORBED, ABSORBED])
    assert absorb_performance(medium) == 0.75


def test_collect_counts_on_particles_within_r_s_of_the_goal_boundary_included():
    goal = (0.125, 0.25)
    # (0.375, 0.5) from the goal is exactly 0.625 away
    xy = [(0.5, 0.75), (0.125, 0.25), (0.5, 0.7501), (0.2, 0.2), (0.1, 0.2)]
    state = [ON, ON, ON, ABSORBED, OFF]
    medium = particles(xy, state)
    assert collect_performance(medium, goal, 0.625) == pytest.approx(2 / 5)
    # the particles the picture draws as collected: on, and within r_s
    assert collected(medium, goal, 0.625).tolist() == [True, True, False, False, False]


def test_skim_counts_off_particles_overall_and_through_allowed_edges():
    medium = particles(np.zeros((5, 2)), [OFF, OFF, OFF, ON, ABSORBED])
    edges = [SURFACE_EDGES.index("-y"), SURFACE_EDGES.index("+x"), SURFACE_EDGES.index("-y")]
    result = skim_performance(medium, [*edges, NO_EDGE, NO_EDGE], ["-y", "-x"])
    assert result.performance == pytest.approx(3 / 5)
    assert result.performance_allowed_edges == pytest.approx(2 / 5)
    assert result.off_by_edge == {"+x": 1, "-x": 0, "+y": 0, "-y": 2}
    performance, allowed, by_edge = result  # the fields in their documented order
    assert performance == pytest.approx(3 / 5)
    assert allowed == pytest.approx(2 / 5)
    assert by_edge == {"+x": 1, "-x": 0, "+y": 0, "-y": 2}


def test_skim_rejects_unknown_edges_and_mismatched_records():
    medium = particles(np.zeros((2, 2)), [OFF, ON])
    with pytest.raises(ValueError, match="unknown surface edge"):
        skim_performance(medium, [0, NO_EDGE], ["front"])
    with pytest.raises(ValueError, match="exit_edges"):
        skim_performance(medium, [0], ["+x"])


def test_an_empty_medium_is_trivially_done():
    empty = particles(np.zeros((0, 2)), np.zeros(0, dtype=np.int8))
    assert absorb_performance(empty) == 1.0
    assert collect_performance(empty, (0.1, 0.1), 0.06) == 1.0
    result = skim_performance(empty, np.zeros(0, dtype=np.int8), ["-y"])
    assert result == (1.0, 1.0, {"+x": 0, "-x": 0, "+y": 0, "-y": 0})


def test_cartesian_distance_is_the_3d_path_length_while_in_contact():
    samples = ToolSamples(
        x=[0.0, 0.3, 0.3, 1.0, 1.0, 1.0],
        y=[0.0, 0.4, 0.4, 0.0, 0.0, 0.0],
        z=[0.0, 0.0, 0.0, 0.0, 0.0, 0.002],
        yaw=np.zeros(6),
        contact=[True, True, False, True, True, True],
    )
    # 0.5 for the first pair, nothing across the gap, 0.002 straight down at the end
    assert cartesian_distance(samples) == pytest.approx(0.502)
