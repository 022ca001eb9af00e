"""On-disk cache of one-time per-robot results, in ``${XDG_CACHE_HOME:-~/.cache}/wipecli/``.

Entries are JSON files named by a key that hashes everything the result depends on;
writes are atomic (temporary name, then rename). An unwritable cache is no error: the
caller keeps its result in memory.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import tempfile
from pathlib import Path
from typing import Any

logger = logging.getLogger(__name__)


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/wipecli``, or ``~/.cache/wipecli`` when the variable is unset or,
    as the XDG Base Directory spec says to treat it, relative."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or "~/.cache").expanduser()
    if not base.is_absolute():
        base = Path.home() / ".cache"
    return base / "wipecli"


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def cache_key(parameters: dict[str, Any]) -> str:
    """A short stable key (hex) of JSON-serialisable parameters."""
    text = json.dumps(parameters, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def read_entry(path: Path, parameters: dict[str, Any]) -> dict[str, Any] | None:
    """The cached entry at ``path`` if it exists, parses and was made with ``parameters``."""
    try:
        entry = json.loads(Path(path).read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as e:
        logger.warning("ignoring unreadable cache entry %s: %s", path, e)
        return None
    if not isinstance(entry, dict) or entry.get("parameters") != parameters:
        logger.info("cache entry %s was made with other parameters; recomputing", path)
        return None
    return entry


def write_entry(path: Path, parameters: dict[str, Any], content: dict[str, Any]) -> bool:
    """Store ``content`` with its ``parameters`` at ``path`` atomically; False if unwritable."""
    path, tmp = Path(path), None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        with os.fdopen(fd, "w") as f:
            json.dump({"parameters": parameters, **content}, f, indent=1, sort_keys=True)
        os.replace(tmp, path)
    except BaseException as e:  # a Ctrl-C or SIGTERM too: no half-written entry left
        if tmp is not None:
            with contextlib.suppress(OSError):
                Path(tmp).unlink(missing_ok=True)
        if not isinstance(e, OSError):
            raise
        logger.warning("cannot write cache entry %s (%s); keeping the result in memory", path, e)
        return False
    return True
