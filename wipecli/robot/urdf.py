"""Reading a URDF with pinocchio, its C++ parser's messages kept off the terminal.

urdfdom prints what it cannot parse straight to the process's standard error, before
pinocchio raises; a bad URDF then showed two lines of C++ source locations above the
one clear message wipecli gives. Here they are captured: a failure's message carries
their first line, and a success logs them at debug level.
"""

from __future__ import annotations

import logging
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO, TypeVar

log = logging.getLogger(__name__)

T = TypeVar("T")


class UrdfError(Exception):
    """pinocchio could not read a URDF.

    Args:
        message: pinocchio's message, with the parser's first line of explanation.
    """


def build_model(path: Path) -> Any:
    """The pinocchio model of the URDF at ``path``.

    Raises:
        UrdfError: the file does not parse as a URDF model.
    """
    import pinocchio as pin

    return _parsed(lambda: pin.buildModelFromUrdf(str(path)))


def mimic_joints(path: Path) -> dict[str, tuple[str, float, float]]:
    """Each joint of the URDF that mimics another: name → (the other, multiplier, offset),
    so that its position is multiplier × the other's + offset. pinocchio's model moves
    them independently; a URDF it read but ElementTree cannot has none here."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return {}
    mimics = {}
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and joint.get("name") and mimic.get("joint"):
            try:
                factors = float(mimic.get("multiplier", 1.0)), float(mimic.get("offset", 0.0))
            except ValueError:
                continue  # urdfdom refuses such a file before this is asked
            mimics[joint.get("name")] = (mimic.get("joint"), *factors)
    return mimics


def build_collision_geometry(model: Any, path: Path, package_dirs: list[str]) -> Any:
    """The collision ``GeometryModel`` of the URDF at ``path`` on ``model``.

    Raises:
        UrdfError: the file or a mesh it names cannot be read.
    """
    import pinocchio as pin

    return _parsed(
        lambda: pin.buildGeomFromUrdf(
            model, str(path), pin.GeometryType.COLLISION, package_dirs=package_dirs
        )
    )


def _parsed(build: Callable[[], T]) -> T:
    with _captured_stderr() as said:
        try:
            result = build()
        except (RuntimeError, ValueError) as e:
            failure: Exception | None = e
        else:
            failure = None
    text = said()
    if failure is not None:
        first = next((" ".join(line.split()) for line in text.splitlines() if line.strip()), "")
        detail = f" ({first})" if first else ""
        raise UrdfError(f"{failure}{detail}") from failure
    if text.strip():
        log.debug("URDF parser: %s", text.strip())
    return result


_PYTHON_SIDE: dict[tuple[int, int], TextIO] = {}
"""Per file that descriptor 2 refers to (device, inode): a stream on a copy of it, kept
open for good, since the spinner's thread may still write to it after the parse."""


@contextmanager
def _captured_stderr() -> Iterator[Callable[[], str]]:
    """Redirect file descriptor 2 to a temporary file; yields what was written, once done.

    Only native writes are captured: where ``sys.stderr`` writes to descriptor 2 (a
    terminal), Python's own writes meanwhile (the CLI's spinner, from its thread) go to a
    copy of the old descriptor, so they still reach the terminal and not the message.
    Without a descriptor 2 (closed, as by ``2>&-``) nothing is captured.
    """
    python_side = sys.stderr
    if python_side is not None:
        python_side.flush()
    try:
        saved = os.dup(2)
    except OSError:
        yield lambda: ""
        return
    stream = _python_side_stream(python_side, saved)
    captured = ""
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        if stream is not None:
            sys.stderr = stream
        try:
            yield lambda: captured
        finally:
            if stream is not None:
                sys.stderr = python_side
                stream.flush()
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured = sink.read().decode("utf-8", errors="replace")


def _python_side_stream(python_side: TextIO | None, saved: int) -> TextIO | None:
    """The stream Python's writes go to while descriptor 2 is redirected: None where
    ``sys.stderr`` does not write to descriptor 2 (a StringIO stays as it is)."""
    try:
        if python_side is None or python_side.fileno() != 2:
            return None
    except (AttributeError, OSError, ValueError):
        return None
    status = os.fstat(saved)
    key = (status.st_dev, status.st_ino)
    if key not in _PYTHON_SIDE:
        encoding = getattr(python_side, "encoding", None) or "utf-8"
        _PYTHON_SIDE[key] = open(os.dup(saved), "w", encoding=encoding)  # noqa: SIM115
    return _PYTHON_SIDE[key]
