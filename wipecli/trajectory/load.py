"""Read a trajectory file of either format (``wipe simulate`` / ``wipe validate``)."""

from __future__ import annotations

from pathlib import Path

from wipecli.errors import IS_FOLDER, NOT_REGULAR, TrajectoryFileError, unreadable
from wipecli.trajectory.csv_io import read_csv
from wipecli.trajectory.trajectory import Trajectory
from wipecli.trajectory.yaml_io import read_yaml

READERS = {".yaml": read_yaml, ".yml": read_yaml, ".csv": read_csv}


def load_trajectory(path: Path | str) -> Trajectory:
    """Read ``trajectory.yaml`` (``.yaml``/``.yml``) or ``trajectory.csv`` (``.csv``).

    Raises:
        TrajectoryFileError: unknown suffix, unreadable or malformed file (names the
            file, the key path and the line).
    """
    path = Path(path)
    problem = unreadable(path)
    if problem == IS_FOLDER:
        raise TrajectoryFileError(
            "is a folder; give its trajectory.yaml or trajectory.csv", file=path
        )
    if problem == NOT_REGULAR:  # a pipe would block the reader
        raise TrajectoryFileError(NOT_REGULAR, file=path)
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        raise TrajectoryFileError(
            f"unknown trajectory file type '{path.suffix}'", file=path, valid=tuple(READERS)
        )
    return reader(path)
