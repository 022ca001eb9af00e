"""Algorithm 1: path following that iterates the tool's free DOF, with a global fallback.

Per SDG edge (Sec. 5.1): interpolate the tool pose at ≤ 1 cm, try the default
yaw, then the free-DOF alternatives in the order of
:func:`~wipecli.motion.free_dof.yaw_offsets` (by the footprint's turn); a pose is valid when IK
succeeds (Eq. 7), nothing collides and no joint moves more than 0.1 rad from
the previous pose. On failure the edge is retried from its start with the next
alternative. When none succeeds, the edge goes to the global method
(:mod:`wipecli.motion.ladder`). A push tries only the alternatives whose turned
footprint keeps what it pushes on the surface, as the SDG's trees do for the
default yaw (:func:`~wipecli.sdg.sweep_rule.sweeps_keep_on`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.ik import DEFAULT_OPTIONS
from wipecli.scene.surface import Surface
from wipecli.toolpath.ideal import CONTACT_STEP_M, tcp_rotation

TURN_STEP_RAD = 0.05
"""Largest yaw step of a turn in place [rad]."""
SWEEP_STEP_M = CONTACT_STEP_M - 2.0 * DEFAULT_OPTIONS.position_tolerance_m
"""Largest step between an edge's interpolated TCP targets [m]: each is solved to within
the IK's position tolerance, so the TCP points stay within the 1 cm of DESIGN §2.4."""


def sweep_steps(a: np.ndarray, b: np.ndarray) -> int:
    """How many steps of at most :data:`SWEEP_STEP_M` the sweep from a to b takes (≥ 1)."""
    return max(1, math.ceil(float(np.linalg.norm(b - a)) / SWEEP_STEP_M - 1e-9))


def tcp_target(surface: Surface, xy: np.ndarray, yaw: float, height: float = 0.0) -> np.ndarray:
    """World TCP pose over surface point ``xy`` at ``height`` [m], +z into the surface."""
    pose = np.eye(4)
    pose[:3, :3] = tcp_rotation(surface, yaw)
    pose[:3, 3] = surface.to_world(np.asarray(xy, dtype=float)[None, :], height)[0]
    return pose


@dataclass(frozen=True)
class EdgePoses:
    """The interpolated tool poses of one edge for one yaw: a turn in place, then the sweep."""

    xy: np.ndarray  # (S, 2) surface-frame TCP positions [m]
    yaw: np.ndarray  # (S,) footprint yaw [rad]

    def targets(self, surface: Surface) -> list[np.ndarray]:
        return [tcp_target(surface, p, y) for p, y in zip(self.xy, self.yaw, strict=True)]


def edge_poses(a: np.ndarray, b: np.ndarray, yaw_from: float, yaw_to: float) -> EdgePoses:
    """Poses from node a (at ``yaw_from``) turning to ``yaw_to``, then sweeping to node b.

    The start pose itself (a, ``yaw_from``) is not included: it is where the
    previous edge ended.
    """
    turns = max(0, math.ceil(abs(yaw_to - yaw_from) / TURN_STEP_RAD - 1e-9))
    turn_yaw = np.linspace(yaw_from, yaw_to, turns + 1)[1:]
    steps = sweep_steps(a, b)
    t = np.linspace(0.0, 1.0, steps + 1)[1:]
    xy = np.vstack([np.repeat(a[None, :], len(turn_yaw), axis=0), a + (b - a) * t[:, None]])
    yaw = np.concatenate([turn_yaw, np.full(len(t), yaw_to)])
    return EdgePoses(xy, yaw)


@dataclass(frozen=True)
class EdgeSolution:
    """The joint path of one edge: configurations and the poses they reach."""

    configurations: list[np.ndarray]
    poses: EdgePoses
    offset: float
    method: str  # "local" or "global"
    reconnect: bool = False  # the tool must lift off and approach again before it

    @property
    def end_yaw(self) -> float:
        return float(self.poses.yaw[-1])


def follow_local(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q_start: np.ndarray,
    poses: EdgePoses,
) -> list[np.ndarray]:
    """Algorithm 1's inner loop: the valid prefix of the edge's joint path from ``q_start``."""
    path: list[np.ndarray] = []
    q = q_start
    for target in poses.targets(surface):
        result = ctx.ik(target, q)
        if not result.success or not ctx.step_ok(q, result.q) or not ctx.free(result.q, allowed):
            break
        if not ctx.segment_free(q, result.q, allowed, filled=False):  # the step, as validated
            break
        q = np.array(result.q)
        path.append(q)
    return path


def follow_edge(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q_start: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    yaw_start: float,
    yaw_default: float,
    offsets: np.ndarray,
    keeps_on: Callable[[float], bool] | None = None,
) -> EdgeSolution | None:
    """Resolve one SDG edge a → b (Algorithm 1), falling back to the global method.

    Args:
        ctx: The motion context.
        surface: The surface being wiped.
        allowed: Scene objects the tool may touch (the surface's body).
        q_start: The configuration at node a (the previous edge's end).
        a: Start node (surface frame) [m].
        b: End node [m].
        yaw_start: Footprint yaw at node a [rad].
        yaw_default: The edge's default yaw (DESIGN §3) [rad].
        offsets: Free-DOF yaw offsets in the order to try
            (:func:`~wipecli.motion.free_dof.yaw_offsets`).
        keeps_on: For a push, whether the sweep at an offset keeps what it pushes
            on the surface (the turned footprint leads with other faces,
            :func:`~wipecli.sdg.sweep_rule.sweeps_keep_on`); an offset it refuses is
            not tried, locally or globally. The first offset (0, the ideal path's, when
            the task's range holds it) is always tried.

    Returns:
        The edge's joint path, or None when even the global method finds none.
    """
    from wipecli.motion.ladder import solve_ladder

    if ctx.out_of_reach(q_start, surface.to_world(b[None, :])[0], surface.normal):
        return None
    end_reached = False
    tried: list[float] = []  # in order, what the global method may try too
    for k, offset in enumerate(offsets):
        if k > 0 and keeps_on is not None and not keeps_on(float(offset)):
            continue
        tried.append(float(offset))
        poses = edge_poses(a, b, yaw_start, nearest_turn(yaw_start, yaw_default + offset))
        path = follow_local(ctx, surface, allowed, q_start, poses)
        if len(path) == len(poses.xy):
            ctx.stats.local_edges += 1
            ctx.stats.yaw_switches += int(k > 0)
            return EdgeSolution(path, poses, float(offset), "local")
        end_reached = end_reached or _has_ik(ctx, surface, q_start, b, float(poses.yaw[-1]))
    if not end_reached:
        return None  # no IK at b for any yaw tried: the caller splits the branch, touches down anew
    ctx.stats.global_edges += 1
    return solve_ladder(
        ctx, surface, allowed, q_start, a, b, yaw_start, yaw_default, np.array(tried)
    )


def _has_ik(
    ctx: MotionContext, surface: Surface, q: np.ndarray, xy: np.ndarray, yaw: float
) -> bool:
    """Whether IK warm-started at ``q`` reaches the pose at ``xy`` with ``yaw`` (no checks)."""
    return ctx.ik(tcp_target(surface, xy, yaw), q).success


def nearest_turn(current: float, target: float) -> float:
    """``target`` shifted by whole turns to lie within π of ``current`` [rad]."""
    return target + 2.0 * math.pi * round((current - target) / (2.0 * math.pi))
