"""What a plan produces: per action the graph, the tool path and the predicted outcome."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from wipecli.actions.library import GroundedAction
from wipecli.coverage.nodes import CoverageNodes
from wipecli.medium import Particles
from wipecli.outcome.replay import ActionOutcome
from wipecli.scene.build import Scene
from wipecli.sdg.graph import Sdg
from wipecli.symbolic import SymbolicPlan
from wipecli.task.task import Task
from wipecli.toolpath.path import ToolPath

if TYPE_CHECKING:
    from wipecli.motion.action_motion import ActionMotion
    from wipecli.trajectory import Trajectory
    from wipecli.validation import ValidationReport


@dataclass(frozen=True)
class ActionPlan:
    """One wiping action of the plan, from coverage to outcome.

    Attributes:
        grounded: The action with its tool, medium and surface.
        nodes: The coverage nodes (valid and rejected); None for a replayed trajectory.
        sdg: The Semantic Directed Graph built on the valid nodes; None for a replay.
        sphere_radius_m: r_s of the tool's collision sphere [m].
        start: Index of the action's first sample in the plan's tool path.
        end: Index of its last sample.
        before: The medium when the action starts.
        outcome: The replayed result.
    """

    grounded: GroundedAction
    nodes: CoverageNodes | None
    sdg: Sdg | None
    sphere_radius_m: float
    start: int
    end: int
    before: Particles
    outcome: ActionOutcome


@dataclass(frozen=True)
class PlanResult:
    """Everything ``wipe plan`` reports and writes.

    Attributes:
        task: The task as planned (seed and goal applied).
        symbolic: The symbolic plan.
        strategy: The coverage strategy used.
        cartesian: True for the ideal Cartesian execution (no robot).
        scene: The geometric state.
        actions: The wiping actions in plan order.
        tool_path: The TCP path the outcome was simulated on (world frame).
        contact: Per tool-path sample, whether the geometry puts it in contact.
        initial: The media before the plan, by name.
        final: The media after the plan, by name.
        timings_s: ``computation`` (stages 2–8) and the one-time ``setup`` costs [s].
        alternatives: For ``--strategy auto``: per strategy its performance and tie-break.
        problems: Why the plan counts as failed (exit code 1); empty on success.
        trajectory: The timed whole-body trajectory (None with ``--cartesian``).
        validation: Its stage-9 verdict (None with ``--cartesian``).
        motions: Per action what whole-body resolution reached and abandoned.
        motion_stats: Counters of whole-body resolution (IK calls, yaw switches, ...).
    """

    task: Task
    symbolic: SymbolicPlan
    strategy: str
    cartesian: bool
    scene: Scene
    actions: tuple[ActionPlan, ...]
    tool_path: ToolPath
    contact: np.ndarray
    initial: dict[str, Particles]
    final: dict[str, Particles]
    timings_s: dict[str, float]
    alternatives: tuple[dict, ...] = ()
    problems: tuple[str, ...] = field(default=())
    trajectory: Trajectory | None = None
    validation: ValidationReport | None = None
    motions: tuple[ActionMotion, ...] = ()
    motion_stats: dict[str, int] = field(default_factory=dict)

    @property
    def execution_time_s(self) -> float | None:
        """Duration of the trajectory [s] (None with ``--cartesian``)."""
        return None if self.trajectory is None else float(self.trajectory.duration)

    @property
    def performance(self) -> float:
        """Particle-weighted mean performance over the wiping actions (DESIGN §2.5)."""
        weights = np.array([len(a.before) for a in self.actions], dtype=float)
        values = np.array([a.outcome.performance for a in self.actions], dtype=float)
        if len(values) == 0:
            return 1.0
        if weights.sum() == 0:
            return float(values.mean())
        return float((weights * values).sum() / weights.sum())

    @property
    def cartesian_distance_m(self) -> float:
        return float(sum(a.outcome.cartesian_distance_m for a in self.actions))

    @property
    def ok(self) -> bool:
        return not self.problems
