"""Task loading (stage 1): YAML 1.2 → schema → cross-references → :class:`Task`."""

from __future__ import annotations

import contextlib
import types
import typing
from pathlib import Path
from typing import Any, NoReturn

import pydantic
from pydantic import BaseModel

from wipecli.errors import (
    IS_FOLDER,
    NOT_FOUND,
    KeyPath,
    RobotFileError,
    TaskFileError,
    format_key_path,
    unreadable,
)
from wipecli.task.schema import TaskSpec
from wipecli.task.task import Task, home_expanded, named_path
from wipecli.yaml12 import YamlDocument, load_yaml

FLAT_RATIO = 1e-6
"""A mesh whose thinnest spread is at most this fraction of its widest is flat."""
TOOL_ABOVE_TCP_M = 1e-3
"""How far a tool mesh's body may reach above its origin, the TCP [m] (DESIGN §2.2: the
body lies at z <= 0; this much for meshes exported in single precision)."""

if typing.TYPE_CHECKING:
    from wipecli.robot.robot_file import RobotFile


def load_task(path: Path | str, goal: str | None = None) -> Task:
    """Read and check a task file.

    Args:
        path: The task YAML.
        goal: A goal that replaces the file's (``--goal``), PDDL syntax.

    Raises:
        TaskFileError: the file is unreadable or invalid; the message names the
            file, the key path, the line and, for unknown names, the valid ones.
        RobotFileError: the robot file the task names is invalid.
    """
    try:
        file = _resolved(Path(path))
    except (OSError, RuntimeError) as e:
        raise TaskFileError(f"cannot read the file: {e}", file=path) from e
    problem = unreadable(file)
    if problem == NOT_FOUND:
        raise TaskFileError(f"no such task file{_shipped_hint(Path(path))}", file=path)
    if problem is not None:
        raise TaskFileError(f"{problem}, not a task file", file=path)
    document = load_yaml(file)
    if not isinstance(document.data, dict):
        raise TaskFileError("a task file must be a YAML mapping (key: value)", file=file, line=1)
    try:
        spec = TaskSpec.model_validate(document.data)
    except pydantic.ValidationError as e:
        raise _schema_error(e, file, document) from e
    _Checker(spec, file, document).check(goal)
    robot = _load_robot(spec, file, document)
    return Task(
        spec=spec, file=file, robot=robot, goal_override=goal, key_lines=dict(document.lines)
    )


def _shipped_hint(path: Path) -> str:
    """Where the shipped task of that name is, for a name that is one (an installed
    wipecli keeps them inside the package, not in the folder a user works in)."""
    from wipecli.resources import data_dir

    try:
        tasks = data_dir("tasks")
    except FileNotFoundError:  # a broken install: the missing task is the error to give
        return ""
    # a bare name, or the README's tasks/... and tasks/examples/... typed elsewhere
    folders = {
        (): (tasks, tasks / "examples"),
        ("tasks",): (tasks,),
        ("tasks", "examples"): (tasks / "examples",),
    }
    if path.suffix in ("", ".yaml"):
        for folder in folders.get(path.parts[:-1], ()):
            shipped = folder / f"{path.stem}.yaml"
            if shipped.is_file():
                return f"; the shipped task of that name is {shipped}"
    return ""


def _resolved(path: Path) -> Path:
    """``path`` made absolute, its links followed.

    Raises:
        OSError, RuntimeError: It cannot be read, e.g. a symbolic link loop (Python
            3.11's ``resolve`` raises RuntimeError; from 3.13 it returns the loop,
            which ``stat`` then refuses). A path that does not exist is returned: the
            caller says it is missing.
    """
    resolved = path.resolve()
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        resolved.stat()
    return resolved


def _schema_error(error: pydantic.ValidationError, file: Path, doc: YamlDocument) -> TaskFileError:
    problems = error.errors()
    # a misspelt key is both unknown and, under its right name, missing: name the typo
    first = next((p for p in problems if p["type"] == "extra_forbidden"), problems[0])
    key_path: KeyPath = tuple(first["loc"])
    message = first["msg"]
    valid: list[str] = []
    if first["type"] == "extra_forbidden":
        message = f"unknown key '{key_path[-1]}'"
        valid = sorted(_fields_at(key_path[:-1]))
    elif first["type"] == "missing" and isinstance(key_path[-1], int):
        # a fixed-length list (a tuple) that is too short: name the list, not an index
        message = f"too few values: expected at least {key_path[-1] + 1}"
        key_path = key_path[:-1]
    elif first["type"] == "missing":
        message = f"missing required key '{key_path[-1]}'"
    elif first["type"] in ("model_type", "dict_type"):
        message = "expected a mapping (key: value), got " + type(first["input"]).__name__
    elif first["type"] == "value_error":
        # one of the schema's own checks: its words, without pydantic's "Value error, "
        message = str(first.get("ctx", {}).get("error", message))
        scalar = not isinstance(first["input"], dict | list | tuple)
        if scalar and "(got" not in message:
            message += f" (got {first['input']!r})"
    elif first["type"] in ("too_short", "too_long"):
        # pydantic says "List should have at least 3 items after validation, not 2"
        bound = "at least" if first["type"] == "too_short" else "at most"
        limit = first["ctx"]["min_length" if first["type"] == "too_short" else "max_length"]
        count = first["ctx"].get("actual_length")
        message = f"expected {bound} {limit} value{'s' if limit != 1 else ''}, got {count}"
    else:
        message = message[0].lower() + message[1:] + f" (got {first['input']!r})"
    others = error.error_count() - 1
    if others:
        message += f" ({others} more problem{'s' if others > 1 else ''} in the file)"
    return TaskFileError(
        message, file=file, key_path=key_path, line=doc.line_of(key_path), valid=valid
    )


def _fields_at(key_path: KeyPath) -> list[str]:
    """The keys allowed at ``key_path`` of the schema."""
    annotation: Any = TaskSpec
    for part in key_path:
        annotation = _unwrap(annotation)
        if isinstance(part, int):
            args = typing.get_args(annotation)
            annotation = args[0] if args else Any
        elif isinstance(annotation, type) and issubclass(annotation, BaseModel):
            annotation = annotation.model_fields[part].annotation
        else:
            return []
    annotation = _unwrap(annotation)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return list(annotation.model_fields)
    return []


def _unwrap(annotation: Any) -> Any:
    """Strip ``Annotated`` and ``X | None`` so the model or container type remains."""
    while True:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            annotation = typing.get_args(annotation)[0]
        elif origin in (typing.Union, types.UnionType):
            options = [a for a in typing.get_args(annotation) if a is not type(None)]
            annotation = options[0]
        else:
            return annotation


class _Checker:
    """Cross-reference checks that the schema alone cannot do."""

    def __init__(self, spec: TaskSpec, file: Path, doc: YamlDocument) -> None:
        self.spec = spec
        self.file = file
        self.doc = doc

    def fail(self, message: str, key_path: KeyPath, valid: list[str] | None = None) -> NoReturn:
        raise TaskFileError(
            message,
            file=self.file,
            key_path=key_path,
            line=self.doc.line_of(key_path),
            valid=valid or (),
        )

    def check(self, goal: str | None) -> None:
        spec = self.spec
        self._unique_names()
        surfaces = [s.name for s in spec.surfaces]
        scene = [o.name for o in spec.scene]
        for i, medium in enumerate(spec.media):
            if medium.surface not in surfaces:
                self.fail(f"unknown surface '{medium.surface}'", ("media", i, "surface"), surfaces)
            if medium.particles.file is not None:
                self._file_exists(medium.particles.file, ("media", i, "particles", "file"))
        for i, surface in enumerate(spec.surfaces):
            if surface.body is not None and surface.body not in scene:
                self.fail(f"unknown scene object '{surface.body}'", ("surfaces", i, "body"), scene)
            if surface.collect_goal is not None:
                u, v = surface.collect_goal
                sx, sy = surface.size
                if not (0.0 <= u <= sx and 0.0 <= v <= sy):
                    self.fail(
                        f"collect goal ({u}, {v}) lies outside the surface [0, {sx}] x [0, {sy}]",
                        ("surfaces", i, "collect_goal"),
                    )
        for i, tool in enumerate(spec.tools):
            if tool.mesh is not None:
                self._mesh_readable(tool.mesh, ("tools", i, "mesh"), tool=True)
        for i, obj in enumerate(spec.scene):
            if obj.mesh is not None:
                self._mesh_readable(obj.mesh, ("scene", i, "mesh"))
        for key in ("domain", "problem"):
            if getattr(spec, key) is not None:
                self._file_exists(getattr(spec, key), (key,))
        if goal is None and spec.goal is None and spec.problem is None:
            self.fail("the task has no goal: give 'goal' or 'problem' (or --goal)", ("goal",))

    def _unique_names(self) -> None:
        seen: dict[str, KeyPath] = {}
        for section in ("tools", "surfaces", "media"):
            for i, item in enumerate(getattr(self.spec, section)):
                key = item.name.lower()
                if key in seen:
                    self.fail(
                        f"the name '{item.name}' is used twice (PDDL object names are unique "
                        f"and case-insensitive; first at '{format_key_path(seen[key])}')",
                        (section, i, "name"),
                    )
                seen[key] = (section, i, "name")
        names: set[str] = set()
        for i, obj in enumerate(self.spec.scene):
            if obj.name in names:
                self.fail(f"the scene object name '{obj.name}' is used twice", ("scene", i, "name"))
            names.add(obj.name)

    def _file_exists(self, relative: str, key_path: KeyPath) -> None:
        try:
            path = _resolved(self.file.parent / home_expanded(relative))
        except (OSError, RuntimeError) as e:
            self.fail(f"cannot read '{relative}': {e}", key_path)
        problem = unreadable(path)
        if problem == NOT_FOUND:
            self.fail(f"file '{relative}' not found (looked for {path})", key_path)
        if problem is not None:
            what = f"{problem}, not a file" if problem == IS_FOLDER else problem
            self.fail(f"'{relative}' {what} ({path})", key_path)

    def _mesh_readable(self, relative: str, key_path: KeyPath, tool: bool = False) -> None:
        """The mesh file reads as triangles that span a volume: a tool's collision shape
        is its convex hull, and a scene object's flat mesh (a sheet of zero thickness)
        has a bounding box the broad phase of the collision checks never finds
        overlapping, so the robot would pass through it unseen. A tool's body lies at
        z <= 0 of its mesh (DESIGN §2.2: the origin is the TCP); one above it would hold
        the robot off the surface by that much, in collision wherever it wipes. Every
        vertex is a finite number: trimesh drops the triangles of one that is not."""
        import numpy as np

        from wipecli.scene.objects import load_mesh

        self._file_exists(relative, key_path)
        try:
            path = named_path(self.file.parent, relative)
            mesh = load_mesh(path)
            # trimesh drops the triangles of a vertex that is no number: so would the checks
            raw = np.asarray(load_mesh(path, as_written=True).vertices, dtype=float)
        except Exception as e:  # trimesh raises many kinds for files it cannot read
            # an optional decoder trimesh tried for unreadable bytes says nothing of the file
            reason = (
                "its bytes are no mesh format trimesh reads" if isinstance(e, ImportError) else e
            )
            self.fail(f"'{relative}' is not a readable triangle mesh ({reason})", key_path)
        if not np.isfinite(raw).all():
            bad = int(np.flatnonzero(~np.isfinite(raw).all(axis=1))[0])
            self.fail(
                f"'{relative}' has a vertex that is not a finite number (vertex {bad}: "
                f"{raw[bad].tolist()}); a mesh's vertices are coordinates in metres",
                key_path,
            )
        spread = np.asarray(mesh.vertices, dtype=float)
        spread = spread - spread.mean(axis=0)
        extent = np.linalg.svd(spread, compute_uv=False) if len(spread) >= 3 else [0.0]
        if len(extent) < 3 or extent[2] <= FLAT_RATIO * extent[0]:
            why = (
                "a tool's collision shape is the convex hull of its mesh, which needs "
                "vertices that span a volume (at least 4, not all in one plane)"
                if tool
                else "a scene object of zero thickness is no obstacle the collision checks "
                "can rely on; give the mesh a thickness (a solid, even 1 mm thin)"
            )
            self.fail(f"'{relative}' is flat: {why}", key_path)
        top = float(np.max(mesh.vertices[:, 2]))
        if tool and top > TOOL_ABOVE_TCP_M:
            self.fail(
                f"'{relative}' reaches {1e3 * top:.1f} mm above its origin: a tool mesh's "
                "origin is the TCP, the centre of its contact face, and its body lies at "
                f"z <= 0, +z pointing out of the face; move it down by {1e3 * top:.1f} mm",
                key_path,
            )


def _load_robot(spec: TaskSpec, file: Path, doc: YamlDocument) -> RobotFile:
    from wipecli.robot.robot_file import load_robot_file, shipped_robots

    key_path: KeyPath = ("robot", "model")
    try:
        robot = load_robot_file(spec.robot.model, relative_to=file.parent)
    except RobotFileError as e:
        problem = NOT_FOUND if e.file is None else unreadable(e.file)
        if problem == NOT_FOUND:
            raise TaskFileError(
                f"unknown robot '{spec.robot.model}' (neither a shipped robot nor a robot file)",
                file=file,
                key_path=key_path,
                line=doc.line_of(key_path),
                valid=shipped_robots(),
            ) from e
        if problem is not None:  # there, but no file to read
            where = "" if str(e.file) == spec.robot.model else f" ({e.file})"
            raise TaskFileError(
                f"robot file '{spec.robot.model}' {problem}{where}",
                file=file,
                key_path=key_path,
                line=doc.line_of(key_path),
            ) from e
        raise
    expected = 3 if robot.base_type == "planar" else 4
    if len(spec.robot.base) != expected:
        shape = "[x, y, yaw]" if expected == 3 else "[x, y, z, yaw]"
        raise TaskFileError(
            f"robot '{spec.robot.model}' has a {robot.base_type} base: 'base' must be {shape}",
            file=file,
            key_path=("robot", "base"),
            line=doc.line_of(("robot", "base")),
        )
    return robot
