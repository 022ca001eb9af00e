"""What resolving one action did, for the report: the nodes it reached and abandoned, and
why it abandoned them (no pinocchio or coal: the report reads it without the robot)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from wipecli.collision.model import Contact


@dataclass
class ActionMotion:
    """What resolving one action did, for the report."""

    reached: set[int] = field(default_factory=set)
    abandoned: set[int] = field(default_factory=set)
    unswept_edges: list[tuple[int, int]] = field(default_factory=list)
    cut_edges: list[tuple[int, int]] = field(default_factory=list)
    """Those of ``unswept_edges`` cut from the end of a contact run the arm could not rise
    from: the run lifts off before them and does not go on after them, so what it pushes
    stays where it lifts off (the others it lifts off before and goes on after)."""
    yaw: float = 0.0
    collided: dict[int, Contact] = field(default_factory=dict)
    """Abandoned nodes that IK did reach, with the contact its solution had there: a link
    that touches the surface with the tool, say, rather than a node out of reach."""
    unapproached: set[int] = field(default_factory=set)
    """Abandoned nodes with a collision-free IK solution that no approach (retract,
    transit, approach along the normal) could move to."""

    def abandoned_of(self, coverage: Iterable[int]) -> list[int]:
        """The ``coverage`` nodes abandoned and never reached another way, sorted (the
        report's ``abandoned_nodes``; goal nodes are no coverage)."""
        return sorted((self.abandoned - self.reached) & set(coverage))

    def abandoned_why(self, coverage: Iterable[int]) -> dict[str, list[int]]:
        """The :meth:`abandoned_of` ``coverage`` by why, keyed as :data:`ABANDONED_WHY`
        (sorted; a key with no node is left out)."""
        why: dict[str, list[int]] = {}
        for node in self.abandoned_of(coverage):
            if node in self.unapproached:
                key = "no_approach"
            elif node in self.collided:
                key = "in_collision"
            else:
                key = "no_ik"
            why.setdefault(key, []).append(node)
        return {key: why[key] for key in ABANDONED_WHY if key in why}

    def abandon_note(self, coverage: Iterable[int]) -> str:
        """Why the ``coverage`` nodes were abandoned, for the problem of an action that never
        touched its surface ("" when none was)."""
        why = self.abandoned_why(coverage)
        if not why:
            return ""
        said = dict(ABANDONED_WHY)
        if "in_collision" in why:
            contacts = [self.collided[n] for n in why["in_collision"]]
            (a, b), at = Counter(contacts).most_common(1)[0]
            said["in_collision"] += f" (most often {a} with {b}: at {at})"
        count = sum(map(len, why.values()))
        if len(why) == 1:
            return f"{count} abandoned {said[next(iter(why))]}"
        return f"{count} abandoned: " + ", ".join(f"{len(why[k])} {said[k]}" for k in why)


ABANDONED_WHY = {
    "no_ik": "with no IK solution from the base pose",
    "in_collision": "where every IK solution found collides",
    "no_approach": "with a collision-free IK solution no approach reaches",
}
"""Why a node was abandoned (the keys of the report's ``abandoned_why``), as the report
words it."""
