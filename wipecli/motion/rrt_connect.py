"""A joint-space RRT-Connect (Kuffner & LaValle) for collision-free transits, with shortcutting."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from wipecli.motion.kinematics import sample_configuration
from wipecli.robot.model import RobotModel

Free = Callable[[np.ndarray, np.ndarray], bool]
"""Whether the straight joint-space move a → b (end points included) is collision-free."""


class Search(NamedTuple):
    """What one RRT-Connect search found.

    Attributes:
        path: The path from start to goal, both included, shortcut; None if none.
        grown: Nodes the start's tree grew (0: no step out of the start was free).
    """

    path: list[np.ndarray] | None
    grown: int


def rrt_connect(
    robot: RobotModel,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    movable: np.ndarray,
    free: Free,
    rng: np.random.Generator,
    *,
    step: float = 0.3,
    iterations: int = 2000,
) -> Search:
    """A collision-free path q_start → q_goal, or None, and how far the start's tree grew.

    Args:
        robot: The robot (for limits and sampling).
        q_start: Start configuration (collision-free).
        q_goal: Goal configuration (collision-free).
        movable: Joints that may move; the others keep q_start's values.
        free: The straight-move check.
        rng: Generator for the samples.
        step: Largest extension per step, max-norm [rad].
        iterations: Samples tried at most.

    Returns:
        The path from start to goal, both included, shortcut greedily (None if the
        iterations run out), and the nodes the start's tree grew.
    """
    start_tree = [np.array(q_start)]
    trees = (start_tree, [np.array(q_goal)])
    parents: tuple[list[int], list[int]] = ([-1], [-1])
    for _ in range(iterations):
        sample = sample_configuration(robot, rng, movable, q_start)
        grown = _extend(trees[0], parents[0], sample, free, step)
        if grown is not None and _connect(trees[1], parents[1], trees[0][grown], free, step):
            path = _join(trees, parents, grown)
            if not np.array_equal(path[0], q_start):
                path.reverse()  # the trees swap roles every iteration
            return Search(shortcut(path, free), len(start_tree) - 1)
        trees = (trees[1], trees[0])
        parents = (parents[1], parents[0])
    return Search(None, len(start_tree) - 1)


def _nearest(tree: list[np.ndarray], q: np.ndarray) -> int:
    """The tree's node nearest ``q`` in the max-norm (the first of equally near ones)."""
    return int(np.argmin(np.max(np.abs(np.asarray(tree) - q), axis=1)))


def _steer(q_from: np.ndarray, q_to: np.ndarray, step: float) -> np.ndarray:
    delta = q_to - q_from
    length = float(np.max(np.abs(delta)))
    return q_to.copy() if length <= step else q_from + delta * (step / length)


def _extend(
    tree: list[np.ndarray], parents: list[int], q: np.ndarray, free: Free, step: float
) -> int | None:
    near = _nearest(tree, q)
    q_new = _steer(tree[near], q, step)
    if not free(tree[near], q_new):
        return None
    tree.append(q_new)
    parents.append(near)
    return len(tree) - 1


def _connect(
    tree: list[np.ndarray], parents: list[int], q: np.ndarray, free: Free, step: float
) -> bool:
    while True:
        index = _extend(tree, parents, q, free, step)
        if index is None:
            return False
        if float(np.max(np.abs(tree[index] - q))) < 1e-9:
            return True


def _branch(tree: list[np.ndarray], parents: list[int], index: int) -> list[np.ndarray]:
    path = []
    while index >= 0:
        path.append(tree[index])
        index = parents[index]
    return path


def _join(
    trees: tuple[list[np.ndarray], list[np.ndarray]],
    parents: tuple[list[int], list[int]],
    grown: int,
) -> list[np.ndarray]:
    """The path from the root of the first tree through ``grown`` to the second tree's root."""
    first = _branch(trees[0], parents[0], grown)
    second = _branch(trees[1], parents[1], len(trees[1]) - 1)
    return first[::-1] + second[1:]


def shortcut(path: list[np.ndarray], free: Free) -> list[np.ndarray]:
    """Greedy shortcutting: from each point jump to the farthest point reachable straight."""
    result = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not free(path[i], path[j]):
            j -= 1
        result.append(path[j])
        i = j
    return result
