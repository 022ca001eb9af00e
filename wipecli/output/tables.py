"""The plan's CSV and JSON files: ``sdg.json``, ``particles.csv``, ``tool_path.csv``."""

from __future__ import annotations

from typing import Any

import numpy as np

from wipecli.medium import ParticleState
from wipecli.planning.result import PlanResult
from wipecli.spatial import matrix_to_quat_xyzw

_STATE_NAMES = {int(s): s.name.lower() for s in ParticleState}


def _row(values: list[Any]) -> str:
    return ",".join(
        repr(float(v)) if isinstance(v, float | np.floating) else str(v) for v in values
    )


def sdg_json(result: PlanResult) -> dict[str, Any]:
    """The SDG of every wiping action with its coverage nodes, as JSON data."""
    actions = []
    for plan in result.actions:
        actions.append(
            {
                "action": plan.grounded.name,
                "tool": plan.grounded.tool.name,
                "medium": plan.grounded.medium.name,
                "surface": plan.grounded.surface,
                "strategy": plan.nodes.strategy,
                "sphere_diameter_m": 2.0 * plan.sphere_radius_m,
                "rejected_nodes": [
                    {"xy": [float(x), float(y)], "by": by}
                    for (x, y), by in zip(plan.nodes.rejected, plan.nodes.rejected_by, strict=True)
                ],
                "sdg": plan.sdg.to_json(),
            }
        )
    return {"format": "wipecli-sdg/1", "task": result.task.name, "actions": actions}


def particles_csv(result: PlanResult) -> str:
    """One row per particle: ``medium,id,x0,y0,x,y,state`` in the surface frame."""
    lines = ["medium,id,x0,y0,x,y,state"]
    for name, particles in result.final.items():
        for i in range(len(particles)):
            x0, y0 = particles.xy0[i]
            x, y = particles.xy[i]
            state = _STATE_NAMES[int(particles.state[i])]
            lines.append(_row([name, i, float(x0), float(y0), float(x), float(y), state]))
    return "\n".join(lines) + "\n"


def tool_path_csv(result: PlanResult) -> str:
    """One row per tool-path sample: ``x,y,z,qx,qy,qz,qw,contact`` (world frame)."""
    lines = ["x,y,z,qx,qy,qz,qw,contact"]
    path = result.tool_path
    for i in range(len(path)):
        quat = matrix_to_quat_xyzw(path.rotations[i])
        values = [float(v) for v in path.positions[i]] + [float(q) for q in quat]
        lines.append(_row([*values, int(bool(result.contact[i]))]))
    return "\n".join(lines) + "\n"
