"""What whole-body resolution needs at hand: robot, collision model, IK settings, statistics."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

from wipecli.collision.model import CollisionModel
from wipecli.motion.ik import IkResult, ik_solutions, solve_ik, solve_ik_local
from wipecli.motion.joint_path import straight_fill
from wipecli.motion.kinematics import max_joint_distance
from wipecli.motion.reach import Reach, measure_reach
from wipecli.robot.model import RobotModel

MAX_JOINT_STEP_RAD = 0.1
"""Largest joint step between consecutive path points (Algorithm 1's validity check)."""
CHECK_STEP_RAD = 0.01
"""Joint resolution at which straight joint-space moves are collision-checked (= validation's)."""
IK_ALTERNATIVES = 6
"""Distinct IK solutions tried when the warm-started one collides."""
DISTINCT_RAD = 0.1
"""IK solutions closer than this (largest joint difference) count as the same one."""
CHECK_STEP_M = 0.01
"""TCP resolution at which straight joint-space moves are collision-checked (= validation's)."""


IK_MEMO_LIMIT = 100_000
"""Warm-started IK results a context keeps (see :meth:`MotionContext.ik`); the memo
starts again when it is full."""


@dataclass
class MotionStats:
    """Counters of one whole-body resolution, for the report.

    Attributes:
        ik_calls: IK solutions asked for: 1 per warm-started solve (a repeat the memo
            answers included), 1 + the restarts allowed per cold solve, and the number
            of solutions wanted per search for several (ik_free's and free_solutions', the
            look-ahead's, a ladder's rungs), even when the search stops at the first.
            It counts what was asked for, not the descents run.
        collision_checks: Configurations checked for collisions.
        local_edges: Edges path following (Algorithm 1) solved at one of its yaws.
        yaw_switches: Of those, the edges solved at a yaw other than the first tried.
        global_edges: Edges handed to the global (ladder-graph) method.
        split_edges: Edges left unswept where a branch was cut.
        rrt_transits: Joint-space RRT-Connect searches run for transits whose straight
            move collides, the transits of moves only measured or not used included.
    """

    ik_calls: int = 0
    collision_checks: int = 0
    local_edges: int = 0
    yaw_switches: int = 0
    global_edges: int = 0
    split_edges: int = 0
    rrt_transits: int = 0


@dataclass
class MotionContext:
    """The robot, its collision model and the IK mask for one plan.

    Attributes:
        robot: The planning model (its ``data`` is scratch).
        collision: Collision checks of robot, tool and scene.
        movable: Joints IK may move during wiping (the base stands still).
        rng: Generator for IK restarts and sampling planners.
        stats: Counters for the report.
        failed_from: Per start (the collision model's id and the configuration's
            bytes), how many RRT-Connect transits from it failed without a free step
            out of it (see :func:`~wipecli.motion.transit.transit`).
        collisions: Per tool name, the collision model with that tool held (for
            checks on behalf of an action whose tool is not the one held now).
        ik_memo: Warm-started IK results by target, start and mask (see :meth:`ik`).
        reach: The bounds of the arm's reach with ``movable``
            (:func:`~wipecli.motion.reach.measure_reach`, a one-time cost per robot that
            the set-up pays); measured on first use when None or for another mask.
    """

    robot: RobotModel
    collision: CollisionModel
    movable: np.ndarray
    rng: np.random.Generator
    stats: MotionStats = field(default_factory=MotionStats)
    failed_from: dict[tuple[int, bytes], int] = field(default_factory=dict, repr=False)
    collisions: Mapping[str, CollisionModel] = field(default_factory=dict, repr=False)
    ik_memo: dict[bytes, IkResult] = field(default_factory=dict, repr=False)
    reach: Reach | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.reach is not None and not np.array_equal(self.reach.movable, self.movable):
            self.reach = None

    def out_of_reach(
        self, q: np.ndarray, position: np.ndarray, normal: np.ndarray | None = None
    ) -> bool:
        """Whether the TCP cannot reach ``position`` (world) from ``q``'s fixed joints; with
        ``normal`` (the surface's), in contact at any yaw.

        A cheap proof before any IK (:meth:`~wipecli.motion.reach.Reach.excludes`:
        the TCP's distance from the first movable joint, and in contact the wrist's),
        so that such nodes are abandoned without an IK search.
        """
        if self.reach is None:
            self.reach = measure_reach(self.robot, self.movable)
        return self.reach.excludes(self.robot, q, position, normal)

    def ik(self, target: np.ndarray, q_init: np.ndarray) -> IkResult:
        """IK of a TCP pose warm-started at ``q_init`` (Eq. 7).

        The descent is deterministic, so a result is kept by the exact bytes of target,
        start and ``movable`` and given again when they recur: a quarter of a collect or skim
        plan's warm starts do (a look-ahead solves the node that path following
        solves next, and a branch change plans again the retract the branch ended
        with). Counted in ``stats.ik_calls`` either way.
        """
        self.stats.ik_calls += 1
        return self._warm(target, q_init)

    def ik_cold(
        self,
        target: np.ndarray,
        q_init: np.ndarray,
        restarts: int = 8,
        rng: np.random.Generator | None = None,
    ) -> IkResult:
        """IK of a TCP pose with random restarts (from ``rng``, default the context's),
        for a node without a warm start."""
        self.stats.ik_calls += 1 + restarts
        return solve_ik(
            self.robot, target, q_init, self.movable, restarts=restarts,
            rng=self.rng if rng is None else rng, warm=self._warm(target, q_init),
        )  # fmt: skip

    def _warm(self, target: np.ndarray, q_init: np.ndarray) -> IkResult:
        """:func:`~wipecli.motion.ik.solve_ik_local` from ``q_init``, through the memo."""
        key = b"".join(
            np.asarray(a, dtype=float).tobytes() for a in (target, q_init, self.movable)
        )  # the mask too: a context copied with another one shares the memo
        result = self.ik_memo.get(key)
        if result is None:
            result = solve_ik_local(self.robot, target, q_init, self.movable)
            if len(self.ik_memo) >= IK_MEMO_LIMIT:
                self.ik_memo.clear()
            self.ik_memo[key] = result
        return result

    def ik_free(
        self,
        target: np.ndarray,
        q_init: np.ndarray,
        allowed: frozenset[str] = frozenset(),
        exclude: np.ndarray | None = None,
        accept: Callable[[np.ndarray], bool] | None = None,
        rejected: list[np.ndarray] | None = None,
    ) -> np.ndarray | None:
        """A collision-free IK solution of ``target``: the warm start's, else another one.

        Tries the solution warm-started at ``q_init``, then distinct solutions from
        random seeds (:func:`~wipecli.motion.ik.ik_solutions`, searched only until one
        is usable); None if all collide.
        With ``exclude`` (a solution the caller has tried already) the warm start is
        skipped, and so is every solution within :data:`DISTINCT_RAD` of ``exclude``.
        ``accept`` is a further test a solution must pass. The solutions found but
        refused are appended to ``rejected``, if given (why a node was given up).
        """
        if exclude is None:
            result = self.ik(target, q_init)
            if result.success and self._usable(result.q, allowed, accept, rejected):
                return np.array(result.q)
        return next(self._alternatives(target, q_init, allowed, exclude, accept, rejected), None)

    def free_solutions(
        self,
        target: np.ndarray,
        q_init: np.ndarray,
        allowed: frozenset[str] = frozenset(),
        exclude: np.ndarray | None = None,
        rejected: list[np.ndarray] | None = None,
    ) -> list[np.ndarray]:
        """The collision-free ones of :data:`IK_ALTERNATIVES` distinct IK solutions of
        ``target`` (warm-started at ``q_init`` first, then from random seeds), in the
        order found; none within :data:`DISTINCT_RAD` of ``exclude``. Unlike
        :meth:`ik_free`, the search does not stop at the first usable one: the caller
        chooses among them. The colliding ones are appended to ``rejected``, if given."""
        return list(self._alternatives(target, q_init, allowed, exclude, None, rejected))

    def _alternatives(
        self,
        target: np.ndarray,
        q_init: np.ndarray,
        allowed: frozenset[str],
        exclude: np.ndarray | None,
        accept: Callable[[np.ndarray], bool] | None,
        rejected: list[np.ndarray] | None,
    ) -> Iterator[np.ndarray]:
        """The usable ones (:meth:`_usable`) of :data:`IK_ALTERNATIVES` distinct IK
        solutions of ``target`` from ``q_init`` and random seeds, as they are found (a
        caller that stops early leaves the rest unsearched)."""
        self.stats.ik_calls += IK_ALTERNATIVES
        for other in ik_solutions(
            self.robot, target, [q_init], self.movable, rng=self.rng, count=IK_ALTERNATIVES,
            min_distance_rad=DISTINCT_RAD, known=() if exclude is None else (exclude,),
        ):  # fmt: skip
            if self._usable(other.q, allowed, accept, rejected):
                yield np.array(other.q)

    def _usable(
        self,
        q: np.ndarray,
        allowed: frozenset[str],
        accept: Callable[[np.ndarray], bool] | None,
        rejected: list[np.ndarray] | None,
    ) -> bool:
        """Whether ``q`` is collision-free and passes ``accept``; if not, it goes to
        ``rejected`` (if given)."""
        ok = self.free(q, allowed) and (accept is None or accept(q))
        if not ok and rejected is not None:
            rejected.append(np.array(q))
        return ok

    def free(self, q: np.ndarray, allowed: frozenset[str] = frozenset()) -> bool:
        """Whether ``q`` is collision-free; the tool may touch the objects in ``allowed``."""
        self.stats.collision_checks += 1
        # the full check, as validation runs it: coal's stop-at-first query can miss a
        # sub-millimetre overlap that the full one reports
        return not self.collision.check(q, allowed=allowed)

    def step_ok(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """Whether the joint step a → b is at most :data:`MAX_JOINT_STEP_RAD` per joint."""
        return max_joint_distance(q_a, q_b) <= MAX_JOINT_STEP_RAD + 1e-12

    def segment_free(
        self,
        q_a: np.ndarray,
        q_b: np.ndarray,
        allowed: frozenset[str] = frozenset(),
        filled: bool = True,
    ) -> bool:
        """Whether the straight joint-space move a → b is free, checked at the
        configurations validation will check on it (DESIGN §3; to rounding where the path
        stores the move the other way round, as an approach planned as a retract).

        The path stores a move off the surface (``filled``) as
        :func:`~wipecli.motion.joint_path.straight_fill` splits it, and a step in contact
        as it is. Validation checks each stored point and, between two, equal steps of at
        most :data:`CHECK_STEP_RAD` in every joint and :data:`CHECK_STEP_M` of the TCP's
        chord; the same points are checked here, the end points a and b themselves aside.
        (Checked at other points, a move could graze an obstacle between them that
        validation then finds.)
        """
        points = np.vstack([q_a, straight_fill(q_a, q_b), q_b]) if filled else np.vstack([q_a, q_b])
        tcp = np.array([self.robot.tcp_pose(q)[:3, 3] for q in points])
        steps = np.maximum(
            np.linalg.norm(np.diff(tcp, axis=0), axis=1) / CHECK_STEP_M,
            np.abs(np.diff(points, axis=0)).max(axis=1) / CHECK_STEP_RAD,
        )
        for i, n in enumerate(np.maximum(1, np.ceil(steps - 1e-9)).astype(int)):
            if i > 0 and not self.free(points[i], allowed):
                return False
            move = points[i + 1] - points[i]
            if not all(self.free(points[i] + (k / n) * move, allowed) for k in range(1, n)):
                return False
        return True
