"""Stage 10, outcome: replay a tool path over the medium and measure the result.

The same replay serves the ideal Cartesian path (``--cartesian``) and the
forward kinematics of a whole-body trajectory, so the reported performance is
always that of the poses actually executed (DESIGN §3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wipecli.actions.library import GroundedAction
from wipecli.medium import (
    Particles,
    ParticleState,
    ToolSamples,
    absorb_performance,
    apply_tool_path,
    cartesian_distance,
    collect_performance,
    in_contact_with_any,
    skim_performance,
)
from wipecli.scene.surface import Surface
from wipecli.toolpath.path import ToolPath


@dataclass(frozen=True)
class ActionOutcome:
    """The predicted result of one wiping action (paper Sec. 6, Eq. 4–6).

    Attributes:
        performance: The action's metric in [0, 1] (absorb: absorbed / N;
            collect: ON within r_s of the goal / N; skim: OFF / N over any edge).
        cartesian_distance_m: Length of the TCP path in contact [m].
        contact_samples: How many tool-path samples were in contact.
        particles: The medium after the action.
        exit_edges: Per particle, the index into ``SURFACE_EDGES`` it left by (or -1).
        performance_allowed_edges: Skim only: OFF through an allowed edge / N.
        off_by_edge: Skim only: OFF particles per edge.
    """

    performance: float
    cartesian_distance_m: float
    contact_samples: int
    particles: Particles
    exit_edges: np.ndarray
    performance_allowed_edges: float | None = None
    off_by_edge: dict[str, int] = field(default_factory=dict)


def tool_samples(
    path: ToolPath, surface: Surface, start: int = 0, end: int | None = None
) -> ToolSamples:
    """The samples [start, end] of a world-frame tool path as the contact model sees them.

    Contact here is DESIGN §3's to the letter, on the surface's unbounded plane: the
    replay interpolates between consecutive samples on it, and a move from beyond the
    surface's reach onto it sweeps the surface on the way. Only the flags of the tool
    path (:func:`contact_flags`) end at the reach.
    """
    stop = len(path) if end is None else end + 1
    to_surface = np.linalg.inv(surface.transform)
    positions = path.positions[start:stop] @ to_surface[:3, :3].T + to_surface[:3, 3]
    rotations = np.einsum("ij,sjk->sik", to_surface[:3, :3], path.rotations[start:stop])
    return ToolSamples.from_tcp_poses(positions, rotations)


def contact_flags(path: ToolPath, surfaces: list[Surface]) -> np.ndarray:
    """Per sample, whether the geometry puts the TCP in contact with any of ``surfaces``."""
    return in_contact_with_any(path.positions, path.rotations[:, :, 2], surfaces)


def replay_action(
    grounded: GroundedAction,
    surface: Surface,
    particles: Particles,
    samples: ToolSamples,
    r_s: float,
    prior_exit_edges: np.ndarray | None = None,
) -> ActionOutcome:
    """Apply one action's tool samples to its medium and compute its metrics.

    Args:
        grounded: The action, its tool and medium.
        surface: The surface the medium lies on.
        particles: The medium before the action.
        samples: The action's part of the tool path, in the surface frame.
        r_s: The collision sphere radius [m], the collect goal radius of Eq. 5.
        prior_exit_edges: Exit edges of particles already OFF before the action.
    """
    footprint = tuple(float(v) for v in grounded.tool.area_of_effect)
    after, record = apply_tool_path(
        particles,
        samples,
        footprint,
        grounded.action.effect,
        surface.size,
        prior_exit_edges=prior_exit_edges,
    )
    distance = cartesian_distance(samples)
    contact = int(np.count_nonzero(samples.contact))
    if grounded.name == "absorb":
        return ActionOutcome(absorb_performance(after), distance, contact, after, record.exit_edges)
    if grounded.name == "collect":
        if surface.collect_goal is None:
            raise ValueError(f"surface '{surface.name}' has no collect_goal")
        value = collect_performance(after, surface.collect_goal, r_s)
        return ActionOutcome(value, distance, contact, after, record.exit_edges)
    skim = skim_performance(after, record.exit_edges, surface.skim_edges)
    return ActionOutcome(
        skim.performance,
        distance,
        contact,
        after,
        record.exit_edges,
        performance_allowed_edges=skim.performance_allowed_edges,
        off_by_edge=dict(skim.off_by_edge),
    )


def state_counts(particles: Particles) -> dict[str, int]:
    """How many particles are on, absorbed and off."""
    return {state.name.lower(): particles.count(state) for state in ParticleState}
