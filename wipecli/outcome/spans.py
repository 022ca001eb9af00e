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
