"""The joint path before timing: segments back to back, long moves off the surface split."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.motion.joint_path import FREE_STEP, JointPathBuilder, straight_fill
from wipecli.timing import time_parameterize

V = np.array([1.0, 1.0])
A = np.array([2.0, 2.0])


def test_a_long_move_off_the_surface_is_split_into_short_steps_and_ends_where_asked():
    builder = JointPathBuilder(np.zeros(2))
    builder.add("transit", [np.array([1.0, -0.5])], action="collect")
    path = builder.build()
    steps = np.abs(np.diff(path.positions, axis=0))
    assert np.all(steps.max(axis=1) <= FREE_STEP + 1e-12)
    assert np.array_equal(path.positions[-1], [1.0, -0.5])
    along = path.positions[:, 0] * -0.5 - path.positions[:, 1] * 1.0
    assert np.allclose(along, 0.0)  # every point on the straight move
    assert [(s.kind, s.start, s.end) for s in path.segments] == [("transit", 0, len(path) - 1)]
    assert np.all(np.isnan(path.ref))


@pytest.mark.parametrize(
    ("move", "inside"),
    [(0.0, 0), (0.5 * FREE_STEP, 0), (FREE_STEP, 0), (1.01 * FREE_STEP, 1), (2 * FREE_STEP, 1),
     (10.5 * FREE_STEP, 10)],
)  # fmt: skip
def test_straight_fill_stores_the_points_strictly_between_in_equal_short_steps(move, inside):
    a = np.array([0.3, -1.0, 2.0])
    b = a + np.array([move, -0.5 * move, 0.25 * move])
    fill = straight_fill(a, b)
    assert fill.shape == (inside, 3)
    steps = np.diff(np.vstack([a, fill, b]), axis=0)
    assert np.all(np.abs(steps).max(axis=1) <= FREE_STEP + 1e-12)
    assert np.allclose(steps, steps[0])  # equal steps along the straight move


def test_contact_points_are_kept_as_given_with_their_references():
    builder = JointPathBuilder(np.zeros(2))
    builder.add("approach", [np.array([0.01, 0.0])])
    contact = [np.array([0.05, 0.0]), np.array([0.09, 0.0])]
    refs = [np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.5, 3.0])]
    builder.add("contact", contact, refs, action="absorb")
    path = builder.build()
    # the 4 cm touch-down onto the first contact point is split, and goes to the approach
    assert len(path) == 5
    approach, contact_segment = path.segments
    assert (approach.kind, approach.start, approach.end) == ("approach", 0, 2)
    np.testing.assert_allclose(path.positions[2], [0.03, 0.0])
    assert (contact_segment.kind, contact_segment.start, contact_segment.end) == ("contact", 3, 4)
    assert np.array_equal(path.ref[3:], refs) and np.isnan(path.ref[:3]).all()
    np.testing.assert_array_equal(path.positions[3:], contact)


def test_a_split_move_takes_the_time_the_limits_really_allow():
    """1 rad at 1 rad/s and 2 rad/s², from rest to rest: the trapezoid's 1.5 s.

    Stored as one step the same move would pass the divided-difference checks in
    about 1 s, its velocity jumping from 0 to 1 rad/s at the start.
    """
    builder = JointPathBuilder(np.zeros(2))
    builder.add("transit", [np.array([1.0, 0.0])])
    split = time_parameterize(builder.build().positions, V, A)
    assert split.duration == pytest.approx(1.5, rel=0.03)
    single = time_parameterize(np.array([[0.0, 0.0], [1.0, 0.0]]), V, A)
    assert single.duration < 1.1


def test_the_last_segment_is_replaced_in_place_and_the_first_cannot_be():
    builder = JointPathBuilder(np.zeros(2))
    builder.add("approach", [np.array([0.01, 0.0])])
    builder.add("contact", [np.array([0.05, 0.0])], [np.ones(3)])
    builder.add("retract", [np.array([0.05, 0.10])])
    builder.replace_last("retract", [np.array([0.09, 0.04])], action="collect")
    path = builder.build()
    retract = path.segments[-1]
    assert (retract.kind, retract.action, retract.end) == ("retract", "collect", len(path) - 1)
    assert retract.start == path.segments[-2].end + 1
    # the old retract's points are gone, the new one is split from the contact's end
    assert np.array_equal(path.positions[-1], [0.09, 0.04])
    assert np.all(np.abs(np.diff(path.positions[retract.start - 1 :], axis=0)) <= FREE_STEP + 1e-12)
    assert np.all(path.positions[:, 1] <= 0.04 + 1e-12)
    first = JointPathBuilder(np.zeros(2))
    first.add("transit", [np.array([0.1, 0.0])])
    with pytest.raises(ValueError):
        first.replace_last("transit", [np.array([0.2, 0.0])])
