"""The planning pipeline (DESIGN §1): ``plan(task) -> PlanResult``."""

from wipecli.planning.pipeline import plan
from wipecli.planning.result import ActionPlan, PlanResult

__all__ = ["ActionPlan", "PlanResult", "plan"]
