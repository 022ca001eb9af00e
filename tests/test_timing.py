"""Stage 8 timing: limits of the divided differences, rest at the ends, near-optimal time."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.timing import (
    LimitKind,
    TimedPath,
    TimingError,
    TimingMethod,
    check_limits,
    sideways_speed,
    time_in_pieces,
    time_parameterize,
)
from wipecli.timing.toppra_law import toppra_duration

V_TIAGO = np.array([0.5, 0.5, 1.0, 0.07, 1, 1, 1, 1, 1, 1, 1])
A_TIAGO = np.array([1.0, 1.0, 2.0, 0.1, 2, 2, 2, 2, 2, 2, 2])


def independent_check(q: np.ndarray, timed: TimedPath, v: np.ndarray, a: np.ndarray) -> None:
    """Recompute DESIGN §3's checks here, without the library's helpers (1 % tolerance)."""
    t = timed.times
    assert timed.velocities.shape == q.shape and timed.accelerations.shape == q.shape
    assert np.all(np.diff(t) > 0.0), "times must strictly increase"
    assert t[0] == 0.0
    assert np.all(timed.velocities[0] == 0.0) and np.all(timed.velocities[-1] == 0.0)
    assert np.all(np.abs(timed.velocities) <= 1.01 * v)
    assert np.all(np.abs(timed.accelerations) <= 1.01 * a)
    first = (q[1:] - q[:-1]) / (t[1:] - t[:-1])[:, None]
    assert np.all(np.abs(first) <= 1.01 * v)
    mid = 0.5 * (t[1:] + t[:-1])
    second = (first[1:] - first[:-1]) / (mid[1:] - mid[:-1])[:, None]
    assert np.all(np.abs(second) <= 1.01 * a)
    # at rest before the first and after the last point
    assert np.all(np.abs(first[0]) / (0.5 * (t[1] - t[0])) <= 1.01 * a)
    assert np.all(np.abs(first[-1]) / (0.5 * (t[-1] - t[-2])) <= 1.01 * a)


def line(length: float, points: int = 100) -> np.ndarray:
    return np.linspace(0.0, length, points)[:, None]


@pytest.mark.parametrize(
    ("length", "expected_s"),
    [(1.0, 1.5), (0.2, 2.0 * math.sqrt(0.2 / 2.0))],  # trapezoid; triangle
)
def test_straight_line_matches_the_analytic_minimum_time(length: float, expected_s: float) -> None:
    """1 joint at 1 rad/s, 2 rad/s²: the bang-bang / trapezoid minimum within 2 %."""
    q = line(length)
    timed = time_parameterize(q, [1.0], [2.0])
    independent_check(q, timed, np.array([1.0]), np.array([2.0]))
    assert timed.duration == pytest.approx(expected_s, rel=0.02)


def test_long_base_drive_cruises_at_the_base_speed() -> None:
    """base_x 2.5 m at 0.5 m/s, 1 m/s²: 2.5/0.5 + 0.5/1 = 5.5 s."""
    q = np.zeros((500, 11))
    q[:, 0] = np.linspace(0.0, 2.5, 500)
    timed = time_parameterize(q, V_TIAGO, A_TIAGO)
    independent_check(q, timed, V_TIAGO, A_TIAGO)
    assert timed.duration == pytest.approx(5.5, rel=0.02)
    assert np.max(np.abs(sideways_speed(q, timed.times, _tiago_names()))) == 0.0


def test_turn_in_place_is_timed_by_the_yaw_limits() -> None:
    """Only base_yaw moves π/2: trapezoid at 1 rad/s, 2 rad/s² ≈ 2.07 s; no sideways motion."""
    q = np.zeros((80, 11))
    q[:, 2] = np.linspace(0.0, math.pi / 2, 80)
    timed = time_parameterize(q, V_TIAGO, A_TIAGO)
    independent_check(q, timed, V_TIAGO, A_TIAGO)
    assert timed.duration == pytest.approx(math.pi / 2 + 0.5, rel=0.02)
    assert np.max(np.abs(sideways_speed(q, timed.times, _tiago_names()))) == 0.0


def test_single_point_has_zero_duration() -> None:
    timed = time_parameterize(np.zeros((1, 11)), V_TIAGO, A_TIAGO)
    assert timed.duration == 0.0 and timed.times.shape == (1,)
    assert check_limits(np.zeros((1, 11)), timed, V_TIAGO, A_TIAGO) == []


def test_all_duplicates_get_tiny_strictly_increasing_times() -> None:
    q = np.tile(np.arange(11.0), (5, 1))
    timed = time_parameterize(q, V_TIAGO, A_TIAGO)
    independent_check(q, timed, V_TIAGO, A_TIAGO)
    assert timed.duration < 1e-4


def test_duplicates_and_near_duplicates_do_not_break_it() -> None:
    """An exact duplicate (a pause) and 1e-9 steps mid-path still pass every check."""
    q = np.linspace(0.0, 1.0, 101)[:, None] * np.ones((1, 3))
    q = np.insert(q, 50, q[50], axis=0)  # exact duplicate
    q = np.insert(q, 20, q[20] + 1e-9, axis=0)  # near-duplicate along the motion
    q = np.insert(q, 80, q[80] + np.array([1e-9, -1e-9, 0.0]), axis=0)  # off the motion
    v, a = np.ones(3), 2.0 * np.ones(3)
    for method in TimingMethod:
        timed = time_parameterize(q, v, a, method)
        independent_check(q, timed, v, a)
        assert len(timed.times) == len(q)
        assert timed.duration < 5.0  # one line of 1.5 s plus two stops


def test_corner_slows_to_rest_and_passes_divided_differences() -> None:
    """An L in two joints: both joints nearly stop at the corner; about two 1 s trapezoids."""
    q = np.zeros((101, 2))
    q[:51, 0] = np.linspace(0.0, 0.5, 51)
    q[50:, 0] = 0.5
    q[50:, 1] = np.linspace(0.0, 0.5, 51)
    v, a = np.ones(2), 2.0 * np.ones(2)
    timed = time_parameterize(q, v, a)
    independent_check(q, timed, v, a)
    assert np.max(np.abs(timed.velocities[50])) < 0.1
    assert 1.8 < timed.duration < 2.1


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    points=st.integers(2, 200),
    step=st.floats(1e-4, 0.1),
    joints=st.integers(1, 11),
)
def test_random_dense_paths_meet_every_limit(
    seed: int, points: int, step: float, joints: int
) -> None:
    """Random walks with joint steps ≤ 0.1 rad, some duplicated points: all checks pass."""
    rng = np.random.default_rng(seed)
    steps = rng.uniform(-step, step, size=(points - 1, joints))
    steps[rng.random(points - 1) < 0.1] = 0.0
    q = np.vstack([np.zeros(joints), np.cumsum(steps, axis=0)])
    v = rng.uniform(0.05, 1.0, joints)
    a = rng.uniform(0.1, 2.0, joints)
    timed = time_parameterize(q, v, a)
    independent_check(q, timed, v, a)
    assert check_limits(q, timed, v, a) == []


def test_not_grossly_slower_than_toppra_on_a_smooth_path() -> None:
    """Within 3 % of toppra's own duration on a smooth 11-joint path (800 waypoints)."""
    s = np.linspace(0.0, 1.0, 800)[:, None]
    coef = np.random.default_rng(3).normal(size=(3, 11))
    q = 0.5 * sum(coef[k] * np.sin((k + 1) * np.pi * s + k) for k in range(3))
    timed = time_parameterize(q, V_TIAGO, A_TIAGO)
    independent_check(q, timed, V_TIAGO, A_TIAGO)
    reference = toppra_duration(q, V_TIAGO, A_TIAGO)
    assert timed.duration <= 1.03 * reference
    assert timed.duration >= 0.9 * reference  # a sanity floor: the limits are real


def test_check_limits_reports_what_is_exceeded() -> None:
    q = line(1.0, 11)
    times = np.linspace(0.0, 0.5, 11)  # 2 rad/s cruise, instant start
    velocities = np.zeros_like(q)
    velocities[1:-1] = 2.0
    bad = TimedPath(times, velocities, np.zeros_like(q))
    kinds = {v.kind for v in check_limits(q, bad, [1.0], [2.0])}
    assert {LimitKind.VELOCITY, LimitKind.DIVIDED_VELOCITY} <= kinds
    assert LimitKind.DIVIDED_ACCELERATION in kinds


def test_sideways_speed_of_a_crab_move() -> None:
    """Driving along +y while facing +x is pure sideways motion (+y = left)."""
    q = np.zeros((3, 11))
    q[:, 1] = [0.0, 0.1, 0.2]
    speed = sideways_speed(q, np.array([0.0, 1.0, 2.0]), _tiago_names())
    assert speed == pytest.approx([0.1, 0.1])


def test_bad_limits_raise_a_timing_error() -> None:
    with pytest.raises(TimingError):
        time_parameterize(line(1.0), [0.0], [2.0])


def _tiago_names() -> list[str]:
    return ["base_x", "base_y", "base_yaw", "torso_lift_joint"] + [
        f"arm_{k}_joint" for k in range(1, 8)
    ]


def test_pieces_are_each_timed_under_their_own_limits_and_meet_at_rest() -> None:
    """Two drives along x then y: each piece's base limits apply to it alone, the path
    rests where they meet, and the result is the two timings one after the other."""
    first = np.column_stack([np.linspace(0.0, 1.0, 51), np.zeros(51)])
    second = np.column_stack([np.ones(51), np.linspace(0.0, 1.0, 51)])
    q = np.vstack([first, second[1:]])
    slow, fast = np.array([0.5, 1e-6]), np.array([1e-6, 0.5])
    accel_x, accel_y = np.array([1.0, 1e-6]), np.array([1e-6, 1.0])
    timed = time_in_pieces(q, [(50, slow, accel_x), (100, fast, accel_y)])
    alone = [time_parameterize(first, slow, accel_x), time_parameterize(second, fast, accel_y)]
    assert np.array_equal(timed.times[:51], alone[0].times)
    assert np.allclose(timed.times[50:] - timed.times[50], alone[1].times, atol=1e-9)
    independent_check(first, time_parameterize(first, slow, accel_x), slow, accel_x)
    # with one piece it is time_parameterize itself
    whole = time_in_pieces(q, [(100, V_TIAGO[:2], A_TIAGO[:2])])
    assert np.array_equal(whole.times, time_parameterize(q, V_TIAGO[:2], A_TIAGO[:2]).times)
    # within the larger of both limits everywhere, and at rest where the pieces meet
    independent_check(q, timed, np.maximum(slow, fast), np.maximum(accel_x, accel_y))
    t = timed.times
    into, out = (q[50] - q[49]) / (t[50] - t[49]), (q[51] - q[50]) / (t[51] - t[50])
    assert np.all(np.abs(into) <= 1.01 * accel_x * 0.5 * (t[50] - t[49]))
    assert np.all(np.abs(out) <= 1.01 * accel_y * 0.5 * (t[51] - t[50]))


@pytest.mark.parametrize("ends", [[], [50], [60, 50, 100], [0, 100], [100, 120]])
def test_pieces_that_do_not_cover_the_path_in_order_are_refused(ends: list[int]) -> None:
    q = line(1.0, 101)
    with pytest.raises(TimingError, match="pieces must end"):
        time_in_pieces(q, [(end, [1.0], [2.0]) for end in ends])


def test_one_waypoint_in_pieces_takes_no_time() -> None:
    timed = time_in_pieces(np.zeros((1, 2)), [])
    assert timed.duration == 0.0 and timed.times.tolist() == [0.0]
