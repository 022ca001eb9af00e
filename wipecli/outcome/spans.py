"""Which samples of a trajectory belong to which wiping action, from its segments."""

from __future__ import annotations

from typing import NamedTuple

from wipecli.toolpath.path import Segment


class ActionSpan(NamedTuple):
    """Samples [start, end] of one wiping action: its first to its last contact segment."""

    action: str | None
    medium: str | None
    surface: str | None
    start: int
    end: int


def action_spans(segments: tuple[Segment, ...]) -> list[ActionSpan]:
    """Group consecutive contact segments of the same action, medium and surface.

    Non-contact segments in between (retract, transit, approach of the same
    action) belong to the span; a span ends where a contact segment of another
    action begins.
    """
    spans: list[ActionSpan] = []
    for s in segments:
        if s.kind != "contact":
            continue
        label = (s.action, s.medium, s.surface)
        if spans and spans[-1][:3] == label:
            spans[-1] = spans[-1]._replace(end=s.end)
        else:
            spans.append(ActionSpan(*label, s.start, s.end))
    return spans


def action_extent(segments: tuple[Segment, ...], start: int, end: int) -> tuple[int, int]:
    """Samples [first, last] of the action whose contact span is [start, end]: the span and
    the neighbouring segments labelled like it (its transits, approaches and retracts; a
    base move is never an action's). Just the span where the segments do not cover it."""
    inside = [k for k, s in enumerate(segments) if s.start <= start <= s.end]
    last_inside = [k for k, s in enumerate(segments) if s.start <= end <= s.end]
    if not inside or not last_inside:
        return start, end
    label = (segments[inside[0]].action, segments[inside[0]].medium, segments[inside[0]].surface)

    def own(k: int) -> bool:
        s = segments[k]
        return (
            s.kind != "base" and s.action is not None and (s.action, s.medium, s.surface) == label
        )

    first, last = inside[0], last_inside[0]
    while first > 0 and own(first - 1):
        first -= 1
    while last + 1 < len(segments) and own(last + 1):
        last += 1
    return min(start, segments[first].start), max(end, segments[last].end)
