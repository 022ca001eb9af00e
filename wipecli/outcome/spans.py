"""Which samples of a trajectory belong to which wiping action, from its segments."""

from __future__ import annotations

from typing import NamedTuple

from wipecli.toolpath.path import Segment


class ActionSpan(NamedTuple):
    """Samples [start, end] of one wiping action: its first to its last contact segment
    (:func:`action_spans`), or every segment it owns (:func:`owned_spans`)."""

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


def segment_owners(segments: tuple[Segment, ...]) -> list[int | None]:
    """Per segment, the index of the action (its span in :func:`action_spans`) it belongs
    to; None for a base move, which is no action's.

    A segment within a span is that action's. One outside every span belongs to the
    nearest action it is labelled with (the transits and approach before an action's
    first contact, the retract after its last); an unlabelled retract to the action it
    lifts off from; any other unlabelled one to the next action (the motion towards
    it), or after the last contact to the last action. So the actions and the base
    moves partition a trajectory's segments; a CSV file, whose segments name no
    surface, is labelled by this rule (:func:`wipecli.planning.file_labels.labelled_by_plan`).
    """
    spans = action_spans(segments)
    owners: list[int | None] = []
    for s in segments:
        if s.kind == "base" or not spans:
            owners.append(None)
            continue
        within = [i for i, span in enumerate(spans) if span.start <= s.start <= span.end]
        labelled = [
            i for i, span in enumerate(spans) if span[:3] == (s.action, s.medium, s.surface)
        ]
        before = [i for i, span in enumerate(spans) if span.end < s.start]
        after = [i for i, span in enumerate(spans) if span.start > s.end]
        if within:
            owners.append(within[0])
        elif s.action is not None and labelled:
            gap = [min(abs(spans[i].start - s.end), abs(s.start - spans[i].end)) for i in labelled]
            owners.append(labelled[gap.index(min(gap))])
        elif s.action is None and s.kind == "retract" and before:
            owners.append(before[-1])  # the lift-off from the run it follows
        else:
            owners.append(after[0] if after else len(spans) - 1)
    return owners


def owned_spans(segments: tuple[Segment, ...]) -> list[ActionSpan]:
    """The spans of :func:`action_spans`, each widened over the segments next to it that
    the action owns (:func:`segment_owners`): the transits and approach before its first
    contact, the retract after its last, up to a base move or another action's segment.

    These are the samples an action's outcome is replayed on: the geometry decides
    contact (DESIGN §3), and the first approach's last millimetres and the last
    retract's first are as much in contact as those of the approaches and retracts
    between its runs.
    """
    owners = segment_owners(segments)
    widened = []
    for i, span in enumerate(action_spans(segments)):
        first = next(
            k for k, s in enumerate(segments) if s.kind == "contact" and s.start == span.start
        )
        last = next(k for k, s in enumerate(segments) if s.kind == "contact" and s.end == span.end)
        while first > 0 and owners[first - 1] == i:
            first -= 1
        while last + 1 < len(segments) and owners[last + 1] == i:
            last += 1
        widened.append(span._replace(start=segments[first].start, end=segments[last].end))
    return widened
