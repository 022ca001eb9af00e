"""Which trajectory samples belong to which wiping action."""

from __future__ import annotations

from wipecli.outcome.spans import action_extent, action_spans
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


# base, absorb (transit ... retract), base move between the surfaces, collect (two branches)
PLAN = _segments(
    ("base", 5, None),
    ("transit", 4, ABSORB), ("approach", 2, ABSORB), ("contact", 10, ABSORB),
    ("retract", 2, ABSORB),
    ("base", 6, None),
    ("transit", 3, COLLECT), ("approach", 2, COLLECT), ("contact", 7, COLLECT),
    ("retract", 2, COLLECT), ("transit", 3, COLLECT), ("approach", 2, COLLECT),
    ("contact", 5, COLLECT), ("retract", 2, COLLECT),
)  # fmt: skip


def test_an_action_extends_over_its_own_transits_approaches_and_retracts_not_the_base():
    spans = action_spans(PLAN)
    assert [(s.action, s.start, s.end) for s in spans] == [("absorb", 11, 20), ("collect", 34, 52)]
    extents = [action_extent(PLAN, s.start, s.end) for s in spans]
    assert extents == [(5, 22), (29, 54)]
    # the actions and the base moves partition the samples
    covered = sorted(
        [i for first, last in extents for i in range(first, last + 1)]
        + [i for s in PLAN if s.kind == "base" for i in range(s.start, s.end + 1)]
    )
    assert covered == list(range(PLAN[-1].end + 1))


def test_without_labelled_neighbours_the_extent_is_the_span():
    unlabelled = _segments(("transit", 4, None), ("contact", 6, COLLECT), ("retract", 2, None))
    assert action_extent(unlabelled, 4, 9) == (4, 9)
    assert action_extent((), 0, 11) == (0, 11)  # a file without segments
