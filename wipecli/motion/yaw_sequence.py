"""Which of its twin yaw sequences each branch of an action is held in (Sec. 5.1).

A branch's default yaws put TCP +y or −y along the motion (DESIGN §3). Turned by π
(the twin), the footprint is the same, so the outcome does not change; only the arm
does. Chosen branch by branch (the one nearer the current yaw, unless the arm cannot
hold it: :func:`~wipecli.motion.yaw_reference.branch_twin`), a collect's branches,
which come at the goal from all round it, wind the wrist up branch after branch.
When it nears a limit the twin is forced, and the transit turns the wrist half a
circle: TIAGo's arm_7 by 2.2 rad in 2.6 s on the chopping board (collect RRT, seed 0).

:func:`twin_choices` weighs the next branch's choice against the branches after
it with a Viterbi search, two states per branch (own, twin). A state's IK chain
along its branch (:func:`~wipecli.motion.yaw_reference.chain`) is warm-started at
the end of its predecessor's. A step costs, compared in this order:

1. the chain's IK failures;
2. how far its joint-limit margin falls short of
   :data:`~wipecli.motion.yaw_reference.TWIN_MARGIN`;
3. the rest-to-rest time from the predecessor's last configuration to the
   branch's first (:func:`rest_to_rest_s`): the branch change the transit makes.

The chains predict the arm only as far as warm starts carry it. Where the warm
start reaches the next branch's first node in neither or only one of its yaws,
resolution finds the configuration another way (the look-ahead's distinct
solutions, random restarts). Predicted from there without this rule, the
configurations the branches touched down in were 0.7–4.4 rad off (Panda, skim KDE,
seed 3: 48.9 → 66.0 s). So there no choice is made, and the caller keeps the
branch-by-branch rule.

Measured against that rule alone (``python benchmarks/wholebody.py``, chopping
board, seeds 0..4, TIAGo and Panda): of the 12 collect and skim cells, 8 are faster
by 0.1–1.3 s (TIAGo collect KDE 43.0 → 41.7 s, Panda skim KDE 45.9 → 45.3 s), 3 are
unchanged and one is 0.5 s slower (Panda skim GRID 25.8 → 26.3 s); absorbing changes
by at most 0.4 s (Panda RRT 17.1 → 16.7 s). Performance is unchanged in every cell.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.yaw_reference import TWIN_MARGIN, chain
from wipecli.scene.surface import Surface

Carried = TypeVar("Carried")
Cost = tuple[float, ...]


def rest_to_rest_s(v_max: np.ndarray, a_max: np.ndarray, q_a: np.ndarray, q_b: np.ndarray) -> float:
    """The shortest time [s] to move every joint from ``q_a`` to ``q_b``, at rest at both
    ends, under its velocity and acceleration limits: the slowest joint's triangular
    or trapezoidal profile."""
    d = np.asarray(q_b, dtype=float) - np.asarray(q_a, dtype=float)
    return float(joint_rest_to_rest_s(v_max, a_max, d).max(initial=0.0))


def joint_rest_to_rest_s(v_max: np.ndarray, a_max: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Per joint, the shortest time [s] to move it ``distance`` [rad or m] from rest to
    rest under its limits (a triangular or trapezoidal profile)."""
    d = np.abs(np.asarray(distance, dtype=float))
    triangle = d * a_max <= v_max * v_max
    return np.where(triangle, 2.0 * np.sqrt(d / a_max), d / v_max + v_max / a_max)


def viterbi(
    steps: int,
    states: int,
    start: Carried,
    step: Callable[[int, int, Carried], tuple[Cost, Carried]],
) -> list[int]:
    """The sequence of states, one per step, of least total cost.

    ``step(k, s, carried)`` gives the cost of state ``s`` at step ``k`` after a state
    that left ``carried`` (``start`` before the first step), and what ``s`` leaves in
    turn. Costs are tuples of one length, summed element-wise and compared in order.
    Each (step, state) keeps only its best predecessor and what that left. With costs
    that do not depend on ``carried`` the result is the optimum; with costs that do,
    it is the best sequence among those kept. Ties keep the lower state and the lower
    predecessor.
    """
    if steps == 0:
        return []
    best: list[tuple[Cost, Carried]] = []
    back: list[list[int]] = []
    for k in range(steps):
        before = [((), start)] if k == 0 else best
        row: list[tuple[Cost, Carried]] = []
        came: list[int] = []
        for s in range(states):
            options = []
            for p, (total, carried) in enumerate(before):
                cost, left = step(k, s, carried)
                summed = tuple(a + b for a, b in zip(total, cost, strict=True)) if total else cost
                options.append((summed, p, left))
            summed, p, left = min(options, key=lambda option: option[:2])
            row.append((summed, left))
            came.append(p)
        best = row
        back.append(came)
    state = min(range(states), key=lambda s: best[s][0])
    path = [state]
    for k in range(steps - 1, 0, -1):
        state = back[k][state]
        path.append(state)
    return path[::-1]


def twin_choices(
    ctx: MotionContext,
    surface: Surface,
    branches: Sequence[tuple[np.ndarray, list[float]]],
    q: np.ndarray,
) -> list[bool] | None:
    """Per branch, whether to hold its twin yaws (turned by π) rather than its own.

    Args:
        ctx: The motion context.
        surface: The surface wiped.
        branches: (points, yaws) per branch, in the order they are resolved: its
            (L, 2) waypoints [m] and the default yaw of each edge [rad]. A branch
            without edges has no choice (False) and is passed over.
        q: The configuration the first branch is reached from.

    Returns:
        One flag per branch, or None when the warm start from ``q`` does not reach
        the first branch's first node in both its yaws (see the module docstring).
    """
    v_max, a_max = ctx.robot.velocity, ctx.robot.acceleration
    chosen = [k for k, (_, yaws) in enumerate(branches) if yaws]
    if chosen:
        points, yaws = branches[chosen[0]]
        for held in (yaws[:1], [yaws[0] + math.pi]):
            if chain(ctx, surface, points[:1], held, q)[2] is None:
                return None

    def step(k: int, twin: int, last: np.ndarray) -> tuple[Cost, np.ndarray]:
        points, yaws = branches[chosen[k]]
        held = [y + math.pi for y in yaws] if twin else yaws
        failures, margin, first, end = chain(ctx, surface, points, held, last)
        shortfall = max(0.0, TWIN_MARGIN - margin) if math.isfinite(margin) else TWIN_MARGIN
        change = 0.0 if first is None else rest_to_rest_s(v_max, a_max, last, first)
        return (float(failures), shortfall, change), end

    states = viterbi(len(chosen), 2, np.asarray(q, dtype=float), step)
    flags = [False] * len(branches)
    for k, state in zip(chosen, states, strict=True):
        flags[k] = bool(state)
    return flags
