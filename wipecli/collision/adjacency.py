"""Link pairs that self-collision checking skips by construction: kinematic neighbours.

Two links are adjacent when a URDF joint connects them, counting links without
collision geometry as part of their parent (MoveIt's setup assistant does the same), or
when they hang rigidly on the same joint of the planning model (fixed joints, and
locked joints such as TIAGo's head and wheels).
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

LinkPair = frozenset[str]


def adjacent_link_pairs(model: Any, links: Collection[str]) -> set[LinkPair]:
    """Adjacent pairs among ``links`` (links with collision geometry) of a pinocchio model."""
    links = set(links)
    pairs: set[LinkPair] = set()
    for link in links:
        parent = parent_link(model, link, links)
        if parent is not None:
            pairs.add(frozenset((link, parent)))
    joint_of = {link: model.frames[body_frame_id(model, link)].parentJoint for link in links}
    for a in links:
        for b in links:
            if a < b and joint_of[a] == joint_of[b]:
                pairs.add(frozenset((a, b)))
    return pairs


def parent_link(model: Any, frame: str, links: Collection[str]) -> str | None:
    """The nearest strict ancestor of ``frame`` in the frame tree that is one of ``links``."""
    import pinocchio as pin

    frame_id = model.getFrameId(frame)
    while frame_id != 0:
        frame_id = model.frames[frame_id].parentFrame
        parent = model.frames[frame_id]
        if parent.type == pin.FrameType.BODY and parent.name in links:
            return parent.name
    return None


def body_frame_id(model: Any, link: str) -> int:
    """Index of the BODY frame of a link (a joint may share a link's name)."""
    import pinocchio as pin

    return int(model.getFrameId(link, pin.FrameType.BODY))


def tool_neighbour_links(model: Any, tcp_frame_id: int, links: Collection[str]) -> set[str]:
    """Links the tool may touch: the link it is mounted on, that link's adjacent links,
    and every link on the same joint as the TCP (wrist and F/T sensor links)."""
    links = set(links)
    tcp_name = model.frames[tcp_frame_id].name
    mount = parent_link(model, tcp_name, links)
    joint = model.frames[tcp_frame_id].parentJoint
    out = {link for link in links if model.frames[body_frame_id(model, link)].parentJoint == joint}
    if mount is not None:
        out.add(mount)
        for pair in adjacent_link_pairs(model, links):
            if mount in pair:
                out |= pair
    return out
