"""What ``outcome.png`` draws after an action: every particle once, in its group."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from wipecli.medium import Particles, ParticleState
from wipecli.report.plot import _after_groups

ON, ABSORBED, OFF = ParticleState.ON, ParticleState.ABSORBED, ParticleState.OFF


def _groups(action: str) -> dict[str, int]:
    xy = np.array([[0.0, 0.0], [0.04, 0.0], [0.2, 0.2], [0.01, 0.0], [0.5, -0.1]])
    final = Particles(xy0=xy, xy=xy, state=[ON, ON, ON, ABSORBED, OFF])
    plan = SimpleNamespace(
        grounded=SimpleNamespace(name=action),
        outcome=SimpleNamespace(particles=final),
        sphere_radius_m=0.05,
    )
    surface = SimpleNamespace(collect_goal=(0.0, 0.0))
    groups = _after_groups(plan, surface)
    drawn = np.sum([mask for mask, *_ in groups], axis=0)
    assert drawn.tolist() == [1] * len(xy)  # each particle in exactly one group
    return {label: int(mask.sum()) for mask, _, _, label in groups}


def test_a_collect_shows_the_collected_particles_apart_from_the_rest_on():
    assert _groups("collect") == {
        "collected": 2, "on, not collected": 1, "absorbed": 1, "off": 1,
    }  # fmt: skip


def test_other_actions_show_the_states_alone():
    assert _groups("skim") == {"on": 3, "absorbed": 1, "off": 1}
