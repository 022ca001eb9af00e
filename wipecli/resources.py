"""Where the shipped data (tasks, robots, meshes) lives.

An installed wheel carries the repository's ``tasks/``, ``robots/`` and
``meshes/`` folders as ``wipecli/_data/...``; in a source checkout (or an
editable install) they are the folders beside the package.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """The shipped folder ``name`` (``"tasks"``, ``"robots"`` or ``"meshes"``)."""
    for candidate in (_PACKAGE / "_data" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"wipecli's shipped '{name}' folder is missing from {_PACKAGE}")
