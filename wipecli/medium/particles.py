"""The particle medium of Sec. 3 (Eq. 1): N particles on a surface, each in one state.

Positions are in the surface frame [m]: origin at a corner of the surface, x in
``[0, size_x]``, y in ``[0, size_y]``, +z the surface normal.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

SURFACE_EDGES: tuple[str, ...] = ("+x", "-x", "+y", "-y")
"""The surface's edges, in the order their integer codes index: ``+x`` is the line
x = size_x, ``-x`` is x = 0, ``+y`` is y = size_y, ``-y`` is y = 0."""

NO_EDGE = -1
"""Exit-edge code of a particle that has not left the surface."""


class ParticleState(IntEnum):
    """State of one particle (DESIGN §3)."""

    ON = 0
    """Lies on the surface."""
    ABSORBED = 1
    """Soaked up by the tool (absorb)."""
    OFF = 2
    """Pushed over the surface boundary (collect, skim)."""


def _frozen_array(
    value: ArrayLike, dtype: type, shape: tuple[int | None, ...], name: str
) -> np.ndarray:
    array = np.array(value, dtype=dtype, copy=True)
    if array.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(array.shape, shape, strict=True)
    ):
        wanted = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"Particles.{name} must have shape {wanted}, got {array.shape}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Particles:
    """The state of one medium: initial and current positions and per-particle states.

    The arrays are copied on construction and made read-only, so a value never
    changes once built; use :meth:`with_updates` to get a changed copy.

    Attributes:
        xy0: (N, 2) initial positions in the surface frame [m].
        xy: (N, 2) current positions in the surface frame [m]; an ``OFF`` particle
            keeps the position its last push took it to (outside the surface).
        state: (N,) int8 :class:`ParticleState` codes.
    """

    xy0: np.ndarray
    xy: np.ndarray
    state: np.ndarray

    def __post_init__(self) -> None:
        xy0 = _frozen_array(self.xy0, np.float64, (None, 2), "xy0")
        xy = _frozen_array(self.xy, np.float64, (None, 2), "xy")
        state = _frozen_array(self.state, np.int8, (None,), "state")
        if not xy0.shape[0] == xy.shape[0] == state.shape[0]:
            raise ValueError(
                f"Particles arrays disagree on N: xy0 {xy0.shape}, xy {xy.shape}, "
                f"state {state.shape}"
            )
        if not (np.isfinite(xy0).all() and np.isfinite(xy).all()):
            raise ValueError("Particles positions must be finite")
        if state.size and (state.min() < ParticleState.ON or state.max() > ParticleState.OFF):
            raise ValueError("Particles.state holds codes outside ParticleState (0, 1, 2)")
        object.__setattr__(self, "xy0", xy0)
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "state", state)

    @classmethod
    def from_positions(cls, xy: ArrayLike) -> Particles:
        """A fresh medium: every particle ``ON`` at its initial position.

        Args:
            xy: (N, 2) positions in the surface frame [m].
        """
        xy_array = np.asarray(xy, dtype=np.float64)
        return cls(xy0=xy_array, xy=xy_array, state=np.zeros(len(xy_array), dtype=np.int8))

    def __len__(self) -> int:
        return int(self.state.shape[0])

    def count(self, state: ParticleState | int) -> int:
        """Number of particles in ``state``."""
        return int(np.count_nonzero(self.state == int(state)))

    def with_updates(
        self, *, xy: ArrayLike | None = None, state: ArrayLike | None = None
    ) -> Particles:
        """A copy with new current positions and/or states; ``xy0`` is kept.

        Args:
            xy: (N, 2) new current positions [m], or None to keep them.
            state: (N,) new state codes, or None to keep them.
        """
        return Particles(
            xy0=self.xy0,
            xy=self.xy if xy is None else xy,
            state=self.state if state is None else state,
        )
