"""Stages 2–5 of a plan: symbolic plan, grounding, coverage and SDG per wiping action."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wipecli.actions import GroundedAction, ground
from wipecli.coverage import COVERAGE, CollisionSphere, CoverageInput
from wipecli.coverage.nodes import CoverageNodes
from wipecli.medium import Particles, ParticleState, footprint_yaw
from wipecli.outcome.replay import replay_action, tool_samples
from wipecli.planning.particles import initial_particles
from wipecli.planning.sweep_order import best_sweep_order
from wipecli.scene import Scene, Surface
from wipecli.sdg import SDG_BUILDERS
from wipecli.sdg.graph import Sdg
from wipecli.sdg.lead_in import with_lead_ins
from wipecli.symbolic import SymbolicPlan, plan_symbolic
from wipecli.task.task import Task
from wipecli.toolpath.ideal import ideal_tool_path
from wipecli.toolpath.path import ToolPath

Progress = Callable[[str], None]


@dataclass(frozen=True)
class ReasonedAction:
    """One wiping action after stages 3–5, with its ideal (Cartesian) execution.

    Attributes:
        grounded: The action with its tool, medium and surface.
        surface: The surface it wipes.
        sphere: The tool's collision sphere on that surface.
        nodes: The coverage nodes.
        sdg: The Semantic Directed Graph.
        ideal: The SDG executed with the ideal tool pose (DESIGN §3).
    """

    grounded: GroundedAction
    surface: Surface
    sphere: CollisionSphere
    nodes: CoverageNodes
    sdg: Sdg
    ideal: ToolPath


@dataclass(frozen=True)
class Reasoned:
    """A task reasoned about: the symbolic plan and, per wiping action, its SDG."""

    symbolic: SymbolicPlan
    scene: Scene
    initial: dict[str, Particles]
    actions: tuple[ReasonedAction, ...]


def reason(
    task: Task, strategy: str, scene: Scene, tcp_home: np.ndarray, say: Progress
) -> Reasoned:
    """Plan symbolically, then cover and build the SDG of each wiping action.

    Args:
        task: The task.
        strategy: The coverage strategy (``grid``, ``rrt``, ``kde``).
        scene: The task's scene.
        tcp_home: The TCP's world pose (4×4) where the tool starts.
        say: Progress callback.
    """
    say("symbolic plan")
    symbolic = plan_symbolic(task)
    media = {
        m.name: initial_particles(task, m.name, scene.surfaces[m.surface]) for m in task.spec.media
    }
    initial = dict(media)
    rng = np.random.default_rng(task.seed)
    tcp_world = tcp_home[:3, 3]
    tcp_x_world = tcp_home[:3, 0]
    actions = []
    steps = symbolic.wiping_actions
    for k, step in enumerate(steps):
        grounded = ground(task, step.name, step.args)
        surface = scene.surfaces[grounded.surface]
        say(f"{step.name} {grounded.medium.name} on {surface.name}: {strategy} coverage and SDG")
        sphere = CollisionSphere(
            surface, scene.obstacles_of(surface.name), grounded.tool.area_of_effect
        )
        particles = media[grounded.medium.name]
        on_xy = particles.xy[particles.state == ParticleState.ON]
        nodes = COVERAGE[strategy](CoverageInput(surface, sphere, on_xy, task.spec.planner, rng))
        local = surface.to_surface(tcp_world)[0]
        x_axis = np.linalg.inv(surface.transform)[:3, :3] @ tcp_x_world
        footprint = tuple(float(v) for v in grounded.tool.area_of_effect)
        sdg = SDG_BUILDERS[grounded.action.graph](
            nodes.valid, surface, sphere, local[:2], tree=task.spec.planner.tree,
            footprint=footprint,
        )  # fmt: skip
        sdg = with_lead_ins(sdg, surface, sphere, footprint, on_xy)
        initial_yaw = float(footprint_yaw(x_axis[None, :])[0])
        sdg = best_sweep_order(
            sdg, grounded, surface, particles, sphere.radius, initial_yaw, local[:2]
        )
        ideal = ideal_tool_path(
            sdg, surface, footprint, action=step.name, medium=grounded.medium.name,
            initial_yaw=initial_yaw, keep_short=grounded.action.effect == "absorb",
        )  # fmt: skip
        if len(ideal):
            tcp_world = ideal.positions[-1]
            tcp_x_world = ideal.rotations[-1][:, 0]
        actions.append(ReasonedAction(grounded, surface, sphere, nodes, sdg, ideal))
        if any(later.args[1] == step.args[1] for later in steps[k + 1 :]):
            # a later action on this medium (a domain of the user's own may plan one)
            # covers what this one is expected to leave, not the medium as it started
            samples = tool_samples(ideal, surface)
            media[grounded.medium.name] = replay_action(
                grounded, surface, particles, samples, sphere.radius
            ).particles
    return Reasoned(symbolic, scene, initial, tuple(actions))
