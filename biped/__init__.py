"""Command-line application of the toolkit (the ``biped`` console script)."""
