"""Which link pairs self-collision checking skips (DESIGN §2.3), computed once per robot.

Like MoveIt's setup assistant: adjacent links (:mod:`wipecli.collision.adjacency`) are
skipped; a robot with an SRDF adds its ``disable_collisions`` pairs; a robot without
one (TIAGo) is sampled — random configurations within the joint limits, base joints at
0, from a seeded generator — and pairs that collide in none of them ("never"), in all
of them ("always"), or at the home posture ("default", MoveIt's name: home is a valid
posture by definition, so such a pair is an artefact of the convex hulls, e.g. TIAGo's
arm_6_link hull reaching 1.3 mm into the F/T sensor's cylinder) are skipped. The
sampled result is cached on disk (:mod:`wipecli.collision.cache`), keyed by the robot,
its URDF's hash, its locked joints and the sampling parameters.
"""

from __future__ import annotations

import logging
import math
import re
import time
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from wipecli.collision.adjacency import LinkPair, adjacent_link_pairs, urdf_parent_links
from wipecli.collision.backends import CoalBackend
from wipecli.collision.cache import (
    cache_key,
    default_cache_dir,
    file_sha256,
    read_entry,
    write_entry,
)
from wipecli.collision.geometry import CollisionGeometry, build_geometry
from wipecli.errors import RobotFileError
from wipecli.robot.model import BASE_JOINTS, RobotModel

logger = logging.getLogger(__name__)

DEFAULT_SAMPLES = 10_000
DEFAULT_SEED = 0
FORMAT = "wipecli-self-collision/3"
DEFAULT_MIN_SHARE = 0.5
"""A pair that collides at home is left unchecked ("default") only if it collides in at
least this share of the samples too: links that touch by their meshes' make (TIAGo's
wrist and force-torque sensor, in 99.95 % of them). One that touches at home but
seldom elsewhere (a UR10's shoulder and forearm at a folded home, 7 %) says the home
posture is in self-collision: it stays checked, and the home posture is refused, as
it is with an SRDF."""
REASONS = ("adjacent", "srdf", "never", "always", "default")


@dataclass(frozen=True)
class SelfCollisionFilter:
    """The link pairs that self-collision checks skip, and why.

    Attributes:
        robot: The robot's name.
        links: Links with collision geometry.
        disabled: Skipped pair -> reason (one of :data:`REASONS`).
        samples: Configurations sampled (0 when the SRDF decides).
        seed: Seed of the sampling generator.
        setup_time_s: Wall-clock spent building or loading this filter [s]
            (``setup_time_s.collision_filter`` of the report).
        source: ``"computed"``, ``"cache"`` or ``"srdf"``.
    """

    robot: str
    links: tuple[str, ...]
    disabled: Mapping[LinkPair, str]
    samples: int
    seed: int
    setup_time_s: float
    source: str

    def checks(self, a: str, b: str) -> bool:
        """Whether self-collision checking tests links ``a`` and ``b`` against each other."""
        return a != b and frozenset((a, b)) not in self.disabled

    def checked_pairs(self) -> list[tuple[str, str]]:
        """The link pairs that are checked, sorted."""
        links = sorted(self.links)
        return [(a, b) for i, a in enumerate(links) for b in links[i + 1 :] if self.checks(a, b)]


def self_collision_filter(
    robot: RobotModel,
    geometry: CollisionGeometry | None = None,
    *,
    samples: int = DEFAULT_SAMPLES,
    seed: int = DEFAULT_SEED,
    cache_dir: Path | None = None,
) -> SelfCollisionFilter:
    """The self-collision filter of ``robot``: from its SRDF, the cache, or sampling.

    Args:
        robot: The planning model.
        geometry: Its collision geometry, to reuse (built if None and needed).
        samples: Random configurations to sample (robots without SRDF).
        seed: Seed of the sampling generator.
        cache_dir: Folder of the on-disk cache; ``${XDG_CACHE_HOME:-~/.cache}/wipecli``
            if None.

    Raises:
        RobotFileError: The SRDF cannot be read.
    """
    start = time.perf_counter()
    rf = robot.robot_file
    srdf = rf.srdf_path
    if srdf is not None and srdf.is_file():
        geometry = geometry or build_geometry(robot)
        links = geometry.links
        disabled = dict.fromkeys(adjacent_link_pairs(robot, links), "adjacent")
        pairs = srdf_disabled_pairs(srdf, rf.file)
        for pair in pairs:
            if pair <= set(links):
                disabled.setdefault(pair, "srdf")
        parents = urdf_parent_links(rf.urdf_path, rf.file)
        urdf_links = set(parents) | {p for p in parents.values() if p is not None}
        foreign = [pair for pair in pairs if not pair <= urdf_links]
        if len(foreign) * 2 > len(pairs):  # a few may name links without geometry
            logger.warning(
                "%s: %d of the %d link pairs the SRDF %s disables name links the URDF does "
                "not have (e.g. %s): is it this robot's SRDF?",
                rf.file,
                len(foreign),
                len(pairs),
                srdf.name,
                " / ".join(sorted(foreign[0])),
            )
        return _filter(robot, links, disabled, 0, seed, start, "srdf")

    parameters = {
        "format": FORMAT,
        "robot": rf.name,
        "urdf_sha256": file_sha256(rf.urdf_path),
        "active_joints": list(rf.active_joints),
        "locked_positions": dict(sorted(robot.locked_positions.items())),
        # pairs that collide at home are left unchecked ("default"): another home, another set
        "home": {name: float(rf.home[name]) for name in rf.active_joints},
        "samples": int(samples),
        "seed": int(seed),
    }
    folder = cache_dir if cache_dir is not None else default_cache_dir()
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", rf.name)  # the file's name, not a path
    path = Path(folder) / f"self_collision-{name}-{cache_key(parameters)}.json"
    cached = _cached_pairs(path, read_entry(path, parameters))
    if cached is not None:
        links, disabled = cached
        return _filter(robot, links, disabled, samples, seed, start, "cache")

    geometry = geometry or build_geometry(robot)
    links = geometry.links
    disabled = sampled_disabled_pairs(robot, geometry, samples, seed)
    content = {
        "links": links,
        "disabled": sorted([*sorted(pair), reason] for pair, reason in disabled.items()),
        "compute_time_s": time.perf_counter() - start,
    }
    write_entry(path, parameters, content)
    result = _filter(robot, links, disabled, samples, seed, start, "computed")
    total = math.comb(len(links), 2)
    message = "self-collision filter of %s: %d of %d link pairs skipped, computed in %.2f s"
    logger.info(message, rf.name, len(disabled), total, result.setup_time_s)
    return result


def _cached_pairs(
    path: Path, entry: dict[str, Any] | None
) -> tuple[list[str], dict[LinkPair, str]] | None:
    """The links and disabled pairs of a cache entry, or None when there is none or its
    content is not what :func:`self_collision_filter` writes (it is then recomputed and
    written anew)."""
    if entry is None:
        return None
    links, disabled = entry.get("links"), entry.get("disabled")
    if (
        isinstance(links, list)
        and all(isinstance(link, str) for link in links)
        and isinstance(disabled, list)
        and all(
            isinstance(row, list)
            and len(row) == 3
            and all(isinstance(v, str) for v in row)
            and {row[0], row[1]} <= set(links)
            and row[2] in REASONS
            for row in disabled
        )
    ):
        return links, {frozenset((a, b)): reason for a, b, reason in disabled}
    logger.warning("ignoring malformed cache entry %s; recomputing it", path)
    return None


def sample_configurations(robot: RobotModel, samples: int, seed: int) -> np.ndarray:
    """(samples, nq) configurations uniform within the joint limits, base joints at 0
    (continuous joints over [-pi, pi]), from ``np.random.default_rng(seed)``."""
    lower, upper = np.array(robot.lower), np.array(robot.upper)
    for i, name in enumerate(robot.joint_names):
        if name in BASE_JOINTS:
            lower[i] = upper[i] = 0.0
    lower = np.where(np.isfinite(lower), lower, -math.pi)
    upper = np.where(np.isfinite(upper), upper, math.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(samples, robot.nq))


def sampled_disabled_pairs(
    robot: RobotModel, geometry: CollisionGeometry, samples: int, seed: int
) -> dict[LinkPair, str]:
    """Adjacent pairs, plus the non-adjacent link pairs that collide in none of the
    sampled configurations ("never"), in all of them ("always"), or at home and in most
    of them (:data:`DEFAULT_MIN_SHARE`, "default")."""
    links = geometry.links
    disabled: dict[LinkPair, str] = dict.fromkeys(adjacent_link_pairs(robot, links), "adjacent")
    geoms = geometry.indices("link")
    pairs = [
        (i, j)
        for n, i in enumerate(geoms)
        for j in geoms[n + 1 :]
        if geometry.bodies[i] != geometry.bodies[j]
        and frozenset((geometry.bodies[i], geometry.bodies[j])) not in disabled
    ]
    link_pair = [frozenset((geometry.bodies[i], geometry.bodies[j])) for i, j in pairs]
    backend = CoalBackend(robot.model, geometry.model, pairs)
    counts = dict.fromkeys(link_pair, 0)
    configurations = sample_configurations(robot, samples, seed)
    for q in configurations:
        for pair in {link_pair[k] for k in backend.colliding(q)}:
            counts[pair] += 1
    at_home = {link_pair[k] for k in backend.colliding(robot.home_q)}
    for pair, count in counts.items():
        if count == 0:
            disabled[pair] = "never"
        elif count == samples:
            disabled[pair] = "always"
        elif pair in at_home and count >= DEFAULT_MIN_SHARE * samples:
            disabled[pair] = "default"
            logger.info("link pair %s collides at home: not checked", sorted(pair))
    return disabled


def srdf_disabled_pairs(srdf: Path, robot_file: Path) -> set[LinkPair]:
    """The ``<disable_collisions link1= link2=>`` pairs of an SRDF."""
    try:
        root = ET.parse(srdf).getroot()
    except (OSError, ET.ParseError) as e:
        raise RobotFileError(
            f"cannot read SRDF {srdf}: {e}", file=robot_file, key_path=("srdf",)
        ) from e
    return {
        frozenset((e.get("link1"), e.get("link2")))
        for e in root.iter("disable_collisions")
        if e.get("link1") and e.get("link2") and e.get("link1") != e.get("link2")
    }


def _filter(
    robot: RobotModel,
    links: list[str] | tuple[str, ...],
    disabled: dict[LinkPair, str],
    samples: int,
    seed: int,
    start: float,
    source: str,
) -> SelfCollisionFilter:
    return SelfCollisionFilter(
        robot=robot.robot_file.name,
        links=tuple(links),
        disabled=MappingProxyType(disabled),
        samples=samples,
        seed=seed,
        setup_time_s=time.perf_counter() - start,
        source=source,
    )
