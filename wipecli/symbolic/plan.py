"""The output of stage 2: a symbolic plan (Sec. 3), e.g. ``grasp(sponge)``, ``absorb(...)``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

GoalSource = Literal["--goal", "trajectory", "problem", "goal"]

#: The domain's wiping actions; each one is grounded to an SDG in stage 3 (Sec. 4).
WIPING_ACTIONS: tuple[str, ...] = ("absorb", "collect", "skim")
#: The domain's tool changes: the robot holds the tool a wiping step names, so they move nothing.
TOOL_ACTIONS: tuple[str, ...] = ("grasp", "release")


@dataclass(frozen=True)
class PlanStep:
    """One action of a symbolic plan.

    Attributes:
        name: The action, lower-case as in the domain (``grasp``, ``absorb``, ...).
        args: Its objects, spelled as in the task file (``("sponge", "water", "table")``).
    """

    name: str
    args: tuple[str, ...]

    @property
    def is_wiping(self) -> bool:
        """True for ``absorb``, ``collect`` and ``skim``."""
        return self.name in WIPING_ACTIONS

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"


@dataclass(frozen=True)
class SymbolicPlan:
    """A plan that achieves the task's goal, shortest first, ties broken deterministically.

    Attributes:
        goal: The goal that was planned for, in PDDL with the task's spelling,
            e.g. ``(and (absorbed water table) (collected crumbs board))``.
        goal_source: Where the goal came from: ``--goal`` (or, for a replay, the
            ``trajectory`` file's goal), the task's ``problem:`` file, or its
            ``goal`` key (that order of precedence).
        actions: The steps, in execution order.
        problem_pddl: The PDDL problem that was solved (generated from the task,
            or the ``problem:`` file's text).
    """

    goal: str
    goal_source: GoalSource
    actions: tuple[PlanStep, ...]
    problem_pddl: str

    @property
    def wiping_actions(self) -> tuple[PlanStep, ...]:
        """The steps that wipe (absorb, collect, skim), in order; the rest are tool changes."""
        return tuple(step for step in self.actions if step.is_wiping)

    def __str__(self) -> str:
        return ", ".join(str(step) for step in self.actions)
