"""``wipecli.plan``: the pipeline from a task to a predicted outcome (DESIGN §1).

Stages 2–5 (symbolic plan, grounding, coverage, SDG) and the ideal tool path
are timed as the computation time; the robot model, loaded once to know where
the tool starts, is a one-time setup cost reported apart (DESIGN §3).
"""

from __future__ import annotations

import functools
import logging
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from wipecli.actions import ground
from wipecli.coverage import COVERAGE, CollisionSphere, CoverageInput
from wipecli.errors import InputError
from wipecli.medium import SURFACE_EDGES, Particles, footprint_yaw
from wipecli.outcome.replay import contact_flags, replay_action, tool_samples
from wipecli.planning.particles import initial_particles
from wipecli.planning.result import ActionPlan, PlanResult
from wipecli.scene import build_scene
from wipecli.sdg import SDG_BUILDERS
from wipecli.symbolic import plan_symbolic
from wipecli.task.schema import STRATEGIES
from wipecli.task.task import Task
from wipecli.toolpath.ideal import ideal_tool_path
from wipecli.toolpath.path import concatenate

log = logging.getLogger(__name__)
Progress = Callable[[str], None]


def plan(task: Task, *, cartesian: bool = True, progress: Progress | None = None) -> PlanResult:
    """Plan ``task`` and predict its outcome.

    Args:
        task: The loaded task (``load_task``), with any ``--seed``/``--goal`` applied.
        cartesian: Execute the SDG with the ideal tool pose (``--cartesian``).
            Whole-body resolution is not part of this version.
        progress: Called with a short description as each stage starts.

    Raises:
        InputError: bad input found while planning (an unsatisfiable goal, a bad
            particle file); ``exit_code`` 2.
    """
    if not cartesian:
        raise InputError(
            "whole-body planning (a joint trajectory for the robot) is not available in "
            f"wipecli {__import__('wipecli').__version__}; plan with --cartesian"
        )
    strategy = task.spec.planner.strategy
    if strategy != "auto":
        return _plan_cartesian(task, strategy, progress)
    results = [_plan_cartesian(task, name, progress) for name in STRATEGIES]
    best = max(results, key=lambda r: (r.performance, -r.cartesian_distance_m))
    alternatives = tuple(
        {
            "strategy": r.strategy,
            "performance": r.performance,
            "cartesian_distance_m": r.cartesian_distance_m,
            "computation_time_s": r.timings_s["computation"],
        }
        for r in results
    )
    timings = dict(best.timings_s)
    timings["computation"] = sum(r.timings_s["computation"] for r in results)
    return _replace(best, alternatives=alternatives, timings_s=timings)


def _replace(result: PlanResult, **changes: object) -> PlanResult:
    from dataclasses import replace

    return replace(result, **changes)


def _tool_start(task: Task) -> tuple[np.ndarray, float]:
    """The TCP's world pose at the robot's home posture: (4×4, load time [s])."""
    mount = task.spec.tools[0].mount
    key = (
        task.robot.file,
        None if mount is None else (mount.xyz, mount.rpy),
        tuple(task.spec.robot.base),
    )
    started = time.perf_counter()
    pose = _home_tcp(*key)
    return pose, time.perf_counter() - started


@functools.lru_cache(maxsize=8)
def _home_tcp(robot_file: Path, mount: tuple | None, base: tuple[float, ...]) -> np.ndarray:
    from wipecli.robot import load_robot_file, load_robot_model
    from wipecli.spatial import pose_matrix

    model = load_robot_model(
        load_robot_file(str(robot_file)),
        tool_mount=None if mount is None else pose_matrix(*mount),
        base_pose=base,
    )
    pose = model.tcp_pose(model.home())
    pose.setflags(write=False)
    return pose


def _warm_up(task: Task) -> float:
    """Import the symbolic planner and parse the domain once, before any clock starts [s].

    unified-planning's import (about a second) and the domain cache are one-time
    costs that DESIGN §3 excludes from the computation time.
    """
    started = time.perf_counter()
    plan_symbolic(task)
    return time.perf_counter() - started


def _plan_cartesian(task: Task, strategy: str, progress: Progress | None) -> PlanResult:
    say = progress or (lambda _message: None)
    tcp_home, model_load_s = _tool_start(task)
    planner_load_s = _warm_up(task)
    clock = time.perf_counter()
    say("symbolic plan")
    symbolic = plan_symbolic(task)
    scene = build_scene(task)
    media: dict[str, Particles] = {
        m.name: initial_particles(task, m.name, scene.surfaces[m.surface]) for m in task.spec.media
    }
    initial = dict(media)
    exit_edges = {name: np.full(len(p), -1, dtype=np.int8) for name, p in media.items()}
    rng = np.random.default_rng(task.seed)
    tcp_world = tcp_home[:3, 3]
    tcp_x_world = tcp_home[:3, 0]
    pieces = []
    staged = []
    for step in symbolic.wiping_actions:
        grounded = ground(task, step.name, step.args)
        surface = scene.surfaces[grounded.surface]
        say(f"{step.name} {grounded.medium.name} on {surface.name}: {strategy} coverage")
        sphere = CollisionSphere(
            surface, scene.obstacles_of(surface.name), grounded.tool.area_of_effect
        )
        particles = media[grounded.medium.name]
        on_xy = particles.xy[particles.state == 0]
        nodes = COVERAGE[strategy](CoverageInput(surface, sphere, on_xy, task.spec.planner, rng))
        local = surface.to_surface(tcp_world)[0]
        x_axis = np.linalg.inv(surface.transform)[:3, :3] @ tcp_x_world
        sdg = SDG_BUILDERS[grounded.action.graph](
            nodes.valid,
            surface,
            sphere,
            local[:2],
            tree=task.spec.planner.tree,
            footprint=tuple(grounded.tool.area_of_effect),
        )
        path = ideal_tool_path(
            sdg,
            surface,
            grounded.tool.area_of_effect,
            action=step.name,
            medium=grounded.medium.name,
            initial_yaw=float(footprint_yaw(x_axis[None, :])[0]),
        )
        if len(path):
            tcp_world = path.positions[-1]
            tcp_x_world = path.rotations[-1][:, 0]
        pieces.append(path)
        staged.append((grounded, surface, sphere, nodes, sdg))
    tool_path = concatenate(pieces)
    computation_s = time.perf_counter() - clock

    say("outcome")
    actions = []
    offset = 0
    problems: list[str] = []
    for (grounded, surface, sphere, nodes, sdg), piece in zip(staged, pieces, strict=True):
        name = grounded.medium.name
        samples = tool_samples(tool_path, surface, offset, offset + len(piece) - 1)
        before = media[name]
        outcome = replay_action(grounded, surface, before, samples, sphere.radius, exit_edges[name])
        media[name] = outcome.particles
        exit_edges[name] = np.array(outcome.exit_edges)
        if outcome.contact_samples == 0:
            problems.append(
                f"{grounded.name} {name} on {surface.name}: the tool never touches the surface "
                f"({len(nodes.valid)} valid of {nodes.generated} coverage nodes)"
            )
        actions.append(
            ActionPlan(
                grounded,
                nodes,
                sdg,
                sphere.radius,
                offset,
                offset + len(piece) - 1,
                before,
                outcome,
            )
        )
        offset += len(piece)
    result = PlanResult(
        task=task,
        symbolic=symbolic,
        strategy=strategy,
        cartesian=True,
        scene=scene,
        actions=tuple(actions),
        tool_path=tool_path,
        contact=contact_flags(tool_path, list(scene.surfaces.values())),
        initial=initial,
        final=dict(media),
        timings_s={
            "computation": computation_s,
            "model_load": model_load_s,
            "planner_load": planner_load_s,
        },
    )
    minimum = task.spec.min_performance
    if minimum is not None and result.performance < minimum:
        problems.append(
            f"performance {result.performance:.3f} is below min_performance {minimum:.3f}"
        )
    log.debug("planned %s with %s in %.3f s", task.name, strategy, computation_s)
    return _replace(result, problems=tuple(problems))


__all__ = ["SURFACE_EDGES", "plan"]
