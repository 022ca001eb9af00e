"""The signals that stop a ``wipe`` command: Ctrl-C, and the SIGTERM and SIGHUP that
``timeout``, ``kill``, a CI runner or a closed terminal send.

Each one stops a command as Ctrl-C does (:mod:`wipecli.cli.running`): the files it
was writing are cleaned up, and while a plan's files are put in place the signal
waits (:func:`stops_deferred`), so OUT never holds a mix of two runs.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

STOP_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
"""The signals a command stops on (SIGHUP is POSIX only)."""

STOPPED: list[int] = []
"""The stop signals a command got (the first decides its message and exit code). A
handler only appends to it: it takes no lock, so a second signal whose handler runs
inside the first's cannot hang the process (a ``threading.Event`` did)."""
STOPPED_AT: list[float] = []
"""When (``time.monotonic``) the first of :data:`STOPPED` came."""
REPEAT_S = 0.2
"""A stop signal this soon [s] after the first is the same stop, fanned out to the
process group (``timeout``, CI runners: milliseconds apart): it is let be. A later one
is a user's second press, after a library swallowed the first: it stops again."""

SAID = {"SIGINT": "interrupted (Ctrl-C)", "SIGTERM": "terminated (SIGTERM)"}
"""How a stop is told; others read ``stopped (<name>)``."""


def stop_message(signum: int) -> str:
    """``interrupted (Ctrl-C)``, ``terminated (SIGTERM)``, ``stopped (SIGHUP)``."""
    name = signal.Signals(signum).name
    return SAID.get(name, f"stopped ({name})")


def exit_code(signum: int) -> int:
    """The shell's code for a command a signal stopped: 128 + its number (130 for Ctrl-C)."""
    return 128 + int(signum)


@contextlib.contextmanager
def stops_deferred() -> Iterator[None]:
    """Within it a stop signal waits: the handler that was in place gets it on the way out.

    So the renames of :func:`~wipecli.output.write.write_files` are not cut between two
    files, which would leave OUT holding some old files and some new. Only the main
    thread can set a handler, and only a Python handler can be called later; a signal
    ignored or left to the default action is left alone.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in STOP_SIGNALS}
    pending: list[int] = []
    deferred: list[signal.Signals] = []
    try:
        for s, handler in previous.items():
            if callable(handler):
                signal.signal(s, lambda signum, _frame: pending.append(signum))
                deferred.append(s)
        yield
    finally:
        for s in deferred:
            signal.signal(s, previous[s])
        if pending:
            handler = previous[signal.Signals(pending[0])]
            handler(pending[0], None)  # type: ignore[operator]
