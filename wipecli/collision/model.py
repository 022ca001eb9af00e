"""Collision queries of the whole robot with its tool in the scene (DESIGN §1 stages 7 and 9).

Checked at a configuration q:

- robot links vs scene objects — always, also the body carrying a wiped surface;
- the tool vs scene objects, except those named in ``allowed`` (the surface's body
  during contact, DESIGN §3 "Validation");
- robot links vs each other, except the pairs the :class:`SelfCollisionFilter` skips;
- the tool vs robot links, except the link it is mounted on, that link's neighbours
  and the links rigid with the TCP (wrist, F/T sensor).

Link meshes are convex hulls (:mod:`wipecli.collision.hulls`); the backend is coal
through pinocchio's broad phase (:mod:`wipecli.collision.backends`). A CollisionModel
keeps scratch data: use one per thread.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from wipecli.collision.adjacency import tool_neighbour_links
from wipecli.collision.backends import make_backend
from wipecli.collision.geometry import (
    SCENE_PREFIX,
    CollisionGeometry,
    ToolShape,
    build_geometry,
    index_pairs,
)
from wipecli.collision.self_filter import (
    DEFAULT_SAMPLES,
    DEFAULT_SEED,
    SelfCollisionFilter,
    self_collision_filter,
)
from wipecli.robot.model import RobotModel
from wipecli.scene.build import Scene

PAIR_KINDS = ("link-scene", "tool-scene", "link-link", "tool-link")


class Contact(NamedTuple):
    """Two bodies in collision: link names, ``"tool:<name>"`` or ``"scene:<name>"``.

    ``a`` is the robot's body (link or tool); ``b`` is a scene object, the tool, or
    the later link in model order.
    """

    a: str
    b: str


class CollisionModel:
    """Collision checks of a robot, its tool and a static scene.

    Args:
        robot: The planning model (its ``model``; its scratch ``data`` is not used).
        geometry: Geometry of links, tool and scene on ``robot.model``.
        self_filter: Link pairs that self-collision checks skip.
        backend: ``"coal"`` (default, fastest) or ``"fcl"``.
    """

    def __init__(
        self,
        robot: RobotModel,
        geometry: CollisionGeometry,
        self_filter: SelfCollisionFilter,
        backend: str = "coal",
    ) -> None:
        self.robot = robot
        self.geometry = geometry
        self.self_filter = self_filter
        bodies = geometry.bodies
        links, tool, scene = (geometry.indices(k) for k in ("link", "tool", "scene"))
        neighbours = tool_neighbour_links(robot, geometry.links)
        checks = self_filter.checks
        candidates = {
            "link-scene": index_pairs(links, scene),
            "tool-scene": index_pairs(tool, scene),
            "link-link": [
                (i, j) for i, j in index_pairs(links, links) if checks(bodies[i], bodies[j])
            ],
            # links precede the tool in the geometry model, so i is the link
            "tool-link": [
                (i, j) for i, j in index_pairs(links, tool) if bodies[i] not in neighbours
            ],
        }
        self.pairs: list[tuple[int, int]] = []
        self.pair_kinds: list[str] = []
        for kind in PAIR_KINDS:
            self.pairs += candidates[kind]
            self.pair_kinds += [kind] * len(candidates[kind])
        # Contacts name the robot's body first: links, then the tool, then the scene
        self.contacts = [Contact(bodies[i], bodies[j]) for i, j in self.pairs]
        self.scene_objects = frozenset(bodies[k][len(SCENE_PREFIX) :] for k in scene)
        self._tool_scene: dict[str, list[int]] = {}
        for n, (kind, contact) in enumerate(zip(self.pair_kinds, self.contacts, strict=True)):
            if kind == "tool-scene":
                self._tool_scene.setdefault(contact.b[len(SCENE_PREFIX) :], []).append(n)
        self._scene_pairs = [
            n for n, kind in enumerate(self.pair_kinds) if kind in ("link-scene", "tool-scene")
        ]
        self._allowed: frozenset[str] = frozenset()
        self.backend = make_backend(backend, robot.model, geometry.model, self.pairs)

    @property
    def pair_counts(self) -> dict[str, int]:
        """Number of geometry pairs checked per kind (before ``allowed``)."""
        return {kind: self.pair_kinds.count(kind) for kind in PAIR_KINDS}

    def in_collision(self, q: np.ndarray, *, allowed: frozenset[str] = frozenset()) -> bool:
        """Whether anything collides at ``q`` (stops at the first collision).

        Args:
            q: Configuration over ``robot.joint_names`` [m, rad].
            allowed: Scene objects the tool may touch (the wiped surface's body).
        """
        self._allow(allowed)
        return self.backend.any_collision(self._configuration(q))

    def check(self, q: np.ndarray, *, allowed: frozenset[str] = frozenset()) -> list[Contact]:
        """Every pair of bodies in collision at ``q``, each once, in model order.

        Args:
            q: Configuration over ``robot.joint_names`` [m, rad].
            allowed: Scene objects the tool may touch (the wiped surface's body).
        """
        self._allow(allowed)
        hits = self.backend.colliding(self._configuration(q))
        return list(dict.fromkeys(self.contacts[k] for k in hits))

    def clearance(self, q: np.ndarray, *, allowed: frozenset[str] = frozenset()) -> float:
        """Smallest distance [m] from a link or the tool to a scene object at ``q``
        (negative when penetrating; +inf for an empty scene), ``allowed`` excepted."""
        if not hasattr(self.backend, "distances"):
            raise NotImplementedError(f"the {self.backend.name} backend computes no distances")
        skip = {n for name in allowed for n in self._tool_scene.get(name, ())}
        pairs = [n for n in self._scene_pairs if n not in skip]
        if not pairs:
            return math.inf
        return float(self.backend.distances(self._configuration(q), pairs).min())

    def _allow(self, allowed: Iterable[str]) -> None:
        allowed = frozenset(allowed)
        if allowed == self._allowed:
            return
        unknown = allowed - self.scene_objects
        if unknown:
            valid = ", ".join(sorted(self.scene_objects))
            raise ValueError(f"unknown scene objects {sorted(unknown)}; valid: {valid}")
        for name, pairs in self._tool_scene.items():
            for n in pairs:
                self.backend.set_active(n, name not in allowed)
        self._allowed = allowed

    def _configuration(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nq,):
            raise ValueError(f"expected a configuration of {self.robot.nq} entries, got {q.shape}")
        return q


def build_collision_model(
    robot: RobotModel,
    scene: Scene | None,
    tool: ToolShape | None,
    *,
    self_filter: SelfCollisionFilter | None = None,
    backend: str = "coal",
    filter_samples: int = DEFAULT_SAMPLES,
    filter_seed: int = DEFAULT_SEED,
    cache_dir: Path | None = None,
) -> CollisionModel:
    """The collision model of ``robot`` holding ``tool`` in ``scene``.

    Args:
        robot: The planning model.
        scene: The task's scene (static obstacles), or None for none.
        tool: The mounted tool (``ToolShape.from_task(task, name)``), or None.
        self_filter: A filter to reuse; else :func:`self_collision_filter` with
            ``filter_samples``, ``filter_seed`` and ``cache_dir`` builds or loads it.
        backend: ``"coal"`` or ``"fcl"`` (see :mod:`wipecli.collision.backends`).
        filter_samples: Configurations the filter samples (robots without SRDF).
        filter_seed: Seed of the filter's sampling.
        cache_dir: The filter's cache folder (default ``${XDG_CACHE_HOME:-~/.cache}/wipecli``).

    Raises:
        RobotFileError: The URDF's collision geometry or the SRDF cannot be read.
        TaskFileError: The tool mesh cannot be read.
    """
    geometry = build_geometry(robot, scene, tool)
    if self_filter is None:
        self_filter = self_collision_filter(
            robot, geometry, samples=filter_samples, seed=filter_seed, cache_dir=cache_dir
        )
    return CollisionModel(robot, geometry, self_filter, backend)
