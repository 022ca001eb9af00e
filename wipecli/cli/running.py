"""Running a ``wipe`` command: its errors as messages and exit codes, Ctrl-C as exit 130.

Errors are mapped to exit codes (DESIGN §2.1): 2 for bad input, 1 for a plan
that failed (or a bug in wipecli), 130 for Ctrl-C (SIGTERM 143 and SIGHUP 129
alike, :mod:`wipecli.stop_signals`); a user sees one clear message and no traceback
unless ``--debug``.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape

from wipecli.errors import WipeError
from wipecli.stop_signals import (
    REPEAT_S,
    STOP_SIGNALS,
    STOPPED,
    STOPPED_AT,
    exit_code,
    stop_message,
)

stdout = Console()
stderr = Console(stderr=True)
T = TypeVar("T")


def on_interrupt(signum: int, _frame: Any) -> None:
    """Stop the command as Ctrl-C does, whichever stop signal came; once only.

    The stop is kept in :data:`~wipecli.stop_signals.STOPPED`: some libraries swallow
    the KeyboardInterrupt (trimesh's optional imports catch BaseException), so
    :func:`checkpoint` asks again. A second stop within
    :data:`~wipecli.stop_signals.REPEAT_S` of the first is let be (``timeout`` and CI
    runners send SIGTERM to the process group, so wipe often gets two): raised again
    inside the cleanup or the message, it cut them short. A later one stops again.
    """
    now = time.monotonic()
    if STOPPED:
        if now - STOPPED_AT[0] < REPEAT_S:
            return
        raise KeyboardInterrupt
    STOPPED.append(signum)
    STOPPED_AT.append(now)
    raise KeyboardInterrupt


def checkpoint() -> None:
    """Stop here if Ctrl-C was pressed, even where a library swallowed the interrupt."""
    if STOPPED:
        raise KeyboardInterrupt


def run(debug: bool, work: Callable[[], T]) -> T:
    """Run ``work``; map a WipeError to its message and exit code, Ctrl-C to exit 130."""
    logging.basicConfig(  # a warning reads like an error line; --debug says who logged it
        level=logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s" if debug else "warning: %(message)s",
        stream=sys.stderr,
    )
    # --debug: wipecli's own debug log; the libraries' (matplotlib's fonts...) stay quiet
    logging.getLogger("wipecli").setLevel(logging.DEBUG if debug else logging.NOTSET)
    # matplotlib warns of its own config folder (an unwritable HOME): nothing of the plan
    logging.getLogger("matplotlib").setLevel(logging.WARNING if debug else logging.ERROR)
    STOPPED.clear()
    STOPPED_AT.clear()
    main = threading.current_thread() is threading.main_thread()
    previous = {s: signal.getsignal(s) for s in STOP_SIGNALS} if main else {}
    installed: list[signal.Signals] = []

    def install() -> None:  # within _mapped: a stop between two handlers is mapped too
        for s, handler in previous.items():
            # an ignored signal stays ignored (Ctrl-C with &, SIGHUP with nohup); None:
            # a handler not set from Python
            if handler not in (signal.SIG_IGN, None):
                signal.signal(s, on_interrupt)
                installed.append(s)

    try:
        return _mapped(debug, work, install)
    finally:
        for s in installed:
            signal.signal(s, previous[s])


def _mapped(debug: bool, work: Callable[[], T], install: Callable[[], None]) -> T:
    try:
        try:
            install()
            result = work()
            checkpoint()  # a Ctrl-C swallowed on the way, though work ended
            return result
        except (typer.Exit, typer.Abort):
            raise
        except BaseException:
            if STOPPED:  # whatever broke after a swallowed Ctrl-C
                raise KeyboardInterrupt from None
            raise
    except KeyboardInterrupt:  # raised by no signal: as Ctrl-C
        signum = STOPPED[0] if STOPPED else signal.SIGINT
        word, why = stop_message(signum).split(" ", 1)
        # a hung-up terminal (EIO), or a closed pipe (rich exits 1 then): the code says it
        with contextlib.suppress(OSError, SystemExit):
            stderr.print(f"[bold red]{word}[/] {why}", highlight=False)
        raise typer.Exit(exit_code(signum)) from None
    except WipeError as e:
        if debug:
            stderr.print_exception()
        stderr.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True)
        raise typer.Exit(e.exit_code) from None
    except MemoryError:
        if debug:
            stderr.print_exception()
        stderr.print(
            "[bold red]error:[/] out of memory: the task asks for more than this machine has "
            "(particle count, node spacing or steps far finer than the tool)",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(2) from None
    except (typer.Exit, typer.Abort):
        raise
    except OSError as e:  # the machine's trouble, not wipecli's: a full disk, say
        if debug and not isinstance(e, BrokenPipeError):
            stderr.print_exception()
        report_io_error(e)
        raise typer.Exit(1) from None
    except Exception as e:  # noqa: BLE001 - no traceback reaches a user without --debug
        if debug:
            stderr.print_exception()
            raise typer.Exit(1) from None
        stderr.print(
            f"[bold red]internal error:[/] {escape(type(e).__name__)}: {escape(str(e))} "
            "(a bug in wipecli; --debug shows the traceback)",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(1) from None


def report_io_error(e: OSError) -> None:
    """Say what the machine's I/O error was; a closed pipe (``| head``) needs no message.

    The files wipecli reads and writes raise WipeErrors naming them; this is the terminal's
    output, or a file a library opened.
    """
    if isinstance(e, BrokenPipeError):  # the reader stopped reading: nothing more to say
        return
    if e.filename:
        where = f": {e.filename}"
    else:  # the standard streams' errors carry an errno; an OSError(text) is no I/O
        where = " (writing the command's output)" if e.errno is not None else ""
    with contextlib.suppress(OSError, SystemExit):  # stderr broken too (rich exits 1)
        stderr.print(
            f"[bold red]error:[/] {escape(e.strerror or str(e))}{escape(where)}",
            highlight=False,
            soft_wrap=True,
        )
