"""A gait's playback as an object: an HTML string, saved where you like, shown inline.

``GaitView`` holds the standalone page of :mod:`viz.playback` (meshcat's viewer and the
scene inlined, no server). In a Jupyter notebook the last expression of a cell shows it
inline (``_repr_html_``: the page inside an ``<iframe srcdoc>``, so that its script and
styles stay apart from the notebook's); ``save(path)`` writes the same page to a file.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hzdwalk.hzd import GaitCase, write_text_atomic
from hzdwalk.hzd.argument_checks import require


@dataclass(frozen=True)
class GaitView:
    """A playback page.

    Attributes:
        html: The standalone HTML document.
        meta: What it shows (robot, steps, step time, caption, frames).
        height: Height of the inline view in a notebook [px].
    """

    html: str = field(repr=False)
    meta: dict[str, Any] = field(default_factory=dict)
    height: int = 420

    def save(self, path: str | Path) -> Path:
        """Write the page atomically and return its path."""
        return write_text_atomic(path, self.html)

    def _repr_html_(self) -> str:
        source = html.escape(self.html, quote=True)
        return (
            f'<iframe srcdoc="{source}" style="width: 100%; height: {self.height}px; '
            'border: none;" sandbox="allow-scripts"></iframe>'
        )


def view_gait(case: GaitCase, steps: int = 4, fps: float = 30.0, trace: bool = True) -> GaitView:
    """The periodic orbit of a gait, ``steps`` steps timed by its real step time.

    Args:
        case: The gait with its robot and settings (``hzd.GaitCase.from_file(path)``).
        steps: Steps to show (1 to :data:`hzd.limits.MAX_STEPS`).
        fps: Frames per second [1/s].
        trace: Draw the traces of the hip and the feet.

    Returns:
        The playback: ``view.save("walk.html")``, or the last expression of a notebook cell.
    """
    from hzdwalk.hzd.argument_checks import require_number
    from hzdwalk.hzd.exceptions import InvalidGaitError
    from hzdwalk.hzd.limits import MAX_STEPS
    from hzdwalk.viz.gait_playback import orbit_document

    require("case", case, GaitCase, "an hzd.GaitCase (hzd.GaitCase.from_file(path))")
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= MAX_STEPS:
        raise InvalidGaitError("steps", repr(steps), f"an integer in 1..{MAX_STEPS}")
    fps = require_number("fps", fps, positive=True)
    document, meta = orbit_document(case, case.evaluate(), steps, fps, trace)
    return GaitView(document, meta)
