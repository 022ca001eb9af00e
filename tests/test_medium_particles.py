"""The particle medium value (Sec. 3, Eq. 1)."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.medium import Particles, ParticleState


def test_fresh_medium_is_all_on_with_read_only_copies():
    source = np.array([[0.1, 0.2], [0.3, 0.4]])
    medium = Particles.from_positions(source)
    source[0, 0] = 9.0
    assert medium.xy0[0, 0] == 0.1
    assert medium.state.dtype == np.int8
    assert medium.count(ParticleState.ON) == len(medium) == 2
    for array in (medium.xy0, medium.xy, medium.state):
        with pytest.raises(ValueError):
            array[0] = 0


def test_with_updates_returns_a_new_value_and_keeps_initial_positions():
    medium = Particles.from_positions([[0.1, 0.2], [0.3, 0.4]])
    moved = medium.with_updates(xy=[[0.5, 0.2], [0.3, 0.4]], state=[ParticleState.OFF, 0])
    assert medium.xy[0, 0] == 0.1 and medium.count(ParticleState.OFF) == 0
    assert moved.xy[0, 0] == 0.5 and moved.xy0[0, 0] == 0.1
    assert (moved.count(ParticleState.ON), moved.count(ParticleState.OFF)) == (1, 1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"xy0": np.zeros((2, 3)), "xy": np.zeros((2, 2)), "state": [0, 0]}, "shape"),
        ({"xy0": np.zeros((2, 2)), "xy": np.zeros((3, 2)), "state": [0, 0]}, "disagree"),
        ({"xy0": np.zeros((1, 2)), "xy": np.zeros((1, 2)), "state": [3]}, "ParticleState"),
        ({"xy0": np.zeros((1, 2)), "xy": [[np.nan, 0.0]], "state": [0]}, "finite"),
    ],
)
def test_invalid_arrays_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Particles(**kwargs)
