"""The notice of a first build: why a command's first seconds on a new machine are silent.

The generated orbit programs (:mod:`hzd.generated_orbit`) are compiled C, cached on disk
per robot, grid and coupling count; building one takes seconds. A command registers a
notice (:func:`announce_compilation`) and is told once per process when a build starts
(:func:`announce_build`); a run prepares the programs once in the parent before its
workers start (:func:`hzdwalk.optim.compiled_code.prepare_compiled_code`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class _Notice:
    """Who to tell, and whether it has been told."""

    tell: Callable[[str], None]
    told: bool = False


_ANNOUNCED: list[_Notice] = []


def announce_build(folder: str) -> None:
    """Tell the registered notice (:func:`announce_compilation`) that code is being built
    for this machine in ``folder``, if it has not been told in this process."""
    if _ANNOUNCED and not _ANNOUNCED[0].told:
        _ANNOUNCED[0].told = True
        _ANNOUNCED[0].tell(folder)


def announce_compilation(notify: Callable[[str], None]) -> None:
    """Call ``notify(cache folder)`` when this process first builds a generated program
    (a new machine, a changed source, a damaged cache), so that a command can say why its
    first seconds are silent. Registered once per process (later calls replace the
    notice)."""
    if _ANNOUNCED:
        _ANNOUNCED[0].tell = notify
        return
    _ANNOUNCED.append(_Notice(notify))
