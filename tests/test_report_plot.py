"""What ``outcome.png`` draws after an action: every particle once, in its group."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from wipecli.medium import Particles, ParticleState
from wipecli.report.plot import _after_groups

ON, ABSORBED, OFF = ParticleState.ON, ParticleState.ABSORBED, ParticleState.OFF


def _groups(action: str) -> dict[str, tuple[int, list[list[float]]]]:
    # initial positions, then where the action left them (r_s = 0.05 m, goal at the origin)
    xy0 = np.array([[0.3, 0.3], [0.3, 0.1], [0.2, 0.2], [0.01, 0.0], [0.5, -0.1], [0.3, 0.0]])
    xy = np.array([[0.0, 0.0], [0.04, 0.0], [0.2, 0.2], [0.3, 0.3], [0.5, -0.1], [0.07, 0.0]])
    final = Particles(xy0=xy0, xy=xy, state=[ON, ON, ON, ABSORBED, OFF, ON])
    plan = SimpleNamespace(
        grounded=SimpleNamespace(name=action),
        outcome=SimpleNamespace(particles=final),
        sphere_radius_m=0.05,
    )
    surface = SimpleNamespace(collect_goal=(0.0, 0.0))
    groups = _after_groups(plan, surface)
    drawn = np.sum([mask for mask, *_ in groups], axis=0)
    assert drawn.tolist() == [1] * len(xy)  # each particle in exactly one group
    return {label: (int(mask.sum()), points[mask].tolist()) for mask, points, _, label in groups}


def test_a_collect_shows_the_collected_particles_apart_from_the_rest_on():
    groups = _groups("collect")
    # the particle 7 cm from the goal lies within 2 r_s but beyond r_s: not collected
    assert {label: n for label, (n, _) in groups.items()} == {
        "collected": 2, "on, not collected": 2, "absorbed": 1, "off": 1,
    }  # fmt: skip
    assert groups["collected"][1] == [[0.0, 0.0], [0.04, 0.0]]  # where they ended
    assert groups["on, not collected"][1] == [[0.2, 0.2], [0.07, 0.0]]


def test_other_actions_show_the_states_alone():
    groups = _groups("skim")
    assert {label: n for label, (n, _) in groups.items()} == {"on": 4, "absorbed": 1, "off": 1}
    # an absorbed particle is drawn where it was absorbed from, the others where they ended
    assert groups["absorbed"][1] == [[0.01, 0.0]]
    assert groups["off"][1] == [[0.5, -0.1]]


def test_the_picture_reaches_every_particle_pushed_off():
    """Particles pushed 10 cm past two edges: the drawn area holds them (it used to end
    3 cm past the surface, so the picture showed fewer off particles than its legend)."""
    from wipecli.report.plot import _extent

    xy = np.array([[0.2, 0.1], [0.5, 0.1], [0.2, -0.1]])
    final = Particles(xy0=xy, xy=xy, state=[ON, OFF, OFF])
    plan = SimpleNamespace(outcome=SimpleNamespace(particles=final))
    low, high = _extent(plan, SimpleNamespace(size=(0.4, 0.3)))
    margin = 0.08 * 0.4
    np.testing.assert_allclose(low, [-margin, -0.1 - margin])
    np.testing.assert_allclose(high, [0.5 + margin, 0.3 + margin])


def _labels(ax) -> dict[str, int]:  # noqa: ANN001
    """Per legend label, how many points its scatter draws (artists the legend leaves out,
    such as the edges' arrows, aside)."""
    return {
        c.get_label(): len(c.get_offsets())
        for c in ax.collections
        if not c.get_label().startswith("_")
    }


def test_a_whole_body_plan_draws_abandoned_and_unreached_nodes_apart():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
    from matplotlib.quiver import Quiver

    from wipecli.motion.action_motion import ActionMotion
    from wipecli.report.plot import _draw_sdg
    from wipecli.sdg.graph import Branch

    nodes = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0], [0.4, 0.0], [0.5, 0.3]])
    plan = SimpleNamespace(
        sdg=SimpleNamespace(
            nodes=nodes,
            node_kind=("coverage",) * 4 + ("goal", "coverage"),
            branches=[Branch((0, 1, 2, 3, 4))],
            disconnected=(5,),
        ),
        nodes=SimpleNamespace(rejected=np.zeros((0, 2))),
    )
    motion = ActionMotion()
    motion.reached |= {0, 1, 4}
    motion.abandoned.add(2)  # no IK there; 3 has one but the branch was cut before it
    figure, (whole_body, cartesian) = plt.subplots(1, 2)
    _draw_sdg(whole_body, plan, motion)
    _draw_sdg(cartesian, plan, None)
    plt.close(figure)
    assert _labels(whole_body) == {
        "nodes reached": 2, "nodes not reached": 1, "abandoned": 1, "disconnected": 1,
        "goal": 1,
    }  # fmt: skip
    assert _labels(cartesian) == {"nodes": 4, "disconnected": 1, "goal": 1}
    # the branch's four edges, one arrow each, from node to node
    (arrows,) = [c for c in cartesian.collections if isinstance(c, Quiver)]
    np.testing.assert_allclose(arrows.get_offsets(), nodes[:4])
    np.testing.assert_allclose(np.column_stack([arrows.U, arrows.V]), np.diff(nodes[:5], axis=0))
    # the goal not reached (report.md lists it): drawn hollow, not as a reached one
    motion.reached.discard(4)
    figure, ax = plt.subplots()
    _draw_sdg(ax, plan, motion)
    plt.close(figure)
    assert _labels(ax)["goal not reached"] == 1 and "goal" not in _labels(ax)
    # filled white, so an allowed edge's orange line under it does not read as a goal's fill
    (star,) = [c for c in ax.collections if c.get_label() == "goal not reached"]
    assert tuple(star.get_facecolor()[0]) == (1.0, 1.0, 1.0, 1.0)


def test_two_actions_of_one_kind_get_a_timeline_row_each():
    from wipecli.report.plot import _contact_rows
    from wipecli.toolpath.path import Segment

    milk, juice = ("absorb", "milk", "table"), ("absorb", "juice", "counter")
    crumbs = ("collect", "crumbs", "board")
    segments = [Segment("contact", 0, 3, *milk), Segment("transit", 4, 6, *milk),
                Segment("contact", 7, 9, *juice), Segment("contact", 10, 12, *crumbs)]  # fmt: skip
    assert _contact_rows(segments) == {
        milk: "contact absorb milk table", juice: "contact absorb juice counter",
        crumbs: "contact collect",
    }  # fmt: skip
    assert _contact_rows(segments[:2]) == {milk: "contact"}
    # an absorb that never touched its surface (its transit only) and a collect that did:
    # the collect's row says whose it is
    untouched = [Segment("transit", 0, 3, *milk), Segment("contact", 4, 6, *crumbs)]
    assert _contact_rows(untouched) == {crumbs: "contact collect"}
