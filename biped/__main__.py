"""``python -m biped`` entry point."""

from biped.cli import entry

entry()
