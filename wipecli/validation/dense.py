"""Checks on the trajectory interpolated linearly in joint space (DESIGN §3 Validation).

Each interval between points i and i+1 is split into
``n_i = max(1, ceil(Δtcp / step_m), ceil(max|Δq| / step_rad))`` equal steps, so
consecutive checked configurations are at most ``step_m`` apart at the TCP (as
the chord between the interval's ends) and ``step_rad`` in every joint. The
points themselves and the ``n_i - 1`` samples inside each interval are checked;
nothing more, since collision checks dominate the cost.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wipecli.medium.contact import ContactSurface, beyond_bounds, in_contact_with_surface
from wipecli.robot.model import RobotModel
from wipecli.trajectory.kinematics import tcp_poses
from wipecli.trajectory.trajectory import TrajectoryToolPath
from wipecli.validation.report import Violation

CollisionCheck = Callable[[np.ndarray, int, bool], list[str]]
"""``collides(q, index, in_contact)``: names of colliding body pairs at q, a configuration
at stored point ``index`` or on the move from it to the next (so the check can use the
tool held and the surface wiped there); the tool touching that surface's body is allowed
when ``in_contact``."""

_CEIL_SLACK = 1e-9  # a step of exactly 1 cm or 0.01 rad needs no extra subdivision


def subdivisions(
    positions: np.ndarray, tcp_xyz: np.ndarray, step_m: float = 0.01, step_rad: float = 0.01
) -> np.ndarray:
    """(P-1,) number of equal steps per interval (see the module docstring)."""
    tcp = np.linalg.norm(np.diff(tcp_xyz, axis=0), axis=1) / step_m
    joint = np.abs(np.diff(positions, axis=0)).max(axis=1, initial=0.0) / step_rad
    return np.maximum(1, np.ceil(np.maximum(tcp, joint) - _CEIL_SLACK)).astype(np.int64)


def interior_samples(
    positions: np.ndarray, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The samples strictly inside the intervals.

    Returns:
        ``(interval, t, q)``: (M,) the interval's first point, (M,) the fraction
        along it in (0, 1), and (M, n) the configurations.
    """
    inner = counts - 1
    interval = np.repeat(np.arange(len(counts)), inner)
    first = np.cumsum(inner) - inner
    k = np.arange(len(interval)) - np.repeat(first, inner) + 1
    t = k / counts[interval]
    q = positions[interval] + t[:, None] * (positions[interval + 1] - positions[interval])
    return interval, t, q


def check_collisions(
    collides: CollisionCheck,
    positions: np.ndarray,
    contact: np.ndarray,
    samples: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> tuple[list[Violation], int]:
    """Call ``collides`` on every point and interior sample.

    A sample inside an interval counts as in contact when either end does (the
    tool arrives at or leaves the surface there).

    Returns:
        The collision violations and the number of configurations checked.
    """
    found: list[Violation] = []
    for i, q in enumerate(positions):
        pairs = collides(q, i, bool(contact[i]))
        if pairs:
            found.append(_collision(i, pairs, f"at point {i}"))
    interval, t, qs = samples
    touching = contact[interval] | contact[np.minimum(interval + 1, len(contact) - 1)]
    for j in range(len(interval)):
        i = int(interval[j])
        pairs = collides(qs[j], i, bool(touching[j]))
        if pairs:
            found.append(_collision(i, pairs, f"at {t[j]:.3f} of the way from {i} to {i + 1}"))
    return found, len(positions) + len(interval)


def _collision(index: int, pairs: list[str], where: str) -> Violation:
    return Violation(
        index, "collision", None, float(len(pairs)), 0.0, f"collision {where}: {', '.join(pairs)}"
    )


def check_tcp_deviation(
    robot: RobotModel,
    tcp_xyz: np.ndarray,
    tool_path: TrajectoryToolPath,
    samples: tuple[np.ndarray, np.ndarray, np.ndarray],
    tolerance_m: float = 0.01,
) -> tuple[list[Violation], float]:
    """TCP distance from ``ref`` at the points that have one, and inside intervals between
    two of them.

    The planner gives a reference to its contact points. A point that has one is
    checked whatever its flag says: a contact point that drifted off its surface's
    reach is no longer flagged in contact, and its drift is a deviation all the same.
    Inside such an interval the reference is the linear interpolation of the two
    refs; forward kinematics is computed only for those samples.

    Returns:
        The violations and the largest deviation found [m] (0 without contact).
    """
    has_ref = ~np.isnan(tool_path.ref).any(axis=1)
    found: list[Violation] = []
    deviation = np.linalg.norm(tcp_xyz - np.where(has_ref[:, None], tool_path.ref, 0.0), axis=1)
    deviation = np.where(has_ref, deviation, 0.0)
    for i in np.flatnonzero(deviation > tolerance_m):
        found.append(_deviation(int(i), float(deviation[i]), tolerance_m, f"at point {i}"))
    worst = float(deviation.max(initial=0.0))
    interval, t, qs = samples
    if len(interval):
        both = has_ref[interval] & has_ref[interval + 1]
        interval, t, qs = interval[both], t[both], qs[both]
    if len(interval):
        a, b = tool_path.ref[interval], tool_path.ref[interval + 1]
        target = a + t[:, None] * (b - a)
        inner = np.linalg.norm(tcp_poses(robot, qs)[:, :3, 3] - target, axis=1)
        worst = max(worst, float(inner.max()))
        for j in np.flatnonzero(inner > tolerance_m):
            i = int(interval[j])
            where = f"at {t[j]:.3f} of the way from {i} to {i + 1}"
            found.append(_deviation(i, float(inner[j]), tolerance_m, where))
    return found, worst


def _deviation(index: int, value: float, limit: float, where: str) -> Violation:
    return Violation(
        index, "tcp_deviation", None, value, limit,
        f"the TCP is {value * 1000:.1f} mm from its reference {where}",
    )  # fmt: skip


@dataclass(frozen=True)
class GeometricContact:
    """Per point, what the geometry says of its contact (DESIGN §3 Contact).

    Attributes:
        touching: (P,) whether the TCP is in contact.
        height: (P,) its height [m] above the nearest plane it is checked against.
        beyond: (P,) how far [m] its projection lies beyond that surface's reach.
    """

    touching: np.ndarray
    height: np.ndarray
    beyond: np.ndarray


def geometric_contact(
    poses: np.ndarray, point_surfaces: list[str | None], surfaces: Mapping[str, ContactSurface]
) -> GeometricContact:
    """Per point, whether the geometry puts the TCP in contact, and where it is.

    A point is checked against its segment's surface; a point whose segment names
    no surface of ``surfaces`` is in contact if it touches any of them.
    """
    touching = np.zeros(len(poses), dtype=bool)
    height = np.full(len(poses), np.inf)
    beyond = np.zeros(len(poses))
    for name, surface in surfaces.items():
        on, local = in_contact_with_surface(poses[:, :3, 3], poses[:, :3, 2], surface)
        mine = np.array([s == name or s not in surfaces for s in point_surfaces])
        touching |= mine & on
        nearer = mine & (np.abs(local[:, 2]) < np.abs(height))
        height = np.where(nearer, local[:, 2], height)
        outside = np.maximum(beyond_bounds(local[:, :2], surface.size) - surface.reach, 0.0)
        beyond = np.where(nearer, outside, beyond)
    return GeometricContact(touching, height, beyond)


def check_contact_flags(contact: np.ndarray, geometry: GeometricContact) -> list[Violation]:
    """The contact flag of each point agrees with the geometry (:func:`geometric_contact`)."""
    found = []
    for i in np.flatnonzero(geometry.touching != contact):
        says = "in contact" if contact[i] else "not in contact"
        where = f"TCP {geometry.height[i] * 1000:.1f} mm from the plane"
        if geometry.beyond[i] > 0.0:
            where += f", {geometry.beyond[i] * 1000:.1f} mm beyond the surface's reach"
        found.append(
            Violation(
                int(i), "contact_flag", None, float(geometry.height[i]), 0.005,
                f"point {i} is flagged {says}, but the geometry says otherwise ({where})",
            )
        )  # fmt: skip
    return found


AWAY_KINDS = frozenset({"transit", "base"})
"""Segment kinds whose points must not touch a surface (approaches and retracts pass
through the 5 mm contact band on their way to and from it)."""
LIFT_OFF_M = 0.005
"""How far [m] from the contact segment's end (start) a transit right after (before)
it may still touch: no farther than the contact band is deep."""


def check_contact_segments(
    contact: np.ndarray, segments: Sequence[Any], tcp: np.ndarray
) -> list[Violation]:
    """No point of a transit or base segment touches a surface: the tool may touch a
    surface only in contact segments and at the ends of the moves that lead to and
    from them (issue 4, DESIGN §1), and the replay counts only the contact segments'
    points. The ends are the approaches and retracts, and the points from the start
    (to the end) of a transit right after (before) a contact segment that keep
    touching within :data:`LIFT_OFF_M` of that segment's last (first) TCP position:
    the planner's transit that leaves from the surface where no retract was
    possible. ``contact`` is per point whether the TCP touches (by the geometry where
    the surfaces are known, :func:`geometric_contact`; else the file's flags), ``tcp``
    the (P, 3) TCP positions [m]."""
    found = []
    for n, s in enumerate(segments):
        if s.kind not in AWAY_KINDS:
            continue
        touching = np.asarray(contact[s.start : s.end + 1], dtype=bool).copy()
        points = tcp[s.start : s.end + 1]
        before = segments[n - 1] if n > 0 else None
        if before is not None and before.kind == "contact" and before.end + 1 >= s.start:
            near = np.linalg.norm(points - tcp[before.end], axis=1) <= LIFT_OFF_M
            touching[: _leading_run(touching & near)] = False  # lifting off the surface
        after = segments[n + 1] if n + 1 < len(segments) else None
        if after is not None and after.kind == "contact" and after.start <= s.end + 1:
            near = np.linalg.norm(points - tcp[after.start], axis=1) <= LIFT_OFF_M
            trailing = _leading_run((touching & near)[::-1])
            touching[len(touching) - trailing :] = False  # touching down
        for i in np.flatnonzero(touching):
            index = int(s.start + i)
            found.append(
                Violation(
                    index, "contact_flag", None, 1.0, 0.0,
                    f"point {index} is in contact with a surface, but lies in a {s.kind} "
                    "segment: the tool may touch only in contact segments",
                )
            )  # fmt: skip
    return found


def _leading_run(flags: np.ndarray) -> int:
    """How many of ``flags`` are True from the first on."""
    off = np.flatnonzero(~flags)
    return int(off[0]) if len(off) else len(flags)


def check_tool_path(
    tool_path: TrajectoryToolPath,
    poses: np.ndarray,
    tolerance_m: float = 1e-3,
    tolerance_rad: float = 1e-3,
) -> list[Violation]:
    """The stored TCP poses match forward kinematics of the positions."""
    distance = np.linalg.norm(tool_path.xyz - poses[:, :3, 3], axis=1)
    relative = np.einsum("kji,kjl->kil", tool_path.rotations(), poses[:, :3, :3])
    cos = np.clip((np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    found = []
    for i in np.flatnonzero((distance > tolerance_m) | (angle > tolerance_rad)):
        found.append(
            Violation(
                int(i), "tool_path", None, float(distance[i]), tolerance_m,
                f"the stored TCP pose is {distance[i] * 1000:.2f} mm and "
                f"{math.degrees(angle[i]):.3f}° from forward kinematics",
            )
        )  # fmt: skip
    return found
