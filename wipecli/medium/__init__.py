"""The particle medium, its initial distributions, the contact model and the metrics.

Pure numpy, no robot: Sec. 3 and Eq. 1, 4-6 of the paper; DESIGN §2.2 and §3.
"""

from wipecli.medium.contact import (
    CONTACT_ANGLE_RAD,
    CONTACT_DISTANCE_M,
    ContactRecord,
    ToolSamples,
    apply_tool_path,
    footprint_yaw,
    in_contact,
    in_contact_with_any,
)
from wipecli.medium.metrics import (
    SkimPerformance,
    absorb_performance,
    cartesian_distance,
    collect_performance,
    collected,
    skim_performance,
)
from wipecli.medium.particles import NO_EDGE, SURFACE_EDGES, Particles, ParticleState

__all__ = [
    "CONTACT_ANGLE_RAD",
    "CONTACT_DISTANCE_M",
    "NO_EDGE",
    "SURFACE_EDGES",
    "ContactRecord",
    "ParticleState",
    "Particles",
    "SkimPerformance",
    "ToolSamples",
    "absorb_performance",
    "apply_tool_path",
    "cartesian_distance",
    "collect_performance",
    "collected",
    "footprint_yaw",
    "in_contact",
    "in_contact_with_any",
    "skim_performance",
]
