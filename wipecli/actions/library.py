"""The action library (stage 3): each wiping action of a symbolic plan → graph builder + effect.

Paper Sec. 4: absorbing deletes the particles it touches and is planned as a
tour (Eq. 4); collecting and skimming push the particles along the motion and
are planned as trees towards one goal node (Eq. 5) or towards virtual goal
nodes on the allowed edges (Eq. 6).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from wipecli.errors import TaskFileError
from wipecli.task.schema import MediumSpec, ToolSpec
from wipecli.task.task import Task

Effect = Literal["absorb", "push"]


@dataclass(frozen=True)
class WipingAction:
    """One entry of the action library.

    Attributes:
        name: The PDDL action (``absorb``, ``collect``, ``skim``).
        graph: The key of its SDG builder in ``wipecli.sdg.SDG_BUILDERS``.
        effect: The particle effect of the contact model (DESIGN §3).
    """

    name: str
    graph: str
    effect: Effect


ACTIONS: dict[str, WipingAction] = {
    "absorb": WipingAction("absorb", graph="absorb", effect="absorb"),
    "collect": WipingAction("collect", graph="collect", effect="push"),
    "skim": WipingAction("skim", graph="skim", effect="push"),
}


@dataclass(frozen=True)
class GroundedAction:
    """A wiping step of the symbolic plan bound to the task's tool, medium and surface."""

    action: WipingAction
    tool: ToolSpec
    medium: MediumSpec
    surface: str

    @property
    def name(self) -> str:
        return self.action.name


def ground(task: Task, name: str, args: tuple[str, ...]) -> GroundedAction:
    """Bind a symbolic wiping step ``name(tool, medium, surface)`` to the task.

    Raises:
        KeyError: ``name`` is not a wiping action of the library.
        TaskFileError: the surface lacks what the action needs (collect: a
            ``collect_goal``; skim: ``skim_edges``).
    """
    tool, medium, surface = args
    index = next(i for i, s in enumerate(task.spec.surfaces) if s.name == surface)
    spec = task.spec.surfaces[index]
    needs = {
        "collect": ("collect_goal", spec.collect_goal),
        "skim": ("skim_edges", spec.skim_edges),
    }
    if name in needs and not needs[name][1]:
        key = needs[name][0]
        raise TaskFileError(
            f"{name} on surface '{surface}' needs '{key}', which the surface does not give",
            file=task.file,
            key_path=("surfaces", index, key),
        )
    return GroundedAction(ACTIONS[name], task.tool(tool), task.medium(medium), surface)
