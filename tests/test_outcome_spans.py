"""Which trajectory segments belong to which wiping action."""

from __future__ import annotations

from wipecli.outcome.spans import action_spans, owned_spans, segment_owners
from wipecli.toolpath.path import Segment

ABSORB = ("absorb", "milk", "table")
COLLECT = ("collect", "crumbs", "board")


def _segments(*runs: tuple[str, int, tuple | None]) -> tuple[Segment, ...]:
    """Consecutive segments of the given kinds, lengths and labels."""
    segments, start = [], 0
    for kind, length, label in runs:
        segments.append(Segment(kind, start, start + length - 1, *(label or (None,) * 3)))
        start += length
    return tuple(segments)


# an unlabelled arm move, base, absorb (transit ... retract), an unlabelled transit, a base
# move between the surfaces, collect (two branches), an unlabelled move at the end
PLAN = _segments(
    ("transit", 3, None), ("base", 5, None),
    ("transit", 4, ABSORB), ("approach", 2, ABSORB), ("contact", 10, ABSORB),
    ("retract", 2, ABSORB), ("transit", 2, None),
    ("base", 6, None),
    ("transit", 3, COLLECT), ("approach", 2, COLLECT), ("contact", 7, COLLECT),
    ("retract", 2, COLLECT), ("transit", 3, COLLECT), ("approach", 2, COLLECT),
    ("contact", 5, COLLECT), ("retract", 2, COLLECT), ("transit", 4, None),
)  # fmt: skip


def test_each_segment_but_the_base_moves_belongs_to_one_action():
    spans = action_spans(PLAN)
    assert [(s.action, s.start, s.end) for s in spans] == [("absorb", 14, 23), ("collect", 39, 57)]
    owners = segment_owners(PLAN)
    # the unlabelled moves belong to the action they lead to, the last one to the last action
    assert owners == [0, None, 0, 0, 0, 0, 1, None, 1, 1, 1, 1, 1, 1, 1, 1, 1]


def test_a_labelled_retract_stays_with_its_action_though_another_follows():
    plan = _segments(
        ("contact", 4, ABSORB), ("retract", 2, ABSORB), ("transit", 3, COLLECT),
        ("contact", 4, COLLECT),
    )  # fmt: skip
    assert segment_owners(plan) == [0, 0, 1, 1]


def test_without_contact_segments_no_segment_is_an_actions():
    assert segment_owners(_segments(("base", 4, None), ("transit", 6, None))) == [None, None]
    assert segment_owners(()) == []


def test_an_unlabelled_retract_belongs_to_the_run_it_lifts_off_from():
    """As a CSV file has it: only the contact rows name their action."""
    plan = _segments(
        ("contact", 4, ("absorb", None, None)), ("retract", 2, None), ("transit", 3, None),
        ("contact", 4, ("collect", None, None)), ("retract", 2, None),
    )  # fmt: skip
    assert segment_owners(plan) == [0, 0, 1, 1, 1]


def test_an_action_replays_the_segments_it_owns_next_to_its_contact_runs():
    """Its first approach and last retract too (their samples may touch), but neither a
    base move nor what lies beyond one."""
    spans = owned_spans(PLAN)
    assert [(s.action, s.start, s.end) for s in spans] == [("absorb", 8, 25), ("collect", 34, 63)]
    assert [tuple(s[:3]) for s in spans] == [tuple(s[:3]) for s in action_spans(PLAN)]
    assert owned_spans(_segments(("base", 4, None), ("transit", 6, None))) == []


def test_an_actions_execution_time_leaves_out_a_base_move_between_its_runs():
    """Replayed on its owned span, the action still counts only the segments it owns."""
    from types import SimpleNamespace

    import numpy as np

    from wipecli.report.summary import _execution

    plan = _segments(
        ("transit", 2, ABSORB), ("approach", 2, ABSORB), ("contact", 5, ABSORB),
        ("retract", 2, ABSORB), ("base", 10, None), ("approach", 2, ABSORB),
        ("contact", 5, ABSORB), ("retract", 2, ABSORB),
    )  # fmt: skip
    trajectory = SimpleNamespace(times=np.arange(30.0), segments=plan)
    (span,) = owned_spans(plan)
    assert (span.start, span.end) == (0, 29)
    seconds = _execution(SimpleNamespace(start=span.start, end=span.end), trajectory)
    assert seconds == 29.0 - 10.0  # all but the base move's ten steps
