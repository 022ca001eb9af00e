"""Link pairs that self-collision checking skips by construction: kinematic neighbours.

Two links are adjacent when a URDF joint connects them, counting links without
collision geometry as part of their parent (MoveIt's setup assistant does the same), or
when they hang rigidly on the same joint of the planning model (fixed joints, and
locked joints such as TIAGo's head and wheels). The tree comes from the URDF itself:
pinocchio's reduced models do not keep the frame tree of locked joints.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any

from wipecli.errors import RobotFileError
from wipecli.robot.model import RobotModel

LinkPair = frozenset[str]


@functools.cache
def urdf_parent_links(urdf: Path, robot_file: Path | None = None) -> Mapping[str, str]:
    """Child link -> parent link of every joint of a URDF.

    Raises:
        RobotFileError: the URDF is not well-formed XML (pinocchio's parser is more
            lenient: stray non-UTF-8 bytes in a comment pass it), naming ``robot_file``'s
            ``urdf`` key.
    """
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as e:
        msg = f"the URDF {urdf} is not well-formed XML: {e}"
        raise RobotFileError(msg, file=robot_file, key_path=("urdf",)) from e
    parents = {}
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            parents[child.get("link")] = parent.get("link")
    return parents


def parent_link(parents: Mapping[str, str], link: str, links: Collection[str]) -> str | None:
    """The nearest strict ancestor of ``link`` that is one of ``links`` (has geometry)."""
    seen = {link}
    while link in parents:
        link = parents[link]
        if link in links:
            return link
        if link in seen:  # a malformed URDF with a cycle
            return None
        seen.add(link)
    return None


def body_frame_id(model: Any, link: str) -> int:
    """Index of the BODY frame of a link (a joint may share a link's name)."""
    import pinocchio as pin

    return int(model.getFrameId(link, pin.FrameType.BODY))


def adjacent_link_pairs(robot: RobotModel, links: Collection[str]) -> set[LinkPair]:
    """Adjacent pairs among ``links``, the links with collision geometry."""
    links = set(links)
    parents = urdf_parent_links(robot.robot_file.urdf_path, robot.robot_file.file)
    pairs: set[LinkPair] = set()
    for link in links:
        parent = parent_link(parents, link, links)
        if parent is not None:
            pairs.add(frozenset((link, parent)))
    model = robot.model
    joint_of = {link: model.frames[body_frame_id(model, link)].parentJoint for link in links}
    for a in links:
        for b in links:
            if a < b and joint_of[a] == joint_of[b]:
                pairs.add(frozenset((a, b)))
    return pairs


def tool_neighbour_links(robot: RobotModel, links: Collection[str]) -> set[str]:
    """Links the tool may touch: the link it is mounted on (the tool-mount frame's link
    or its nearest ancestor with geometry), that link's adjacent links, and every link
    on the same joint as the TCP (wrist and F/T sensor links)."""
    links = set(links)
    model = robot.model
    joint = model.frames[robot.tcp_frame_id].parentJoint
    out = {link for link in links if model.frames[body_frame_id(model, link)].parentJoint == joint}
    frame = robot.robot_file.tool_mount_frame
    parents = urdf_parent_links(robot.robot_file.urdf_path, robot.robot_file.file)
    mount = frame if frame in links else parent_link(parents, frame, links)
    if mount is not None:
        out.add(mount)
        for pair in adjacent_link_pairs(robot, links):
            if mount in pair:
                out |= pair
    return out
