"""Routes for a planar base around the scene's floor footprints (a visibility graph).

When no single turn–drive–turn reaches a base pose, the base drives in legs
through waypoints beside the obstacles. Each scene object (a rug and a wall
cabinet too: the collision model refuses both) is seen from above as the convex
hull of its vertices; the base, a disc of its
footprint radius r, keeps r + :data:`WAYPOINT_MARGIN_M` from it at a waypoint
(r + :data:`NARROW_MARGIN_M` at a cost, for narrow passages) and at least r along
a leg (or as much as the leg's ends keep, if less). Waypoints sit at the corners
of every hull grown by that distance, so the shortest route runs from corner to
corner, as in a visibility graph. This is only a plan of
where to drive: every leg is checked afterwards against the full collision model.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from wipecli.scene.objects import SceneObject

WAYPOINT_MARGIN_M = 0.10
"""Clearance a waypoint keeps beyond the base's footprint radius [m]."""
NARROW_MARGIN_M = 0.02
"""The clearance of the waypoints a narrow passage needs (a door 4 cm wider than the
base), around footprints that another comes closer to than two wide margins allow:
used only at the cost of :data:`NARROW_PENALTY_S` each [m]."""
NARROW_PENALTY_S = 2.0
"""What a route pays for each waypoint closer than :data:`WAYPOINT_MARGIN_M` [s]."""
SAMPLE_STEP_M = 0.02
"""Spacing of the points at which a leg's clearance is measured [m]."""
LEG_OVERHEAD_S = 1.0
"""Time a leg costs beyond its length at full speed: speeding up, slowing down and
the turn in place before it (about 0.5 s each at TIAGo's limits) [s]."""
MITRE_LIMIT = 3.0
"""A corner's waypoint lies at most this many offsets from its vertex; a sharper
corner gets two, one off each edge."""
MAX_CORNERS = 8
"""A footprint with more corners is replaced by an outer polygon of fewer (:func:`footprint`)."""
OUTER_DIRECTIONS = 8
"""Edge directions of that outer polygon."""


@dataclass(frozen=True)
class Footprint:
    """One obstacle seen from above: a convex polygon, counter-clockwise.

    Attributes:
        name: The scene object's name.
        vertices: (V, 2) corners [m], counter-clockwise, V ≥ 3.
        normals: (V, 2) outward unit normal of the edge from vertex i to i + 1.
        offsets: (V,) ``normals[i] · vertices[i]``: the edge's line is n · p = offset.
    """

    name: str
    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """(N,) signed distance of ``points`` (N, 2) from the polygon's edge lines [m].

        The largest ``n · p − offset``: exact inside and beside an edge, an
        underestimate near a corner, where the mitred waypoints lie.
        """
        return np.max(points @ self.normals.T - self.offsets[None, :], axis=1)

    def corners(self, distance: float) -> np.ndarray:
        """(W, 2) the corners of the polygon grown by ``distance``, each at that distance.

        A corner is mitred (one point on the bisector); one sharper than the mitre
        limit, whose mitre would reach far out, is bevelled: a point off each of its
        two edges.
        """
        before = np.roll(self.normals, 1, axis=0)  # the edge ending at each vertex
        bisector = before + self.normals
        norm = np.linalg.norm(bisector, axis=1, keepdims=True)
        bisector = bisector / np.maximum(norm, 1e-12)
        cos_half = np.sum(bisector * self.normals, axis=1)
        mitred = cos_half >= 1.0 / MITRE_LIMIT
        reach = distance / np.where(mitred, cos_half, 1.0)
        points = [self.vertices[mitred] + bisector[mitred] * reach[mitred, None]]
        sharp = ~mitred
        points += [self.vertices[sharp] + before[sharp] * distance,
                   self.vertices[sharp] + self.normals[sharp] * distance]  # fmt: skip
        return np.vstack(points)


def _hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of (N, 2) points (Andrew's monotone chain)."""
    pts = sorted({(round(float(x), 9), round(float(y), 9)) for x, y in points})
    if len(pts) <= 2:
        return np.array(pts, dtype=float)

    def half(seq: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 1e-12:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def footprint(name: str, xy: np.ndarray) -> Footprint:
    """The footprint of points ``xy`` (N, 2) seen from above: their convex hull.

    A hull of fewer than three corners (an object seen edge-on, or a point) is
    widened by 1 mm on each side, so it is still a polygon. A hull of more than
    :data:`MAX_CORNERS` corners (a cylinder's, a scanned mesh's) is replaced by the
    polygon around it whose edges face :data:`OUTER_DIRECTIONS` directions evenly
    spread (it contains the hull, 2 cm wider for a 25 cm cylinder), so a route has
    few corners to try.
    """
    hull = _hull(np.asarray(xy, dtype=float).reshape(-1, 2))
    if len(hull) < 3:
        a, b = hull[0], hull[-1]
        along = b - a if np.linalg.norm(b - a) > 1e-9 else np.array([1e-3, 0.0])
        side = np.array([-along[1], along[0]]) / np.linalg.norm(along) * 1e-3
        ahead = along / np.linalg.norm(along) * 1e-3
        hull = _hull(np.array([a - side - ahead, a + side - ahead, b - side + ahead,
                               b + side + ahead]))  # fmt: skip
    elif len(hull) > MAX_CORNERS:
        hull = _outer_polygon(hull, OUTER_DIRECTIONS)
    edges = np.roll(hull, -1, axis=0) - hull
    normals = np.column_stack([edges[:, 1], -edges[:, 0]])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return Footprint(name, hull, normals, np.sum(normals * hull, axis=1))


def _outer_polygon(hull: np.ndarray, directions: int) -> np.ndarray:
    """The counter-clockwise polygon bounded by the supporting lines of ``hull`` with
    outward normals at ``directions`` evenly spread angles: it contains the hull."""
    angles = 2.0 * np.pi * np.arange(directions) / directions
    normals = np.column_stack([np.cos(angles), np.sin(angles)])
    support = np.max(hull @ normals.T, axis=0)
    corners = []
    for k in range(directions):
        n1, n2 = normals[k], normals[(k + 1) % directions]
        ends = [support[k], support[(k + 1) % directions]]
        corners.append(np.linalg.solve(np.array([n1, n2]), ends))
    return _hull(np.array(corners))


def floor_footprints(objects: Iterable[SceneObject]) -> tuple[Footprint, ...]:
    """The footprints of the scene objects, every one an obstacle to the base as the
    collision model sees it: a rug its wheels would touch, and a wall cabinet its
    torso or arm might meet even where the base would pass under it."""
    return tuple(footprint(o.name, o.vertices[:, :2]) for o in objects)


def clearance(footprints: Sequence[Footprint], points: np.ndarray) -> np.ndarray:
    """(N,) the smallest signed distance of ``points`` (N, 2) from any footprint [m]."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not footprints:
        return np.full(len(points), np.inf)
    return np.min([f.clearance(points) for f in footprints], axis=0)


class RouteMap:
    """Waypoints around the footprints and the legs between them that keep clear.

    A footprint inside another (a board on a table) is left out: the outer one is
    always the nearer. Legs between two waypoints are checked once and kept for
    later routes.

    Args:
        footprints: The obstacles seen from above.
        radius: The base's footprint radius [m].
        speed: The base's forward speed limit, for the time a leg takes [m/s].
    """

    def __init__(self, footprints: Sequence[Footprint], radius: float, speed: float) -> None:
        within = [[bool(np.all(o.clearance(f.vertices) <= 1e-9)) for o in footprints]
                  for f in footprints]  # fmt: skip
        # of footprints inside one another both ways (the same outline twice) the first stays
        self.footprints = tuple(
            f for i, f in enumerate(footprints)
            if not any(
                j != i and within[i][j] and (not within[j][i] or j < i)
                for j in range(len(footprints))
            )
        )  # fmt: skip
        self.radius = float(radius)
        self.speed = float(speed)
        # narrow passages lie between footprints closer than two wide waypoint margins
        gap = 2.0 * (self.radius + WAYPOINT_MARGIN_M)
        crowded = [
            any(o is not f and float(np.min(f.clearance(o.vertices))) < gap
                for o in self.footprints)
            for f in self.footprints
        ]  # fmt: skip
        waypoints, penalties = [np.zeros((0, 2))], [np.zeros(0)]
        for margin, penalty in ((WAYPOINT_MARGIN_M, 0.0), (NARROW_MARGIN_M, NARROW_PENALTY_S)):
            grown = self.radius + margin
            near = [f for f, c in zip(self.footprints, crowded, strict=True) if c or not penalty]
            points = np.vstack([np.zeros((0, 2)), *(f.corners(grown) for f in near)])
            points = points[clearance(self.footprints, points) >= grown - 1e-6]
            waypoints.append(points)
            penalties.append(np.full(len(points), penalty))
        self.waypoints = np.vstack(waypoints)
        self._penalty = np.concatenate([[0.0, 0.0], *penalties])  # start and goal first
        self._legs: dict[tuple[int, int], bool] = {}
        boxes = [(f.vertices.min(axis=0), f.vertices.max(axis=0)) for f in self.footprints]
        self._low = np.array([lo for lo, _ in boxes]).reshape(-1, 2) - self.radius
        self._high = np.array([hi for _, hi in boxes]).reshape(-1, 2) + self.radius

    def leg_clear(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether driving a → b keeps the footprint radius from every obstacle.

        A leg may come as close to an obstacle as its own ends are (the start and the
        base pose often stand closer), but no closer, and never into it.
        """
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(2, int(math.ceil(float(np.linalg.norm(b - a)) / SAMPLE_STEP_M)) + 1)
        samples = a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]
        # only footprints whose box, grown by the radius, meets the leg's can be too near
        near = np.all((self._low <= np.maximum(a, b)) & (self._high >= np.minimum(a, b)), axis=1)
        for k in np.flatnonzero(near).tolist():
            f = self.footprints[k]
            gaps = f.clearance(samples)
            need = max(0.0, min(self.radius, float(gaps[0]), float(gaps[-1])))
            if np.any(gaps < need - 1e-6):
                return False
        return True

    def shortest(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        blocked: Collection[tuple[int, int]] = (),
    ) -> list[int] | None:
        """The quickest route start → goal as node ids (0 = start, 1 = goal, then
        waypoints 2…), or None; legs in ``blocked`` are not used.

        A leg costs its length at :attr:`speed` plus :data:`LEG_OVERHEAD_S`, and
        :data:`NARROW_PENALTY_S` more into a narrow waypoint. A* over the visibility
        graph, guided by the straight distance to the goal; a leg is checked only when
        the search reaches a node by it (lazily), so most legs are never checked.
        """
        nodes = self._nodes(start, goal)
        # never more than what is left: the straight time, and one more leg but at the goal
        ahead = np.linalg.norm(nodes - nodes[1], axis=1) / self.speed + LEG_OVERHEAD_S
        ahead[1] = 0.0
        # entries: (cost so far + straight time to the goal, cost so far, node, reached from)
        heap: list[tuple[float, float, int, int]] = [(float(ahead[0]), 0.0, 0, -1)]
        came: dict[int, int] = {}
        done: set[int] = set()
        ends: dict[tuple[int, int], bool] = {}  # legs from the start or to the goal
        while heap:
            _, cost, node, parent = heapq.heappop(heap)
            if node in done:
                continue
            if parent >= 0:
                key = (min(node, parent), max(node, parent))
                verdicts = ends if key[0] < 2 else self._legs
                if key not in verdicts:
                    verdicts[key] = self.leg_clear(nodes[parent], nodes[node])
                if not verdicts[key]:
                    continue
                came[node] = parent
            if node == 1:
                route = [1]
                while route[-1] != 0:
                    route.append(came[route[-1]])
                return route[::-1]
            done.add(node)
            lengths = np.linalg.norm(nodes - nodes[node], axis=1) / self.speed
            steps = cost + lengths + LEG_OVERHEAD_S + self._penalty
            for other in range(len(nodes)):
                if other in done or other == node or (node, other) in blocked:
                    continue
                heapq.heappush(
                    heap, (float(steps[other] + ahead[other]), float(steps[other]), other, node)
                )
        return None

    def points(self, start: np.ndarray, goal: np.ndarray, route: Sequence[int]) -> np.ndarray:
        """(L + 1, 2) the positions of a route's nodes [m]."""
        return self._nodes(start, goal)[list(route)]

    def _nodes(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """(2 + W, 2) start, goal, then the waypoints."""
        ends = np.array([start, goal], dtype=float).reshape(2, 2)
        return np.vstack([ends, self.waypoints])
