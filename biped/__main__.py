"""``python -m biped`` entry point."""

import sys

from biped.cli import main

sys.exit(main())
