"""``python -m wipecli`` runs the ``wipe`` command line."""

from wipecli.cli import app

app(prog_name="wipe")
