"""Look-ahead: the IK solution a branch touches down in (Sec. 5.1, Algorithm 1).

Algorithm 1 follows a branch from the configuration it touched down in, and
the warm-started IK solution of the first node is the one nearest the arm's
current pose. It may also be the one that runs into a joint limit half-way
along the branch. The global method then has to lift the tool off and come
down again in another IK branch: a retract, a transit and an approach more.
On a Panda absorbing the whole chopping board in one tour this cost one
seed 7 s (joint 6 at its limit on the near row).

:func:`touch_down_solution` follows the branch ahead, pose by pose with
Algorithm 1's validity rules at the yaws it tries first (:func:`outlook`), from
the warm start and from further distinct IK solutions of the first node, and
says which one to touch down in:

- for a pushing branch (collect, skim: short, many per action) the warm
  start, unless the look-ahead fails somewhere along it or comes within
  ``TWIN_MARGIN`` (2 % of a joint's range) of a limit, and another solution
  does better on that: fewer failures, or as few with that margin kept (a
  Panda whose elbow is folded near joint 4's limit over the board's near
  edge otherwise starts branches it can hardly rise from: its retracts then
  go through a fresh IK solution, a long joint motion);
- for an absorbing tour (one long branch per action) the solution that
  fails least often and then stays farthest from the joint limits,
  since the tour's whole joint route follows from where it starts and the
  transit to it is paid once.

A pushing action's first branch sets the IK branch (the arm's posture family) that
warm starts carry through the rest of its branches. There every candidate, the warm
start's too, is weighed after failures and margin by the time it costs: the
rest-to-rest move from the arm's pose to it, plus, for each branch of the action, a
retract and an approach as slow as its own (:func:`lift_s`); another than the warm
start's must save :data:`SWITCH_GAIN_S`. On the Panda over the chopping board the
warm start's family lifts 5 cm with 0.2–1.5 rad where another takes 0.15–0.4 (its
shoulder joints 1 and 3 nearly aligned). Measured (``python
benchmarks/wholebody.py``, seeds 0..4): Panda collect RRT 47.2 → 45.0 s, KDE
51.1 → 48.3 s, skim GRID 26.3 → 23.2 s, RRT 41.4 → 40.5 s, KDE 45.3 → 44.2 s,
collect GRID and absorbing within 0.1 s; TIAGo's families all lift with about
0.1 rad, and its cells move by 0.2 s at most. Performance is unchanged. The
breakfast example (TIAGo, two surfaces), seeds 0 and 1: 63.4 → 57.4 s and
58.2 → 54.8 s; the other shipped examples within 0.6 s.

A family whose warm starts cannot touch down some later branch costs a switch there:
the branch is searched in another family, and the arm transits to it (the Panda's
collect KDE, seed 3: at its third branch, 4 rad of joint 7 in a 5.2 s transit). So
the first branch's candidates are weighed, after failures and margin and before cost,
by the branches ahead whose first node their family misses (:func:`family_misses`, a
chain of two IK solutions per branch). Measured on the chopping board (collect and skim,
3 strategies, 30 plans each, the same performance, all valid): the Panda 1072.1 →
1059.4 s (seeds 0..4; collect RRT 39.1 → 38.6 s, KDE 46.1 → 44.1 s), 1103.2 → 1085.5 s
under another motion seed, 1065.9 → 1043.9 s (seeds 5..9); TIAGo 1094.2 → 1093.6 s,
and unchanged under another motion seed and for seeds 5..9; the other shipped tasks
(seeds 0 and 1) the same plans, but the breakfast's seed 0, 52.6 → 52.8 s. It costs
about 0.1 s of computation per pushing Panda plan and 0.03 s per TIAGo one.

The first branch is weighed so also where the warm start has no collision-free
solution (the Panda's skim RRT, seed 4: none from its home pose). It used to be left
to the resolver's search, which tries the warm start at the other yaws and then picks
a family by cost alone; that family came within 0.3 % of a limit at the next branch,
whose look-ahead then changed family with a 4.9 s transit. Measured as above: the
Panda 1059.4 → 1044.4 s (seeds 0..4; collect RRT 38.6 → 37.7 s, KDE 44.1 → 43.9 s,
skim RRT 35.3 → 33.9 s, KDE 37.1 → 36.6 s), 1085.5 → 1057.1 s under the other motion
seed, 1043.9 → 1037.4 s (seeds 5..9): of the 90 plans 16 faster and 5 slower, by at
most 0.5 s; TIAGo's 90 unchanged. The other shipped tasks (seeds 0 and 1) plan the
same, but the counter's seed 0 (TIAGo, a skim): 44.6 → 45.0 s.

At a later branch a solution taken for joint-limit margin alone (the warm start fails
nowhere along the branch) is a change of family too, and may cost a long transit. It
is taken only where the move there and the lifts of the branches left are predicted to
cost at most :data:`SWITCH_GAIN_S` more than staying. The prediction is first order:
TIAGo's skim RRT, seed 4, changes family for a warm start at 1.8 % of a joint's range
at a predicted 0.7 s more, which the rule lets through, and its transit takes 4.4 s.
Measured on the same 180 plans (TIAGo and Panda, seeds 0..4, another motion seed,
seeds 5..9; the same performance, all valid): 9 faster by 0.7–9.4 s, 1 slower (the
Panda's skim KDE, seed 6: 36.9 → 38.8 s); TIAGo 1093.6 → 1086.7 s (collect RRT 37.3 →
36.6 s, skim RRT 40.0 → 39.3 s), 1097.2 → 1081.9 s and 1083.7 s unchanged; the Panda
1044.4 s unchanged, 1057.1 → 1052.6 s and 1037.4 → 1037.8 s. The other shipped tasks
(seeds 0 and 1) plan the same, but the windshield's seed 1, 139.3 → 128.6 s, and the
counter's seed 1, 38.2 → 39.6 s.

So such a change is also measured before it is made: the move onto the solution, as
the resolver would plan it (retract, transit, approach; ``change_s``), must take at most
:data:`SWITCH_GAIN_S` longer than the move onto the warm start's. In the TIAGo case
above the straight transit collides and the one around takes 4.4 s: planned, the move
takes 5.3 s against 2.8 s. The same 180 plans change family for margin alone 15 times;
2 of those changes are refused now: TIAGo's skim RRT, seed 4, 48.9 → 46.0 s (the cell
39.3 → 38.7 s), and seed 8, 37.9 → 37.7 s. The other 178 plans are the same, with the
same performance. Measuring costs two branch changes' planning (about 0.1 s) per
change of family for margin alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from wipecli.motion.context import MotionContext
from wipecli.motion.ik import ik_solutions, lift_motion
from wipecli.motion.path_following import edge_poses, nearest_turn, tcp_target
from wipecli.motion.yaw_reference import TWIN_MARGIN, limit_margin
from wipecli.motion.yaw_sequence import rest_to_rest_s
from wipecli.scene.surface import Surface
from wipecli.toolpath.ideal import RETRACT_M, branch_yaws

SWITCH_GAIN_S = 1.0
"""At an action's first branch, how much time [s] another solution must be predicted to
save against the warm start's to be taken instead (when failures and margin tie): the
prediction is first order, and TIAGo's solutions differ by less than its error. Measured
on the chopping board (collect and skim, seeds 0..4): without it TIAGo's collect RRT and
KDE ran 0.3 and 0.4 s slower; 0.5 s gives the Panda's cells as 1 s does and TIAGo's within
0.3 s; 2 s loses the Panda's collect RRT 45.0 → 48.9 s. At a later branch, how much more
a solution taken for joint-limit margin alone may be predicted to cost (see the module
docstring; only 1 s was measured there), and how much longer the move onto it, as
planned, may take."""
SOLUTIONS = 6
"""Distinct IK solutions of the first node weighed besides the warm start's."""
FIRST_SOLUTIONS = 24
"""As :data:`SOLUTIONS`, at a pushing action's first branch, whose posture family the
action's every retract and approach keeps; they are followed ahead cheapest first, and
only while one could still win. With six, which families were found was luck: the
Panda's collect GRID on the chopping board, seed 0, under six motion seeds ran
34.9–52.9 s (mean 39.6 s; the families it kept lifted 5 cm in 0.6–1.0 s, first order);
with 24, 34.9–36.0 s (mean 35.2 s). ``python benchmarks/wholebody.py`` (seeds 0..4):
Panda collect GRID 42.8 → 35.4 s, skim GRID 23.2 → 21.2 s, skim KDE 42.2 → 39.5 s,
collect KDE 42.8 → 42.4 s, collect RRT 39.9 → 40.0 s, skim RRT 40.0 → 42.4 s (its seed
2 picks the same family, and the random draws after it differ: 36.0 → 58.9 s); the
same 30 Panda plans under another motion seed: 5 of 6 cells faster, 235.7 → 227.6 s in
all. TIAGo's families lift alike: its cells within 0.3 s. Performance unchanged; median
computation 1.82 → 1.85 s per plan (the machine 38 → 41 ms on the benchmarks' loop)."""
SOLUTION_SPACING_RAD = 0.3
"""The solutions weighed are at least this far apart (max-norm over the movable joints)
[rad]: distinct IK branches, not the same one twice."""


@dataclass(frozen=True)
class Outlook:
    """How a branch's local following goes from one start configuration.

    Attributes:
        failures: Tool poses along the branch that the arm cannot reach from the last.
        margin: The smallest joint-limit margin along the way (fraction of a range).
    """

    failures: int
    margin: float

    def key(self, tour: bool) -> tuple[float, ...]:
        """Sort key, best first: fewest failures, then the largest margin (for a pushing
        branch only up to :data:`~wipecli.motion.yaw_reference.TWIN_MARGIN`)."""
        if tour:
            return (self.failures, -self.margin)
        return (self.failures, -min(self.margin, TWIN_MARGIN))


@dataclass(frozen=True)
class BranchesAhead:
    """A pushing action's branches from its first on, whose first nodes the posture family
    its first branch touches down in must reach (:func:`family_misses`).

    Attributes:
        points: Each branch's waypoints, (L, 2) surface frame [m], the first branch first.
        long_side: The footprint's long side a [m], which sets the default yaws
            (:func:`~wipecli.toolpath.ideal.branch_yaws`).
        offset: The free-DOF offset Algorithm 1 tries first [rad].
    """

    points: Sequence[np.ndarray]
    long_side: float
    offset: float


def outlook(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q: np.ndarray,
    points: np.ndarray,
    yaws: list[float],
    yaw: float,
) -> Outlook:
    """Follow the branch ``points`` from ``q`` (at ``points[0]``, footprint ``yaw``).

    Every tool pose Algorithm 1 would follow at the given yaws
    (:func:`~wipecli.motion.path_following.edge_poses`: turns in place, then the
    sweep at ≤ 1 cm) is solved by IK warm-started at the last pose reached; a pose
    fails when IK does, a joint steps more than 0.1 rad or the pose collides (the
    motion between two poses is not checked here), and the look-ahead goes on from
    the last pose reached. The local method would stop at the first failure;
    counting every one tells a near miss from a branch the arm cannot hold at all.

    Args:
        ctx: The motion context.
        surface: The surface wiped.
        allowed: Bodies the tool may touch in contact.
        q: The configuration at ``points[0]``.
        points: (L, 2) the branch's waypoints [m].
        yaws: The yaw of each edge [rad] (turned the short way from the last).
        yaw: The footprint yaw at ``points[0]`` [rad].

    Returns:
        The failures and the smallest joint-limit margin along the branch.
    """
    failures, margin = 0, limit_margin(ctx, q)
    for k in range(len(points) - 1):
        target_yaw = nearest_turn(yaw, yaws[k])
        poses = edge_poses(points[k], points[k + 1], yaw, target_yaw)
        yaw = target_yaw
        for target in poses.targets(surface):
            result = ctx.ik(target, q)
            if (
                not result.success
                or not ctx.step_ok(q, result.q)
                or not ctx.free(result.q, allowed)
            ):
                failures += 1
                continue
            q = np.array(result.q)
            margin = min(margin, limit_margin(ctx, q))
    return Outlook(failures, margin)


def family_misses(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    q: np.ndarray,
    yaw: float,
    ahead: BranchesAhead,
) -> int:
    """How many branches after the first the warm starts from ``q`` (at the first
    branch's first node, footprint ``yaw``) do not touch down: where they do not, path
    following must search another posture family there and transit to it.

    Chained as path following's warm starts run: each branch's last node is solved from
    its first, and the next branch's first node from there, at its default yaw or its
    twin (turned the short way, Algorithm 1's first offset added); a first node that
    neither reaches collision-free is a miss, and the chain goes on from the last
    configuration reached. First order: the edges between are not followed (that is
    :func:`outlook`'s work for the first branch), two IK solutions per branch; a branch
    of one waypoint, which has no edge to take a yaw from, is not asked.
    """
    misses = 0
    for k, points in enumerate(ahead.points):
        yaws = branch_yaws(points, ahead.long_side, yaw, False)
        if not yaws:
            continue
        if k > 0:
            reached = None
            for default in (yaws[0], yaws[0] + math.pi):
                turned = nearest_turn(yaw, default + ahead.offset)
                result = ctx.ik(tcp_target(surface, points[0], turned), q)
                if result.success and ctx.free(result.q, allowed):
                    reached = (np.array(result.q), turned)
                    break
            if reached is None:
                misses += 1
                continue
            q, yaw = reached
        end_yaw = nearest_turn(yaw, yaws[-1] + ahead.offset)
        result = ctx.ik(tcp_target(surface, points[-1], end_yaw), q)
        if result.success:
            q, yaw = np.array(result.q), end_yaw
    return misses


def lift_s(ctx: MotionContext, q: np.ndarray) -> float:
    """Rest-to-rest seconds of the joint motion lifting the tool :data:`RETRACT_M` off
    the surface from ``q`` (:func:`~wipecli.motion.ik.lift_motion`): a retract's
    time, to first order, and an approach's."""
    dq = lift_motion(ctx.robot, q, RETRACT_M, ctx.movable)
    return rest_to_rest_s(ctx.robot.velocity, ctx.robot.acceleration, q, q + dq)


def posture_cost_s(ctx: MotionContext, start: np.ndarray, q: np.ndarray, branches: int) -> float:
    """Predicted seconds of touching down in ``q`` from ``start``: the rest-to-rest move
    there, plus a retract and an approach as slow as its own (:func:`lift_s`) for each of
    ``branches`` branches that warm starts will keep in its posture family."""
    move = rest_to_rest_s(ctx.robot.velocity, ctx.robot.acceleration, start, q)
    return move + (2 * branches * lift_s(ctx, q) if branches > 0 else 0.0)


def touch_down_solution(
    ctx: MotionContext,
    surface: Surface,
    allowed: frozenset[str],
    start: np.ndarray,
    points: np.ndarray,
    yaws: list[float],
    yaw: float,
    tour: bool,
    branches: int = 0,
    ahead: BranchesAhead | None = None,
    left: int = 0,
    change_s: Callable[[np.ndarray], float | None] | None = None,
) -> np.ndarray | None:
    """The IK solution to touch the branch down in, or None to keep the warm start's.

    Args:
        ctx: The motion context.
        surface: The surface wiped.
        allowed: Bodies the tool may touch in contact.
        start: The arm's configuration before the branch (the warm start).
        points: (L, 2) the branch's waypoints [m], L ≥ 2.
        yaws: The yaw of each edge that Algorithm 1 tries first [rad].
        yaw: The footprint yaw the tool comes down with [rad].
        tour: An absorbing tour (see the module docstring) rather than a pushing branch.
        branches: For a pushing action's first branch, the number of branches of the
            action, whose retracts and approaches the chosen posture family sets (see
            the module docstring); 0 for the others and for a tour.
        ahead: With ``branches``, the action's branches from this one on: a candidate's
            :func:`family_misses` then count after its failures and margin, before its cost.
        left: For a pushing action's later branch, its branches left, this one included:
            where the warm start fails nowhere along the branch, a solution taken for
            margin alone may be predicted (:func:`posture_cost_s`) to cost at most
            :data:`SWITCH_GAIN_S` more than the warm start's.
        change_s: The seconds of the branch change onto a contact configuration at
            ``points[0]`` as the caller would plan it (None where it has none): a
            solution taken for margin alone must also be measured to cost at most
            :data:`SWITCH_GAIN_S` more than the warm start's.

    Returns:
        A collision-free configuration at ``points[0]`` other than the warm start's,
        when the look-ahead prefers it; None otherwise. Where the warm start has no
        collision-free solution there, a pushing action's first branch (``branches``)
        gets the best candidate, and the others None (the caller's own search, which
        tries the other yaws first, handles that).
    """
    target = tcp_target(surface, points[0], yaw)
    warm = ctx.ik(target, start)
    warm_free = warm.success and ctx.free(warm.q, allowed)
    if not warm_free and branches <= 0:
        return None

    def key(q: np.ndarray, seen: Outlook, switch_s: float, misses: int = 0) -> tuple[float, ...]:
        if branches <= 0:
            return seen.key(tour)
        return (*seen.key(tour), misses, posture_cost_s(ctx, start, q, branches) + switch_s)

    def missed(q: np.ndarray) -> int:
        if ahead is None or branches <= 0:
            return 0
        return family_misses(ctx, surface, allowed, q, yaw, ahead)

    best: np.ndarray | None = None
    best_key: tuple[float, ...] = (math.inf,)  # without a warm start, any candidate is better
    dearest = math.inf  # the predicted cost [s] above which no candidate is taken
    if warm_free:
        q_warm = np.array(warm.q)
        own = outlook(ctx, surface, allowed, q_warm, points, yaws, yaw)
        if branches <= 0 and not tour and own.failures == 0:
            if own.margin >= TWIN_MARGIN:
                return None
            dearest = posture_cost_s(ctx, start, q_warm, left) + SWITCH_GAIN_S
        best_key = key(q_warm, own, 0.0, missed(q_warm))
    count = FIRST_SOLUTIONS if branches > 0 else SOLUTIONS
    others = [
        np.array(other.q)
        for other in ik_solutions(
            ctx.robot, target, [start], ctx.movable, rng=ctx.rng, count=count,
            min_distance_rad=SOLUTION_SPACING_RAD, known=(warm.q,) if warm_free else (),
        )
    ]  # fmt: skip
    ctx.stats.ik_calls += count
    ranked: list[tuple[tuple[float, ...] | None, np.ndarray]] = [(None, q) for q in others]
    if branches > 0:
        # cheapest first, each with the key it would have with the best outlook there
        # is; once that cannot beat the best, no candidate after it can
        unbeaten = Outlook(0, math.inf)
        ranked = sorted(
            ((key(q, unbeaten, SWITCH_GAIN_S), q) for q in others), key=lambda pair: pair[0]
        )
    for bound, q in ranked:
        if bound is not None and bound >= best_key:
            break
        if not ctx.free(q, allowed) or (
            dearest < math.inf and posture_cost_s(ctx, start, q, left) > dearest
        ):
            continue
        seen = outlook(ctx, surface, allowed, q, points, yaws, yaw)
        weighed = key(q, seen, SWITCH_GAIN_S)
        if weighed < best_key:  # misses can only lose it the lead: count them for it alone
            weighed = key(q, seen, SWITCH_GAIN_S, missed(q))
        if weighed < best_key:
            best, best_key = q, weighed
    if best is not None and dearest < math.inf and change_s is not None:
        # taken for margin alone on a first-order prediction: measure both moves
        taken, kept = change_s(best), change_s(q_warm)
        if taken is not None and kept is not None and taken > kept + SWITCH_GAIN_S:
            return None
    return best
