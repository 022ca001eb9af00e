"""The contact model of DESIGN §3 (Sec. 3): when the tool touches, and what it does to particles.

Everything here works in the surface frame (+z is the surface normal): the
caller expresses the executed tool path (forward kinematics of the
trajectory, or the ideal path with ``--cartesian``) in that frame and passes
only the particles of the medium the executing action manipulates.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike

from wipecli.medium.effects import absorb, push
from wipecli.medium.footprint import interpolate_substeps
from wipecli.medium.particles import NO_EDGE, Particles

CONTACT_DISTANCE_M = 0.005
"""A sample is in contact when its TCP origin is at most this far from the surface plane [m]."""

CONTACT_ANGLE_RAD = math.radians(15.0)
"""... and TCP +z is at most this far from the surface's -normal [rad]."""

Effect = Literal["absorb", "push"]
EFFECTS: tuple[str, ...] = ("absorb", "push")


class ContactSurface(Protocol):
    """What the contact test needs of a surface (``wipecli.scene.Surface`` has it)."""

    @property
    def transform(self) -> np.ndarray:
        """World pose of the surface frame, 4×4, at a corner; +z is the normal."""
        ...

    @property
    def size(self) -> tuple[float, float]:
        """Extent (x, y) [m] along the frame's axes."""
        ...

    @property
    def reach(self) -> float:
        """How far [m] beyond its bounds a TCP can still be in contact with it."""
        ...


REACH_SLACK_M = 1e-9
"""A point this far beyond the reach still lies within it (as the footprint's boundary
includes points a rounding error outside)."""


def beyond_bounds(xy_s: ArrayLike, size: tuple[float, float]) -> np.ndarray:
    """(M,) distance [m] of surface-frame points (x, y) from the rectangle
    [0, size_x] × [0, size_y]; 0 inside it."""
    xy = np.atleast_2d(np.asarray(xy_s, dtype=np.float64))
    dx = np.maximum(np.maximum(-xy[:, 0], xy[:, 0] - size[0]), 0.0)
    dy = np.maximum(np.maximum(-xy[:, 1], xy[:, 1] - size[1]), 0.0)
    return np.hypot(dx, dy)


def within_reach(
    xy_s: ArrayLike, size: tuple[float, float] | None, reach: float = math.inf
) -> np.ndarray:
    """Which surface-frame points (x, y) lie within ``reach`` [m] of the rectangle
    [0, size_x] × [0, size_y] (all of them if ``size`` is None or ``reach`` infinite)."""
    xy = np.atleast_2d(np.asarray(xy_s, dtype=np.float64))
    if size is None or math.isinf(reach):
        return np.ones(len(xy), dtype=bool)
    return beyond_bounds(xy, size) <= reach + REACH_SLACK_M


def in_contact(
    tcp_positions_s: ArrayLike,
    tcp_z_axes_s: ArrayLike,
    size: tuple[float, float] | None = None,
    reach: float = math.inf,
) -> np.ndarray:
    """Which tool-path samples are in contact (DESIGN §3, over the surface's area).

    Contact when ``|z| <= CONTACT_DISTANCE_M``, the angle between TCP +z and the
    surface's -normal (0, 0, -1) is ``<= CONTACT_ANGLE_RAD`` (both bounds
    included), and the TCP's projection lies within ``reach`` of the surface's
    rectangle (:func:`within_reach`). DESIGN §3 leaves the plane unbounded; then a
    surface across the room whose plane passes through the hand would count a
    transit as touching it. With ``reach`` the half-diagonal r_s of the largest
    footprint that wipes there, no footprint at a sample beyond it overlaps the
    surface. The particle replay (:meth:`ToolSamples.from_tcp_poses`) still takes
    the unbounded plane: a move from beyond the reach onto the surface sweeps it
    between its samples.

    Args:
        tcp_positions_s: (M, 3) TCP origins in the surface frame [m].
        tcp_z_axes_s: (M, 3) TCP +z axes in the surface frame (any length > 0).
        size: The surface's extent (x, y) [m]; None for the unbounded plane.
        reach: How far beyond the rectangle the TCP may be [m].

    Returns:
        (M,) bool.
    """
    p = np.atleast_2d(np.asarray(tcp_positions_s, dtype=np.float64))
    z = np.atleast_2d(np.asarray(tcp_z_axes_s, dtype=np.float64))
    if p.shape != z.shape or p.shape[1:] != (3,):
        raise ValueError(f"expected two (M, 3) arrays, got {p.shape} and {z.shape}")
    lateral = np.hypot(z[:, 0], z[:, 1])
    if np.any((lateral == 0.0) & (z[:, 2] == 0.0)):
        raise ValueError("a TCP z axis has zero length")
    tilt = np.arctan2(lateral, -z[:, 2])
    touching = (np.abs(p[:, 2]) <= CONTACT_DISTANCE_M) & (tilt <= CONTACT_ANGLE_RAD)
    return touching & within_reach(p[:, :2], size, reach)


def in_contact_with_surface(
    positions_w: ArrayLike, z_axes_w: ArrayLike, surface: ContactSurface
) -> tuple[np.ndarray, np.ndarray]:
    """World-frame TCP samples in contact with ``surface``, and their surface-frame positions.

    Returns:
        ``(contact, local)``: (M,) bool and (M, 3) TCP origins in the surface frame [m].
    """
    transform = np.asarray(surface.transform, dtype=np.float64)
    rotation, origin = transform[:3, :3], transform[:3, 3]
    p = np.atleast_2d(np.asarray(positions_w, dtype=np.float64))
    z = np.atleast_2d(np.asarray(z_axes_w, dtype=np.float64))
    local = (p - origin) @ rotation
    return in_contact(local, z @ rotation, surface.size, surface.reach), local


def in_contact_with_any(
    positions_w: ArrayLike, z_axes_w: ArrayLike, surfaces: Iterable[ContactSurface]
) -> np.ndarray:
    """World-frame TCP samples in contact with any of ``surfaces``.

    Args:
        positions_w: (M, 3) TCP origins in the world frame [m].
        z_axes_w: (M, 3) TCP +z axes in the world frame.
        surfaces: The surfaces (frame, extent and reach).
    """
    p = np.atleast_2d(np.asarray(positions_w, dtype=np.float64))
    flags = np.zeros(len(p), dtype=bool)
    for surface in surfaces:
        flags |= in_contact_with_surface(p, z_axes_w, surface)[0]
    return flags


def footprint_yaw(tcp_x_axes_s: ArrayLike) -> np.ndarray:
    """Footprint yaw [rad]: the angle of TCP +x projected into the surface plane.

    Args:
        tcp_x_axes_s: (M, 3) TCP +x axes in the surface frame.

    Returns:
        (M,) yaw in (-pi, pi] about the surface normal, from the surface's +x.
    """
    x_axes = np.atleast_2d(np.asarray(tcp_x_axes_s, dtype=np.float64))
    return np.arctan2(x_axes[:, 1], x_axes[:, 0])


def _frozen(value: ArrayLike, dtype: type) -> np.ndarray:
    array = np.array(value, dtype=dtype, copy=True).reshape(-1)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class ToolSamples:
    """A tool path as the contact model sees it, one entry per sample.

    Attributes:
        x, y: (M,) TCP projection onto the surface, surface frame [m].
        yaw: (M,) footprint yaw [rad] (see :func:`footprint_yaw`).
        contact: (M,) bool, whether the sample is in contact (see :func:`in_contact`).
        z: (M,) TCP height above the surface plane [m]; zeros if not given. Used
            only for the Cartesian distance.
    """

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    contact: np.ndarray
    z: np.ndarray | None = None

    def __post_init__(self) -> None:
        fields = {name: _frozen(getattr(self, name), np.float64) for name in ("x", "y", "yaw")}
        fields["contact"] = _frozen(self.contact, bool)
        fields["z"] = _frozen(np.zeros(len(fields["x"])) if self.z is None else self.z, np.float64)
        lengths = {name: len(value) for name, value in fields.items()}
        if len(set(lengths.values())) != 1:
            raise ValueError(f"ToolSamples arrays differ in length: {lengths}")
        for name in ("x", "y", "yaw", "z"):
            if not np.isfinite(fields[name]).all():
                raise ValueError(f"ToolSamples.{name} must be finite")
        for name, value in fields.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_tcp_poses(cls, positions_s: ArrayLike, rotations_s: ArrayLike) -> ToolSamples:
        """Samples from TCP poses in the surface frame; contact (on the unbounded plane,
        DESIGN §3) and yaw from the geometry.

        Args:
            positions_s: (M, 3) TCP origins in the surface frame [m].
            rotations_s: (M, 3, 3) TCP orientations in the surface frame (columns
                are the TCP axes).
        """
        p = np.atleast_2d(np.asarray(positions_s, dtype=np.float64))
        r = np.asarray(rotations_s, dtype=np.float64).reshape(-1, 3, 3)
        return cls(
            x=p[:, 0],
            y=p[:, 1],
            yaw=footprint_yaw(r[:, :, 0]),
            contact=in_contact(p, r[:, :, 2]),
            z=p[:, 2],
        )

    def __len__(self) -> int:
        return int(self.x.shape[0])


@dataclass(frozen=True, eq=False)
class ContactRecord:
    """What a replay did besides the new particle states.

    Attributes:
        exit_edges: (N,) int8 per particle: the index into ``SURFACE_EDGES`` of the
            edge an ``OFF`` particle left by, ``NO_EDGE`` (-1) otherwise.
        substeps: Number of interpolated sub-step poses replayed.
    """

    exit_edges: np.ndarray
    substeps: int


def apply_tool_path(
    particles: Particles,
    samples: ToolSamples,
    footprint: tuple[float, float],
    effect: Effect,
    surface_size: tuple[float, float],
    *,
    prior_exit_edges: ArrayLike | None = None,
) -> tuple[Particles, ContactRecord]:
    """Replay a tool path over one medium with the rules of DESIGN §3.

    Between consecutive in-contact samples the footprint moves in sub-steps
    (:func:`~wipecli.medium.footprint.interpolate_substeps`); a particle is inside
    when ``|x'| <= a/2`` and ``|y'| <= b/2`` in the footprint frame.

    * ``absorb``: at the first sample of every contact run and at every sub-step
      pose, each ``ON`` particle inside becomes ``ABSORBED``.
    * ``push`` (collect, skim): at every sub-step pose whose move is at least
      ``MIN_PUSH_M``, each ``ON`` particle inside moves along the sub-step's
      in-plane direction to the exit point of that ray through the footprint; a
      push ending outside ``[0, size_x] x [0, size_y]`` makes the particle
      ``OFF``, and the first boundary line the push crossed is its exit edge.
      Sub-steps are replayed in order, so a pushed particle (on the leading
      edge) is carried along by the next sub-step.

    Args:
        particles: The medium before the replay.
        samples: The tool path in the surface frame.
        footprint: Area of effect (a, b) [m] along TCP +x and +y.
        effect: ``"absorb"`` or ``"push"``.
        surface_size: (size_x, size_y) [m].
        prior_exit_edges: (N,) exit edges from an earlier replay of this medium,
            kept for particles that were already ``OFF``; default all ``NO_EDGE``.

    Returns:
        The medium after the replay and the :class:`ContactRecord`.
    """
    a, b = (float(v) for v in footprint)
    if not (a > 0.0 and b > 0.0 and math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"footprint must be two positive lengths [m], got {footprint!r}")
    if effect not in EFFECTS:
        raise ValueError(f"unknown effect {effect!r}; valid: {', '.join(EFFECTS)}")
    size = (float(surface_size[0]), float(surface_size[1]))
    edges = np.full(len(particles), NO_EDGE, dtype=np.int8)
    if prior_exit_edges is not None:
        edges[:] = np.asarray(prior_exit_edges, dtype=np.int8).reshape(len(particles))
    steps = interpolate_substeps(samples.x, samples.y, samples.yaw, samples.contact, min(a, b))
    half = (a / 2.0, b / 2.0)
    xy = np.array(particles.xy)
    state = np.array(particles.state)
    if effect == "absorb":
        run_start = samples.contact & ~np.concatenate(([False], samples.contact[:-1]))
        poses = (
            np.concatenate((samples.x[run_start], steps.x)),
            np.concatenate((samples.y[run_start], steps.y)),
            np.concatenate((samples.yaw[run_start], steps.yaw)),
        )
        absorb(xy, state, *poses, half)
    else:
        push(xy, state, edges, steps, half, size)
    edges.setflags(write=False)
    return particles.with_updates(xy=xy, state=state), ContactRecord(edges, len(steps))
