"""``python -m hzdwalk.biped`` entry point."""

from hzdwalk.biped.cli import entry

entry()
