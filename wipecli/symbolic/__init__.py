"""Stage 2, symbolic reasoning (Sec. 3): a task's goal → a symbolic plan.

``plan_symbolic(task)`` turns ``(collected breadcrumbs chopping_board)`` into
``grasp(sponge), collect(sponge, breadcrumbs, chopping_board)`` with the
PDDL domain ``tasks/domain.pddl`` and unified-planning's pyperplan engine.
unified-planning is imported only when a plan is made.
"""

from wipecli.symbolic.plan import WIPING_ACTIONS, PlanStep, SymbolicPlan
from wipecli.symbolic.problem import initial_facts, problem_pddl
from wipecli.symbolic.solve import plan_symbolic, solve_goal

__all__ = [
    "WIPING_ACTIONS",
    "PlanStep",
    "SymbolicPlan",
    "initial_facts",
    "plan_symbolic",
    "problem_pddl",
    "solve_goal",
]
