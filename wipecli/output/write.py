"""Stage 11, output: write a plan's files into OUT atomically (DESIGN §2.1).

Every file is rendered in memory first, then written under a temporary name in
OUT and renamed over the old one, so a failed run never leaves a file
half-written; a folder is written by one process at a time, which first removes the
temporary files a killed one left. Trajectory files an earlier whole-body run left are removed by a
Cartesian one (they are not its plan); a file of that name wipecli did not write is
kept.
"""

from __future__ import annotations

import contextlib
import glob
import json
import logging
import os
import re
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from wipecli.errors import InputError
from wipecli.output.tables import particles_csv, sdg_json, tool_path_csv
from wipecli.planning.result import PlanResult
from wipecli.report.markdown import markdown_report
from wipecli.report.plot import outcome_png
from wipecli.report.summary import report
from wipecli.stop_signals import stops_deferred

try:
    import fcntl
except ImportError:  # not POSIX (Windows): writes go unlocked
    fcntl = None  # type: ignore[assignment]

TRAJECTORY_FILES = ("trajectory.yaml", "trajectory.csv")
REPLAY_FILES = ("report.json", "report.md", "outcome.png")
"""What ``wipe simulate`` writes."""
PLAN_FILES = (*TRAJECTORY_FILES, "sdg.json", "particles.csv", "tool_path.csv", *REPLAY_FILES)
"""What ``wipe plan`` writes (a ``--cartesian`` plan removes the trajectory files)."""
_FIRST_LINE = {
    "trajectory.yaml": re.compile(rb"format: wipecli-trajectory/\d+\r?\n?"),
    "trajectory.csv": re.compile(rb"time,.*,contact,segment,action\r?\n?"),
}
"""How the trajectory files wipecli writes begin."""
logger = logging.getLogger(__name__)


def json_text(data: Any) -> str:
    """JSON as wipecli writes it: indented, keys in insertion order, a final newline."""
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


def check_folder(out: Path, names: Iterable[str] = ()) -> None:
    """Refuse, before any work for it is done, an output that is a file, a link to
    nothing, a path under a file, a folder (or the nearest existing folder above
    one still to be made) that this process may not write, or one holding a folder
    in the way of one of the files ``names``.

    Raises:
        InputError: ``out`` cannot be written, or the system cannot tell.
    """
    try:
        is_file = out.exists() and not out.is_dir()
        dangling = out.is_symlink() and not out.exists()
        existing = next(p for p in (out, *out.absolute().parents) if p.exists())
    except OSError as e:
        raise InputError(f"cannot write the output folder {out}: {e.strerror or e}") from e
    if is_file:
        raise InputError(f"cannot write into {out}: it is a file; the output (-o) is a folder")
    if dangling:
        raise InputError(f"cannot write the output folder {out}: a link to nothing")
    if not existing.is_dir():
        raise InputError(f"cannot write the output folder {out}: {existing} is a file")
    effective = os.access in os.supports_effective_ids
    if not os.access(existing, os.W_OK | os.X_OK, effective_ids=effective):
        raise InputError(f"cannot write the output folder {out}: {existing} is not writable")
    for name in names:
        if (out / name).is_dir():
            raise InputError(f"cannot write {out / name}: a folder of that name is in the way")


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[bool]:
    """Hold ``folder`` for this process alone: another process (or thread) writing into it
    through here waits until this one is done, so two plans into one OUT leave the
    whole set of one of them, the last. An advisory ``flock`` on the folder itself, so
    no lock file is left in it; where the system has none (Windows) or refuses it (some
    network file systems, or a folder this process may write but not read), the files
    are written unlocked. Yields whether it is held.
    """
    if fcntl is None:  # not POSIX
        yield False
        return
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # a write-only folder (mode 0o300) cannot be opened to lock
        yield False
        return
    try:
        yield _flock(fd, folder)
    finally:
        os.close(fd)  # and with it the lock


def _flock(fd: int, folder: Path) -> bool:
    """Take the exclusive ``flock`` of ``fd`` (the open ``folder``), waiting for another
    writer, and saying so; False where the file system refuses it."""
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            logger.warning("waiting for another wipe writing into %s", folder)
            fcntl.flock(fd, fcntl.LOCK_EX)
    except OSError:
        return False
    return True


def _remove_stale(folder: Path, names: Iterable[str]) -> None:
    """Remove the temporary files of ``names`` a killed writer (SIGKILL, a power cut) left
    in ``folder``: while the folder is held (:func:`_locked`) no other writer has any."""
    for name in names:
        for stale in folder.glob(f".{glob.escape(name)}.*.tmp"):
            if not stale.name[len(name) + 2 : -len(".tmp")].isdigit():
                continue  # not one of ours: .<name>.<pid>.tmp
            with contextlib.suppress(OSError):
                stale.unlink()


def write_files(out: Path, files: dict[str, bytes], remove: tuple[str, ...] = ()) -> list[Path]:
    """Write ``files`` (name → content) into ``out`` atomically; delete ``remove``.

    Nothing is touched until every content is on disk under a temporary name;
    a folder in the way of any file (written or removed) is found before that.
    Then they are renamed into place and ``remove`` is deleted. However the
    renames end, no temporary file is left behind.

    Raises:
        InputError: OUT cannot be created or written, or a folder is in the way.
    """
    check_folder(out, (*files, *remove))
    try:
        out.mkdir(parents=True, exist_ok=True)
        with _locked(out) as held:  # another wipecli writing into OUT waits
            if held:  # any name wipecli writes: a killed plan's, before a replay too
                _remove_stale(out, dict.fromkeys([*PLAN_FILES, *files]))
            return _put_in_place(out, files, remove)
    except OSError as e:
        raise InputError(f"cannot write the output folder {out}: {e.strerror or e}") from e


def _put_in_place(out: Path, files: dict[str, bytes], remove: tuple[str, ...]) -> list[Path]:
    """Write ``files`` under temporary names, rename them into place, delete ``remove``;
    whatever happens, remove the temporary files before the folder is let go (another
    thread of this process names its own alike)."""
    temporary: list[tuple[Path, Path]] = []
    try:
        for name, content in files.items():
            temp = out / f".{name}.{os.getpid()}.tmp"
            temporary.append((temp, out / name))
            temp.write_bytes(content)
        with stops_deferred():  # a Ctrl-C or SIGTERM does not cut the renames
            for temp, final in temporary:
                os.replace(temp, final)
            for name in remove:
                (out / name).unlink(missing_ok=True)
    finally:  # after a failure or an interrupt; after success there is nothing left to remove
        for temp, _ in temporary:
            # a folder that refused to hold it may refuse its removal too (a read-only
            # file system does, even for a file never made): that must not replace
            # the error that says why the write failed
            with contextlib.suppress(OSError):
                temp.unlink(missing_ok=True)
    return [final for _, final in temporary]


def plan_files(result: PlanResult) -> tuple[dict[str, Any], dict[str, bytes]]:
    """The report object and every file of a plan, rendered in memory."""
    data = report(result)
    files: dict[str, bytes] = {}
    if result.trajectory is not None:
        from wipecli.trajectory import write_csv, write_yaml

        files["trajectory.yaml"] = write_yaml(result.trajectory).encode()
        files["trajectory.csv"] = write_csv(result.trajectory).encode()
    files |= {
        "sdg.json": json_text(sdg_json(result)).encode(),
        "particles.csv": particles_csv(result).encode(),
        "tool_path.csv": tool_path_csv(result).encode(),
        "report.json": json_text(data).encode(),
        "report.md": markdown_report(data).encode(),
        "outcome.png": outcome_png(result),
    }
    return data, files


def write_replay(result: PlanResult, out: Path) -> tuple[dict[str, Any], list[Path]]:
    """Write a replayed trajectory's report.json, report.md and outcome.png into ``out``."""
    data = report(result)
    files = {
        "report.json": json_text(data).encode(),
        "report.md": markdown_report(data).encode(),
        "outcome.png": outcome_png(result),
    }
    return data, write_files(out, files)


def write_plan(result: PlanResult, out: Path) -> tuple[dict[str, Any], list[Path]]:
    """Write a plan's files into ``out``; returns the report object and the paths."""
    data, files = plan_files(result)
    removed = (
        tuple(n for n in TRAJECTORY_FILES if _earlier_plans(out / n)) if result.cartesian else ()
    )
    return data, write_files(out, files, remove=removed)


def _earlier_plans(path: Path) -> bool:
    """``path`` is a trajectory file wipecli wrote, to be removed: it is not this plan's.
    A file of that name that wipecli did not write is kept, with a warning; a folder is
    left to :func:`write_files` to refuse."""
    if path.is_dir():
        return True
    try:
        with path.open("rb") as f:
            first = f.readline(1 << 16)
    except FileNotFoundError:
        return False
    except OSError as e:
        logger.warning("kept %s: cannot read it to tell whether wipecli wrote it (%s)", path, e)
        return False
    if _FIRST_LINE[path.name].fullmatch(first):
        return True
    logger.warning("kept %s: wipecli did not write it, so it is no trajectory of this plan", path)
    return False
