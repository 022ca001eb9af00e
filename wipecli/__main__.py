"""``python -m wipecli`` and the ``wipe`` script run the ``wipe`` command line."""

import contextlib
import os
import signal
import sys
from typing import Any

from wipecli.stop_signals import STOP_SIGNALS, STOPPED, exit_code, stop_message


def _stopped_while_loading(signum: int, _frame: Any) -> None:
    """Ctrl-C (or SIGTERM) before a command runs: nothing is done yet, nothing to clean.
    After a command that a stop ended (it said so), another is let be: wipe is exiting."""
    if STOPPED:
        return
    with contextlib.suppress(OSError):  # stderr closed: the exit code alone says it
        os.write(2, f"{stop_message(signum)}\n".encode())
    os._exit(exit_code(signum))


def main() -> None:
    """Run ``wipe``; a stop signal while the command line loads (typer, rich: up to a
    second on a busy machine) ends it with its message, not a traceback of the import.
    Each command then handles the signals itself (:func:`wipecli.cli.running.run`)."""
    for s in STOP_SIGNALS:
        if signal.getsignal(s) in (signal.SIG_DFL, signal.default_int_handler):
            signal.signal(s, _stopped_while_loading)
    from wipecli.cli import app

    try:
        app(prog_name="wipe")
    except SystemExit as e:
        if not STOPPED:
            raise
        # stopped: exit now; the interpreter's teardown (half a second) first restores
        # the signals' default action, so a second SIGTERM would kill it (code -15)
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(e.code if isinstance(e.code, int) else 1)


if __name__ == "__main__":
    main()
