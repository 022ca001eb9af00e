"""The ``wipe`` command line (typer), a thin layer over the library API.

:mod:`~wipecli.cli.commands` parses the arguments and calls the library,
:mod:`~wipecli.cli.running` maps errors and Ctrl-C to messages and exit codes,
:mod:`~wipecli.cli.render` prints the results with rich.
"""

from wipecli.cli.commands import app

__all__ = ["app"]
