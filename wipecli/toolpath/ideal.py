"""The ideal tool path of an SDG: the TCP exactly on the graph, default yaw (DESIGN §3).

Each branch is approached from ``RETRACT_M`` above its first node, swept in
contact along its edges, and left by retracting along the surface normal;
between branches the tool transits at retract height. A pushing branch that
ends at a junction stops b/2 short of it (:func:`branch_waypoints`), and the
yaw is kept on short edges where DESIGN §3 allows it (:func:`branch_yaws`).
This is what
``wipe plan --cartesian`` executes and the reference the whole-body stage follows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from wipecli.scene.surface import Surface
from wipecli.sdg.graph import Branch, Sdg
from wipecli.toolpath.path import Segment, ToolPath

RETRACT_M = 0.05
"""Retract and approach distance along the surface normal [m]."""
CONTACT_STEP_M = 0.01
"""Largest TCP step between samples in contact [m] (DESIGN §2.4)."""
TURN_STEP_RAD = 0.1
"""Largest yaw step between samples of a turn in place [rad]."""
KEEP_YAW_RAD = math.radians(5.0)
"""Yaw changes below this are skipped: the tool keeps its yaw [rad]."""
PUSH_KEEP_RAD = math.radians(45.0)
"""Pushing, on an edge shorter than the long side: turns below this are skipped [rad].

Turning in place by θ drops the ends of the pile on the leading face out of
the footprint's sides, while a kept yaw carries the whole pile along (every
particle on the leading boundary moves exactly as far as the footprint). A
kept yaw pushes the medium further ahead than b/2, though, which the trees'
sweep rule assumes, and a turn in place costs execution time (up to 2 s for
90° at 1 rad/s and 2 rad/s²). Measured when this was chosen
(``benchmarks/cartesian.py`` and ``benchmarks/wholebody.py``, seeds 0..4): 45°
against 30° moves every Cartesian cell by −1.3 to +1.1 pp (collect and skim on seeds 0..14: −0.9 to
+1.3 pp) and shortens TIAGo's collect RRT 40.9 → 39.5 s, skim RRT 36.7 →
35.0 s, skim KDE 40.7 → 36.6 s and the Panda's skim KDE 49.1 → 45.3 s; 60°
(against 30°) drops windshield collect GRID from 99.0 to 53.1 % and table
skim KDE from 86.7 to 76.2 %. GRID's axis-to-diagonal turns lie within 0.6°
of 45°; 44° and 46° give the same GRID cells."""
TRANSIT_STEP_M = 0.02
"""Largest TCP step between samples off the surface [m]."""


def default_yaw(direction: np.ndarray, current: float) -> float:
    """The default footprint yaw [rad] for motion along ``direction`` (surface frame).

    TCP ±y along the motion, whichever is closer to ``current``, so the long side
    (``area_of_effect[0]``, along TCP +x) leads. Unwrapped to lie within π/2 of current.
    """
    theta = math.atan2(float(direction[1]), float(direction[0]))
    base = theta + math.pi / 2.0
    return base + math.pi * round((current - base) / math.pi)


def tcp_rotation(surface: Surface, yaw: float) -> np.ndarray:
    """World TCP orientation in contact: +z into the surface, +x at ``yaw`` in the plane."""
    return tcp_rotations(surface, np.array([yaw]))[0]


def tcp_rotations(surface: Surface, yaws: np.ndarray) -> np.ndarray:
    """:func:`tcp_rotation` at each of ``yaws`` [rad]: (N, 3, 3)."""
    frame = surface.transform[:3, :3]
    yaws = np.asarray(yaws, dtype=float).reshape(-1)
    x = np.cos(yaws)[:, None] * frame[:, 0] + np.sin(yaws)[:, None] * frame[:, 1]
    z0, z1, z2 = (-frame[:, 2]).tolist()
    # y = z × x, written out (np.cross computes the same products and differences, at
    # five times the cost: this is on the path of every IK target)
    y = np.column_stack(
        [z1 * x[:, 2] - z2 * x[:, 1], z2 * x[:, 0] - z0 * x[:, 2], z0 * x[:, 1] - z1 * x[:, 0]]
    )
    return np.stack([x, y, np.broadcast_to([z0, z1, z2], x.shape)], axis=2)


class _Builder:
    """Accumulates samples and segments."""

    def __init__(self, surface: Surface, action: str, medium: str) -> None:
        self.surface = surface
        self.action = action
        self.medium = medium
        self.xy: list[np.ndarray] = []
        self.height: list[float] = []
        self.yaw: list[float] = []
        self.contact: list[bool] = []
        self.segments: list[Segment] = []

    def add(
        self, kind: str, xy: np.ndarray, height: np.ndarray, yaw: np.ndarray, branch: int
    ) -> None:
        if len(xy) == 0:
            return
        start = len(self.xy)
        self.xy.extend(np.asarray(xy, dtype=float))
        self.height.extend(np.asarray(height, dtype=float))
        self.yaw.extend(np.asarray(yaw, dtype=float))
        self.contact.extend([kind == "contact"] * len(xy))
        labels = {"action": self.action, "medium": self.medium, "surface": self.surface.name}
        self.segments.append(Segment(kind, start, len(self.xy) - 1, branch=branch, **labels))

    def build(self) -> ToolPath:
        xy = np.array(self.xy).reshape(-1, 2)
        positions = self.surface.to_world(xy, np.array(self.height))
        rotations = tcp_rotations(self.surface, np.array(self.yaw))
        ref = np.where(np.array(self.contact)[:, None], positions, np.nan).reshape(-1, 3)
        return ToolPath(positions, rotations, ref, tuple(self.segments))


def _line(a: np.ndarray, b: np.ndarray, step: float, include_start: bool) -> np.ndarray:
    n = max(1, math.ceil(float(np.linalg.norm(b - a)) / step))
    t = np.linspace(0.0, 1.0, n + 1)
    if not include_start:
        t = t[1:]
    return a + (b - a) * t[:, None]


def _turn(start: float, end: float) -> np.ndarray:
    n = max(1, math.ceil(abs(end - start) / TURN_STEP_RAD))
    return np.linspace(start, end, n + 1)[1:]


def branch_yaws(
    points: np.ndarray,
    long_side: float,
    initial: float,
    keep_short: bool = False,
    *,
    first_default: bool = True,
) -> list[float]:
    """The footprint yaw on each edge of a branch (DESIGN §3, default tool yaw).

    Every edge gets the default yaw (TCP ±y along the motion) unless it is
    shorter than the long side, where DESIGN §3 lets the tool keep its current
    yaw; the first edge always gets the default (unless ``first_default`` is
    False: the tool is already down at ``initial``), and turns below
    ``KEEP_YAW_RAD`` are always skipped. On a short edge the yaw is kept

    - pushing (collect, skim): when the turn is below ``PUSH_KEEP_RAD``, so the
      pile on the leading face is carried on rather than partly dropped by a turn
      in place, while the medium stays at most (b/2) / cos θ ahead of the TCP
      (1.4 · b/2 at 45°), near the b/2 that the SDG's trees keep inside the
      surface;
    - absorbing (``keep_short``): always. Absorbing does not depend on the
      direction, and a footprint moving sideways still sweeps a path b wide,
      wider than the coverage nodes' spacing r_s; a turn in place costs up to
      2 s of execution time (90° at 1 rad/s and 2 rad/s²) and absorbs nothing
      new. Measured on the chopping board (seeds 0..4, TIAGo): keeping the yaw
      only for turns below 2·atan(b/a) ≈ 70°, where the kept footprint is at
      least as wide as the default, gave GRID 98.3 % in 41.9 s; keeping it on
      every short edge 97.2 % in 17.0 s (RRT 95.5 → 94.7 %, 26.5 → 16.7 s; KDE
      97.1 → 96.6 %, 21.5 → 15.8 s).

    Args:
        points: (L, 2) the branch's waypoints [m].
        long_side: The footprint's long side a [m].
        initial: The yaw [rad] the tool has before the branch.
        keep_short: Absorbing (see above) rather than pushing.
        first_default: Whether the first edge must take the default yaw (the tool
            comes down on it) or is judged like the others (it is in contact already).
    """
    keep_limit = math.inf if keep_short else PUSH_KEEP_RAD
    yaws: list[float] = []
    current = initial
    for i in range(len(points) - 1):
        delta = points[i + 1] - points[i]
        length = float(np.linalg.norm(delta))
        if length > 0.0:
            target = default_yaw(delta, current)
            turn = abs(target - current)
            forced = i == 0 and first_default
            if forced or (turn >= KEEP_YAW_RAD and (length >= long_side or turn >= keep_limit)):
                current = target
        yaws.append(current)
    return yaws


def branch_waypoints(sdg: Sdg, branch: Branch, footprint: Sequence[float]) -> np.ndarray:
    """The TCP waypoints (L, 2) [m] of a branch in contact, surface frame.

    The branch's nodes, except that a pushing branch (collect, skim) that ends
    at a junction rather than at its goal stops b/2 short of the junction node
    along its last edge (at most the whole edge, so it never backs up): the
    pile it pushes sits on its footprint's leading face, b/2 ahead of the
    TCP, so it is left centred on the junction node, where the branch swept
    through that node later picks all of it up. Stopping at the node itself
    would leave the pile b/2 beyond it, partly outside the later sweep's
    footprint whenever the two branches meet at an angle.
    """
    points = sdg.branch_points(branch).copy()
    if sdg.action == "absorb" or branch.goal is not None or len(points) < 2:
        return points
    delta = points[-1] - points[-2]
    length = float(np.linalg.norm(delta))
    if length > 0.0:
        points[-1] = points[-1] - delta * (min(float(footprint[1]) / 2.0, length) / length)
    return points


def ideal_tool_path(
    sdg: Sdg,
    surface: Surface,
    footprint: Sequence[float],
    *,
    action: str,
    medium: str,
    initial_yaw: float = 0.0,
    keep_short: bool = False,
) -> ToolPath:
    """Execute ``sdg`` with the ideal tool pose: approach, sweep, retract per branch.

    Args:
        sdg: The graph to execute, branches in execution order.
        surface: The surface the graph lies on.
        footprint: The tool's area of effect (a, b) [m]; a is the long side that leads.
        action: Label of the contact segments (``absorb``, ``collect``, ``skim``).
        medium: The medium the action works on.
        initial_yaw: The footprint yaw [rad] the tool starts with.
        keep_short: Keep the yaw on edges shorter than the long side (absorbing, whose
            effect does not depend on the direction; see :func:`branch_yaws`).
    """
    builder = _Builder(surface, action, medium)
    yaw = initial_yaw
    for index, branch in enumerate(sdg.branches):
        points = branch_waypoints(sdg, branch, footprint)
        yaws = branch_yaws(points, float(footprint[0]), yaw, keep_short)
        first_yaw = yaws[0] if yaws else yaw
        if builder.xy:
            last = builder.xy[-1]
            path = _line(last, points[0], TRANSIT_STEP_M, include_start=False)
            turn = np.linspace(yaw, first_yaw, len(path) + 1)[1:]
            builder.add("transit", path, np.full(len(path), RETRACT_M), turn, index)
        heights = np.arange(RETRACT_M, 0.0, -CONTACT_STEP_M)
        if not builder.xy:
            builder.add(
                "approach",
                np.repeat(points[:1], len(heights), 0),
                heights,
                np.full(len(heights), first_yaw),
                index,
            )
        else:
            builder.add(
                "approach",
                np.repeat(points[:1], len(heights) - 1, 0),
                heights[1:],
                np.full(len(heights) - 1, first_yaw),
                index,
            )
        xy = [points[0]]
        yaw_samples = [first_yaw]
        yaw = first_yaw
        for i, edge_yaw in enumerate(yaws):
            if edge_yaw != yaw:
                turn = _turn(yaw, edge_yaw)
                xy.extend([points[i]] * len(turn))
                yaw_samples.extend(turn)
                yaw = edge_yaw
            line = _line(points[i], points[i + 1], CONTACT_STEP_M, include_start=False)
            xy.extend(line)
            yaw_samples.extend([yaw] * len(line))
        builder.add("contact", np.array(xy), np.zeros(len(xy)), np.array(yaw_samples), index)
        up = heights[::-1]
        builder.add("retract", np.repeat(points[-1:], len(up), 0), up, np.full(len(up), yaw), index)
    return builder.build()
