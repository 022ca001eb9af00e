"""Robot files (``robots/<name>.yaml``, DESIGN §2.3): what wipecli needs to know about a robot.

Reading one needs no pinocchio; :mod:`wipecli.robot.model` builds the kinematic model
from it. Robot files are read like task files: YAML 1.2 scalars (``1e-3`` is a float,
only true/false are booleans), errors with the line of the offending key.
"""

from __future__ import annotations

import functools
import importlib.metadata
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from wipecli.errors import KeyPath, RobotFileError, unreadable
from wipecli.resources import data_dir
from wipecli.spatial import pose_matrix
from wipecli.task.task import home_expanded
from wipecli.yaml12 import load_yaml

BASE_TYPES = ("planar", "fixed")
_LIMIT_KEYS = {  # PlanningLimits field -> key path under `limits`
    "revolute_velocity_max": ("revolute", "velocity_max"),
    "revolute_acceleration": ("revolute", "acceleration"),
    "prismatic_acceleration": ("prismatic", "acceleration"),
    "base_linear_velocity": ("base", "linear_velocity"),
    "base_linear_acceleration": ("base", "linear_acceleration"),
    "base_yaw_velocity": ("base", "yaw_velocity"),
    "base_yaw_acceleration": ("base", "yaw_acceleration"),
}
_ERD = "example-robot-data"
_LIMITS: dict[str, dict[str, None]] = {}
for _group, _key in _LIMIT_KEYS.values():
    _LIMITS.setdefault(_group, {})[_key] = None
KEYS: Mapping[str, Any] = {  # the keys a robot file may have; a mapping's own, nested
    "name": None,
    "urdf": None,
    "srdf": None,
    "base": {"type": None, "footprint_radius": None},
    "tool_mount_frame": None,
    "tool_mount": {"xyz": None, "rpy": None},
    "active_joints": None,
    "home": None,
    "stowed": None,
    "limits": _LIMITS,
}
MAX_MAGNITUDE = 1e3
"""Largest magnitude of a length [m], angle [rad] or limit in a robot file, as in a task."""
MIN_LIMIT = 1e-3
"""Smallest planning limit [m/s, rad/s, m/s², rad/s²]: slower is no motion to time (a
limit of 1e-300 overflowed the timing to infinite velocities)."""


@dataclass(frozen=True)
class ToolMount:
    """A TCP pose in the tool-mount frame: ``xyz`` [m] and ``rpy`` [rad], fixed axes,
    R = Rz(yaw)·Ry(pitch)·Rx(roll) (the URDF convention)."""

    xyz: tuple[float, ...]
    rpy: tuple[float, ...]

    def matrix(self) -> np.ndarray:
        """The mount as a 4x4 homogeneous transform (TCP in the mount frame)."""
        return pose_matrix(self.xyz, self.rpy)


@dataclass(frozen=True)
class PlanningLimits:
    """Rule parameters of the planning limits (DESIGN §2.3): revolute joints move at
    min(URDF velocity, ``revolute_velocity_max``), prismatic ones at their URDF velocity."""

    revolute_velocity_max: float  # [rad/s]
    revolute_acceleration: float  # [rad/s^2]
    prismatic_acceleration: float  # [m/s^2]
    base_linear_velocity: float  # [m/s]
    base_linear_acceleration: float  # [m/s^2]
    base_yaw_velocity: float  # [rad/s]
    base_yaw_acceleration: float  # [rad/s^2]


@dataclass(frozen=True)
class RobotFile:
    """A validated robot file.

    Attributes:
        name: The robot's name (the file's ``name``).
        file: The robot file it was read from.
        urdf: The URDF, relative to example-robot-data's share directory.
        srdf: The SRDF, likewise, or None where the package ships none.
        base_type: ``"planar"`` (x, y, yaw base joints) or ``"fixed"``.
        footprint_radius_m: Radius of the base's footprint around its origin [m].
        tool_mount_frame: The URDF frame the tool is mounted on (the flange).
        tool_mount: Default TCP pose in ``tool_mount_frame``.
        active_joints: URDF joints the planner moves; every other movable joint is
            locked at its home position.
        home: Home posture, joint name -> position [rad or m]; names every active
            joint and any locked joint not at 0.
        stowed: Posture for base moves (arm inside the footprint); names every
            active joint.
        limits: Planning-limit rule parameters.
    """

    name: str
    file: Path
    urdf: str
    srdf: str | None
    base_type: str
    footprint_radius_m: float
    tool_mount_frame: str
    tool_mount: ToolMount
    active_joints: tuple[str, ...]
    home: Mapping[str, float]
    stowed: Mapping[str, float]
    limits: PlanningLimits

    @property
    def urdf_path(self) -> Path:
        """Absolute path of the URDF."""
        return robot_data_dir() / home_expanded(self.urdf)

    @property
    def srdf_path(self) -> Path | None:
        """Absolute path of the SRDF, or None."""
        return robot_data_dir() / home_expanded(self.srdf) if self.srdf else None


@functools.cache
def robot_data_dir() -> Path:
    """example-robot-data's ``share/example-robot-data`` directory, found (once) through
    the distribution's file list: version 6 ships data only, no Python module.

    Raises:
        RobotFileError: example-robot-data is not installed or ships no share dir.
    """
    try:
        files = importlib.metadata.distribution(_ERD).files or []
    except importlib.metadata.PackageNotFoundError as e:
        raise RobotFileError(f"the '{_ERD}' package is not installed") from e
    for entry in files:  # e.g. cmeel.prefix/share/example-robot-data/robots/...
        parts = entry.parts
        for i in range(len(parts) - 2):
            if parts[i : i + 2] == ("share", _ERD):
                return Path(entry.locate()).parents[len(parts) - i - 3].resolve()
    raise RobotFileError(f"the '{_ERD}' package ships no share/{_ERD} directory")


def package_dirs() -> list[str]:
    """Package directories that resolve ``package://example-robot-data/...`` URIs."""
    return [str(robot_data_dir().parent)]


def shipped_robots() -> list[str]:
    """Names of the shipped robot files (``robots/<name>.yaml``), sorted."""
    return sorted(p.stem for p in data_dir("robots").glob("*.yaml"))


def load_robot_file(model: str, relative_to: Path | None = None) -> RobotFile:
    """Read and validate a robot file.

    Args:
        model: A shipped robot name (``"tiago"``) or a path to a robot YAML file.
        relative_to: Folder that relative paths are resolved against (the task
            file's folder); the working directory if None.

    Raises:
        RobotFileError: Unknown name (lists the shipped ones), unreadable file, or a
            missing/invalid key (names the file, key path and line).
    """
    if model in shipped_robots():
        path = data_dir("robots") / f"{model}.yaml"
    elif model.endswith((".yaml", ".yml")) or "/" in model or "\\" in model:
        path = home_expanded(model)
        if not path.is_absolute() and relative_to is not None:
            path = Path(relative_to) / path
        if (problem := unreadable(path)) is not None:
            raise RobotFileError(f"robot file {problem}", file=path)
    else:
        msg = f"unknown robot '{model}'."
        raise RobotFileError(msg, key_path=("robot", "model"), valid=shipped_robots())
    return _parse(path)


class _Reader:
    """Typed access to a parsed robot file that raises RobotFileError with file, key and line."""

    def __init__(self, path: Path) -> None:
        self.path = path
        document = load_yaml(path, error=RobotFileError)  # YAML 1.2 scalars, key lines
        self.data, self.line_of = document.data, document.line_of
        if not isinstance(self.data, dict):
            raise RobotFileError("a robot file must be a mapping", file=path)

    def error(self, message: str, key_path: KeyPath, valid: tuple = ()) -> RobotFileError:
        line = self.line_of(key_path)
        return RobotFileError(message, file=self.path, key_path=key_path, line=line, valid=valid)

    def get(self, *key_path: str | int, default: Any = ..., kind: type | tuple = object) -> Any:
        node: Any = self.data
        for i, key in enumerate(key_path):
            if not isinstance(node, dict | list):
                raise self.error("expected a mapping or list", key_path[:i])
            if key not in (range(len(node)) if isinstance(node, list) else node):
                if default is not ...:
                    return default
                raise self.error("missing key", key_path)
            node = node[key]
        if kind is float and isinstance(node, int) and not isinstance(node, bool):
            try:
                node = float(node)
            except OverflowError:
                msg = "expected a finite number, got an integer too large"
                raise self.error(msg, key_path) from None
        if not isinstance(node, kind) or (isinstance(node, bool) and kind is float):
            names = [k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,))]
            raise self.error(f"expected {' or '.join(names)}, got {node!r}", key_path)
        return node

    def number(
        self, *key_path: str | int, positive: bool = True, least: float | None = None
    ) -> float:
        value = self.get(*key_path, kind=float)
        if not math.isfinite(value) or (positive and value <= 0):
            raise self.error(f"expected a finite{' positive' if positive else ''} number", key_path)
        if abs(value) > MAX_MAGNITUDE:
            raise self.error(f"must be within ±{MAX_MAGNITUDE:g}, got {value:g}", key_path)
        if least is not None and value < least:
            raise self.error(f"must be at least {least:g}, got {value:g}", key_path)
        return value

    def known_keys(
        self, node: Any = None, allowed: Mapping[str, Any] = KEYS, at: KeyPath = ()
    ) -> None:
        """That every mapping holds only :data:`KEYS`' keys (a misspelt ``srdf`` was dropped)."""
        node = self.data if node is None else node
        if not isinstance(node, dict):
            return
        for key, value in node.items():
            if key not in allowed:
                raise self.error(f"unknown key '{key}'.", (*at, key), valid=tuple(allowed))
            if allowed[key] is not None:
                self.known_keys(value, allowed[key], (*at, key))

    def vector(self, *key_path: str | int, n: int = 3) -> tuple[float, ...]:
        items = self.get(*key_path, kind=list)
        if len(items) != n:
            raise self.error(f"expected a list of {n} numbers", key_path)
        return tuple(self.number(*key_path, i, positive=False) for i in range(n))

    def posture(self, key: str) -> dict[str, float]:
        """Joint name -> position [rad or m]."""
        return {name: self.number(key, name, positive=False) for name in self.get(key, kind=dict)}


def _parse(path: Path) -> RobotFile:
    r = _Reader(path)
    r.known_keys()
    base_type = r.get("base", "type", kind=str)
    if base_type not in BASE_TYPES:
        raise r.error(f"unknown base type '{base_type}'.", ("base", "type"), valid=BASE_TYPES)
    count = len(r.get("active_joints", kind=list))
    active = [r.get("active_joints", i, kind=str) for i in range(count)]
    if len(set(active)) != len(active) or not active:
        raise r.error("expected a non-empty list of distinct joint names", ("active_joints",))
    home, stowed = r.posture("home"), r.posture("stowed")
    for key, posture in (("home", home), ("stowed", stowed)):
        missing = [name for name in active if name not in posture]
        if missing:
            raise r.error(
                f"posture misses active joints {missing}: every joint of active_joints needs "
                "a home and a stowed position (is one of them misspelt there?)",
                (key,),
            )
    srdf = r.get("srdf", default=None, kind=(str, type(None)))
    srdf_path = robot_data_dir() / home_expanded(srdf) if srdf else None
    problem = None if srdf_path is None else unreadable(srdf_path)  # "" or null: no SRDF
    if problem is not None:
        raise r.error(f"SRDF {problem}: {srdf_path}", ("srdf",))
    return RobotFile(
        name=r.get("name", kind=str),
        file=path,
        urdf=r.get("urdf", kind=str),
        srdf=srdf,
        base_type=base_type,
        footprint_radius_m=r.number("base", "footprint_radius"),
        tool_mount_frame=r.get("tool_mount_frame", kind=str),
        tool_mount=ToolMount(*(r.vector("tool_mount", k) for k in ("xyz", "rpy"))),
        active_joints=tuple(active),
        home=MappingProxyType(home),
        stowed=MappingProxyType(stowed),
        limits=PlanningLimits(
            **{f: r.number("limits", *k, least=MIN_LIMIT) for f, k in _LIMIT_KEYS.items()}
        ),
    )
