"""Stage 3, grounding: the action library of wiping actions (paper Sec. 4)."""

from wipecli.actions.library import ACTIONS, GroundedAction, WipingAction, ground

__all__ = ["ACTIONS", "GroundedAction", "WipingAction", "ground"]
