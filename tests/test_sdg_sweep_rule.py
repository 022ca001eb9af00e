"""The sweep rule for footprints turned by a free-DOF alternative: it leads with other faces."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wipecli.medium import ParticleState, ToolSamples, apply_tool_path
from wipecli.medium.particles import Particles
from wipecli.sdg.sweep_rule import keeps_medium_on, sweeps_keep_on

SIZE = (0.4, 0.3)
FOOTPRINT = (0.10, 0.07)


def _lost(a: np.ndarray, b: np.ndarray, turn: float) -> int:
    """Particles a sweep a → b with the footprint turned by ``turn`` pushes off a dense spread."""
    gx, gy = np.meshgrid(np.linspace(0.0, SIZE[0], 81), np.linspace(0.0, SIZE[1], 61))
    spread = Particles.from_positions(np.column_stack([gx.ravel(), gy.ravel()]))
    d = b - a
    yaw = math.atan2(d[1], d[0]) + math.pi / 2.0 + turn  # DESIGN §3's default yaw, turned
    sweep = ToolSamples(x=[a[0], b[0]], y=[a[1], b[1]], yaw=[yaw, yaw], contact=[True, True])
    after, _ = apply_tool_path(spread, sweep, FOOTPRINT, "push", SIZE)
    return int((after.state == ParticleState.OFF).sum())


@pytest.mark.parametrize("degrees", [0, 15, 30, 45, 90, 180, 210])
def test_a_turned_footprint_leads_with_a_corner_and_pushes_off_where_the_default_does_not(degrees):
    """A push towards −y that ends 4.5 cm from it: the default's leading face stops 1 cm
    short of the edge, so does its twin's; turned, a corner or the short side leads, up to
    6 cm ahead of the TCP, and the contact model pushes the pile over the edge. Whole-body
    path following took such alternatives for a collect near the goal (63.0 % against the
    Cartesian 70.3 %)."""
    a, b = np.array([0.20, 0.14]), np.array([0.20, 0.045])
    turn = math.radians(degrees)
    allowed = bool(sweeps_keep_on(a[None, :], b[None, :], SIZE, FOOTPRINT, (), turn)[0])
    lost = _lost(a, b, turn)
    assert allowed == (degrees in (0, 180))
    assert (lost == 0) == allowed
    # over an open −y edge, the turned footprint may push it off: that is what skim wants
    assert sweeps_keep_on(a[None, :], b[None, :], SIZE, FOOTPRINT, ("-y",), turn)[0]


def test_at_the_default_yaw_the_rule_is_the_trees_rule():
    rng = np.random.default_rng(0)
    points = rng.uniform((0.0, 0.0), SIZE, size=(40, 2))
    child, parent = np.divmod(np.arange(40 * 40), 40)
    trees = keeps_medium_on(points, SIZE, FOOTPRINT, ("+x",))(child, parent)
    direct = sweeps_keep_on(points[child], points[parent], SIZE, FOOTPRINT, ("+x",), 0.0)
    assert np.array_equal(trees, direct)
    assert 0 < trees.sum() < len(trees)


coordinates = st.tuples(
    st.floats(0.0, SIZE[0], allow_nan=False), st.floats(0.0, SIZE[1], allow_nan=False)
)


@settings(max_examples=60, deadline=None)
@given(coordinates, coordinates, st.floats(-math.pi, math.pi, allow_nan=False))
def test_a_footprint_turned_by_pi_is_judged_as_the_same_rectangle(start, end, turn):
    a, b = np.array([start]), np.array([end])
    if np.linalg.norm(b - a) < 1e-3:
        return
    once = sweeps_keep_on(a, b, SIZE, FOOTPRINT, (), turn)
    twin = sweeps_keep_on(a, b, SIZE, FOOTPRINT, (), turn + math.pi)
    assert once.tolist() == twin.tolist()


@pytest.mark.parametrize(
    ("end_y", "open_edges", "allowed"),
    [(0.036, (), True), (0.034, (), False), (0.034, ("-y",), True), (0.034, ("+x",), False)],
)
def test_at_the_default_yaw_the_leading_face_may_end_on_a_closed_edge_not_past_it(
    end_y, open_edges, allowed
):
    """Towards −y the long side leads, b/2 = 3.5 cm ahead of the TCP: the sweep may end
    with it 1 mm short of the edge, not 1 mm past it, unless the edge is open."""
    a, b = np.array([[0.20, 0.20]]), np.array([[0.20, end_y]])
    assert sweeps_keep_on(a, b, SIZE, FOOTPRINT, open_edges)[0] == allowed


def test_along_an_edge_the_face_hanging_past_it_pushes_nothing_off():
    """Along +x 1 cm from −y the footprint hangs past −y, but what hangs there picked
    up nothing: the sweep keeps the medium on; ending 2 cm short of +x it does not."""
    a = np.array([[0.05, 0.01]])
    assert sweeps_keep_on(a, np.array([[0.30, 0.01]]), SIZE, FOOTPRINT)[0]
    assert not sweeps_keep_on(a, np.array([[0.38, 0.01]]), SIZE, FOOTPRINT)[0]


def test_a_sweep_the_rule_allows_pushes_nothing_off_at_any_turn():
    """The contact model as the oracle, on random sweeps off the centre and turns of the
    sponge's 15° steps: a sweep the rule allows leaves every particle of a dense spread on
    the surface (with the turn mirrored, a sign error, one of them pushes 2 off)."""
    rng = np.random.default_rng(3)
    allowed_clean = refused_lossy = 0
    for _ in range(150):
        a = rng.uniform((0.0, 0.0), SIZE)
        heading = rng.uniform(-math.pi, math.pi)
        b = np.clip(a + rng.uniform(0.02, 0.15) * np.array([math.cos(heading), math.sin(heading)]),
                    (0.0, 0.0), SIZE)  # fmt: skip
        if np.linalg.norm(b - a) < 0.01:
            continue
        turn = math.radians(15.0 * int(rng.integers(-12, 12)))
        allowed = bool(sweeps_keep_on(a[None, :], b[None, :], SIZE, FOOTPRINT, (), turn)[0])
        lost = _lost(a, b, turn)
        assert not (allowed and lost), (a, b, math.degrees(turn), lost)
        allowed_clean += allowed
        refused_lossy += (not allowed) and lost > 0
    assert allowed_clean > 30 and refused_lossy > 30
