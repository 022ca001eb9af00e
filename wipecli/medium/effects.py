"""What the footprint does to the particles it covers (DESIGN §3): absorb and push kernels.

Both work in place on the arrays :func:`~wipecli.medium.contact.apply_tool_path`
owns. Points of the surface plane are handled as complex numbers x + iy inside
the push loop: one complex multiply turns all particles into a footprint frame,
which keeps the per-sub-step numpy work (and call overhead) small.
"""

from __future__ import annotations

import math

import numpy as np

from wipecli.medium.footprint import (
    BOUNDARY_TOL_M,
    MIN_PUSH_M,
    PARALLEL_TOL,
    SubSteps,
    exit_edges,
    inside_any,
)
from wipecli.medium.particles import ParticleState

_CHUNK = 32
"""Sub-steps per candidate box in the push loop."""


def absorb(
    xy: np.ndarray,
    state: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    yaw: np.ndarray,
    half: tuple[float, float],
) -> None:
    """Every ``ON`` particle inside any of the footprint poses becomes ``ABSORBED``.

    Absorption only turns ``ON`` into ``ABSORBED`` and moves nothing, so the
    order of the poses does not matter and they are tested all at once.

    Args:
        xy: (N, 2) particle positions [m] (read).
        state: (N,) state codes (updated in place).
        cx, cy, yaw: (K,) footprint poses [m, m, rad].
        half: (a/2, b/2) [m].
    """
    on = np.flatnonzero(state == ParticleState.ON)
    hit = inside_any(xy[on, 0], xy[on, 1], cx, cy, yaw, half)
    state[on[hit]] = ParticleState.ABSORBED


def push(
    xy: np.ndarray,
    state: np.ndarray,
    edges: np.ndarray,
    steps: SubSteps,
    half: tuple[float, float],
    size: tuple[float, float],
) -> None:
    """Push the ``ON`` particles sub-step by sub-step (see ``apply_tool_path``).

    Args:
        xy: (N, 2) particle positions [m] (updated in place).
        state: (N,) state codes (updated in place: pushed off -> ``OFF``).
        edges: (N,) exit-edge codes (updated in place for new ``OFF`` particles).
        steps: The sub-step poses, in time order.
        half: (a/2, b/2) [m].
        size: (size_x, size_y) [m].
    """
    length = np.hypot(steps.dx, steps.dy)
    moving = np.flatnonzero(length >= MIN_PUSH_M)
    on = np.flatnonzero(state == ParticleState.ON)
    if moving.size == 0 or on.size == 0:
        return
    yaw = steps.yaw[moving]
    centre = steps.x[moving] + 1j * steps.y[moving]
    to_footprint = np.cos(yaw) - 1j * np.sin(yaw)
    direction = (steps.dx[moving] + 1j * steps.dy[moving]) / length[moving]
    local = direction * to_footprint
    # Exit points lie on the footprint, within its half-diagonal of the centre: a
    # footprint that keeps that far from every surface edge cannot push anything off.
    reach = math.hypot(*half) + 1e-9
    sx, sy = size
    near_edge = (
        (centre.real < reach)
        | (centre.real > sx - reach)
        | (centre.imag < reach)
        | (centre.imag > sy - reach)
    )
    ha, hb = half
    ha_in, hb_in = ha + BOUNDARY_TOL_M, hb + BOUNDARY_TOL_M
    poses = list(
        zip(
            centre.tolist(),
            to_footprint.tolist(),
            direction.tolist(),
            local.real.tolist(),
            local.imag.tolist(),
            near_edge.tolist(),
            strict=True,
        )
    )
    # An OFF particle's entry becomes NaN, which no inside test accepts.
    z = xy[on, 0] + 1j * xy[on, 1]
    for first in range(0, len(poses), _CHUNK):
        # Only particles inside a footprint move, and the chunk's footprints lie in
        # this box, so particles outside it at the chunk's start stay untouched.
        box = centre[first : first + _CHUNK]
        candidates = np.flatnonzero(
            (z.real >= box.real.min() - reach)
            & (z.real <= box.real.max() + reach)
            & (z.imag >= box.imag.min() - reach)
            & (z.imag <= box.imag.max() + reach)
        )
        if candidates.size == 0:
            continue
        zc = z[candidates]
        for c, rot, u, ux, uy, near in poses[first : first + _CHUNK]:
            w = (zc - c) * rot
            j = np.flatnonzero((np.abs(w.real) <= ha_in) & (np.abs(w.imag) <= hb_in))
            if j.size == 0:
                continue
            wj = w[j]
            moved = zc[j] + _exit_distance(wj.real, wj.imag, ux, uy, ha, hb) * u
            if near:
                out = (
                    (moved.real < 0.0) | (moved.real > sx) | (moved.imag < 0.0) | (moved.imag > sy)
                )
                if out.any():
                    gone = j[out]
                    index = on[candidates[gone]]
                    start = np.column_stack((zc[gone].real, zc[gone].imag))
                    end = np.column_stack((moved[out].real, moved[out].imag))
                    edges[index] = exit_edges(start, end, size)
                    state[index] = ParticleState.OFF
                    xy[index] = end
                    moved[out] = np.nan
            zc[j] = moved
        z[candidates] = zc
    still_on = ~np.isnan(z.real)
    xy[on[still_on], 0] = z.real[still_on]
    xy[on[still_on], 1] = z.imag[still_on]


def _exit_distance(
    xp: np.ndarray, yp: np.ndarray, ux: float, uy: float, ha: float, hb: float
) -> np.ndarray:
    """Distance [m] along the unit direction (ux, uy) from points inside to the rectangle's edge.

    All in the footprint frame; ``max(0, min_j (sign(u_j) h_j - p_j) / u_j)`` over
    the axes whose direction component exceeds ``PARALLEL_TOL`` (see the tie
    notes in :mod:`wipecli.medium.footprint`).
    """
    t = None
    for coord, u, h in ((xp, ux, ha), (yp, uy, hb)):
        if abs(u) > PARALLEL_TOL:
            t_axis = (math.copysign(h, u) - coord) / u
            t = t_axis if t is None else np.minimum(t, t_axis)
    return np.maximum(t, 0.0)
