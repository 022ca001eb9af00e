"""Stage 5: Semantic Directed Graphs, the graph half of the action library (Sec. 4, Fig. 7).

Each wiping action has one builder with a common signature
(:class:`~wipecli.sdg.graph.SdgBuilder`): absorb is an open tour (Eq. 4),
collect a tree rooted at the goal node (Eq. 5), skim a forest rooted at
virtual goal nodes on the allowed edges (Eq. 6).
"""

from __future__ import annotations

from wipecli.sdg.absorb import build_absorb
from wipecli.sdg.collect import build_collect
from wipecli.sdg.graph import NODE_KINDS, TREES, Branch, Sdg, SdgBuilder
from wipecli.sdg.skim import build_skim

SDG_BUILDERS: dict[str, SdgBuilder] = {
    "absorb": build_absorb,
    "collect": build_collect,
    "skim": build_skim,
}
"""The SDG builder of each wiping action, keyed by the action's name."""

__all__ = [
    "NODE_KINDS",
    "SDG_BUILDERS",
    "TREES",
    "Branch",
    "Sdg",
    "SdgBuilder",
    "build_absorb",
    "build_collect",
    "build_skim",
]
