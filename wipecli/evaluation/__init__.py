"""Evaluation against the paper's Table 1."""

from wipecli.evaluation.paper import ACTIONS, GOAL_PREDICATE, SCENARIOS, TABLE_1, PaperCell

__all__ = ["ACTIONS", "GOAL_PREDICATE", "SCENARIOS", "TABLE_1", "PaperCell"]
