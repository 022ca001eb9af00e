"""``trajectory.yaml`` (DESIGN §2.4): write and read, floats bit for bit.

Written by hand as one flow line per point and per tool-path entry (fast, and the
layout of DESIGN §2.4); read with the fast line reader of
:mod:`wipecli.trajectory.flow`, or the general YAML 1.2 reader for files laid out
otherwise. The file's content is checked by :mod:`wipecli.trajectory.schema`.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path

import numpy as np

from wipecli.errors import TrajectoryFileError
from wipecli.trajectory.flow import NotFlowLayout, parse_flow_layout, resolve_plain
from wipecli.trajectory.schema import FORMAT, trajectory_from_document
from wipecli.trajectory.trajectory import Trajectory, split_times
from wipecli.yaml12 import load_yaml

logger = logging.getLogger(__name__)

_SIMPLE = re.compile(r"[A-Za-z_][A-Za-z0-9_./-]*")


def _text(value: str | None) -> str:
    """A string as a YAML scalar: plain where it reads back as the same string."""
    if value is None:
        return "null"
    if _SIMPLE.fullmatch(value) and resolve_plain(value) == value:
        return value
    return json.dumps(value)


def _number(value: float) -> str:
    if value != value:
        return ".nan"
    if value in (float("inf"), float("-inf")):
        return ".inf" if value > 0 else "-.inf"
    return repr(value)


def _rows(array: np.ndarray) -> list[str]:
    """Each row of a finite 2-D array as a flow sequence, floats in ``repr`` form.

    ``json.dumps`` writes floats with ``float.__repr__`` in C, many times faster
    than formatting them one by one; the array's values are finite.
    """
    if array.shape[1] == 0:
        return ["[]"] * len(array)
    text = json.dumps(array.tolist())
    return ["[" + row + "]" for row in text[2:-2].split("], [")]


def write_yaml(traj: Trajectory) -> str:
    """The trajectory as ``trajectory.yaml`` text (DESIGN §2.4).

    Floats are written with ``repr`` (shortest round-trip form), so reading the
    text back gives the same values bit for bit; times are whole nanoseconds.
    Segments and the tool path are left out where the trajectory has none, a
    ``ref`` where it is absent (NaN).
    """
    out = [
        f"format: {FORMAT}",
        f"robot: {_text(traj.robot)}",
        f"task: {_text(traj.task)}",
        f"goal: {_text(traj.goal)}",
        f"seed: {'null' if traj.seed is None else int(traj.seed)}",
        "joint_names: [" + ", ".join(_text(n) for n in traj.joint_names) + "]",
        "locked_positions: {"
        + ", ".join(f"{_text(k)}: {_number(float(v))}" for k, v in traj.locked_positions.items())
        + "}",
        "points:",
    ]
    sec, nanosec = split_times(traj.times)
    for q, v, a, s, ns in zip(
        _rows(traj.positions),
        _rows(traj.velocities),
        _rows(traj.accelerations),
        sec.tolist(),
        nanosec.tolist(),
        strict=True,
    ):
        out.append(
            f"  - {{positions: {q}, velocities: {v}, accelerations: {a}, "
            f"time_from_start: {{sec: {s}, nanosec: {ns}}}}}"
        )
    if traj.segments:
        out.append("segments:")
        for seg in traj.segments:
            branch = "null" if seg.branch is None else int(seg.branch)
            out.append(
                f"  - {{kind: {_text(seg.kind)}, action: {_text(seg.action)}, "
                f"medium: {_text(seg.medium)}, surface: {_text(seg.surface)}, "
                f"branch: {branch}, start: {int(seg.start)}, end: {int(seg.end)}}}"
            )
    tool_path = traj.tool_path
    if tool_path is not None:
        out.append("tool_path:")
        present = ~np.isnan(tool_path.ref).any(axis=1)
        refs = _rows(np.where(present[:, None], tool_path.ref, 0.0))
        for xyz, quat, contact, ref, has_ref in zip(
            _rows(tool_path.xyz),
            _rows(tool_path.quat_xyzw),
            tool_path.contact.tolist(),
            refs,
            present.tolist(),
            strict=True,
        ):
            tail = f", ref: {ref}" if has_ref else ""
            flag = "true" if contact else "false"
            out.append(f"  - {{xyz: {xyz}, quat_xyzw: {quat}, contact: {flag}{tail}}}")
    return "\n".join(out) + "\n"


def read_yaml(path: Path | str) -> Trajectory:
    """Read a ``trajectory.yaml`` (DESIGN §2.4), ours or another tool's in the same layout.

    Segments, the tool path and velocities/accelerations are optional: missing
    velocities and accelerations are computed by finite differences of the
    positions; what was not in the file is named in ``Trajectory.derived``.

    Raises:
        TrajectoryFileError: the file is unreadable or malformed; the error names
            the file, the key path and the line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise TrajectoryFileError(f"cannot read the file: {e}", file=path) from e
    try:
        document = parse_flow_layout(text)
    except NotFlowLayout:
        logger.debug("%s is not in the one-line layout; using the general YAML reader", path)
        document = load_yaml(path, error=TrajectoryFileError)
    traj = trajectory_from_document(document, path)
    if traj.derived:
        logger.info("%s: computed or left empty: %s", path, ", ".join(sorted(traj.derived)))
    return traj
