"""One run per output folder: an exclusive lock held for the run's life.

The lock is ``fcntl.flock`` on ``<folder>/.run.lock``: the operating system releases it
when the holding process ends, however it ends (SIGKILL included), so a lock left by a
dead run never blocks the next one. The file records the holder's pid for the message.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hzdwalk.optim.exceptions import RunLockedError

LOCK_NAME = ".run.lock"


@contextmanager
def run_lock(folder: str | Path) -> Iterator[Path]:
    """Hold the folder's run lock while the block runs.

    Raises:
        RunLockedError: Another live process holds it.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    handle = open(path, "a+")  # noqa: SIM115 - held for the whole run
    try:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "unknown"
            raise RunLockedError(str(folder), holder) from None
        handle.seek(0)
        handle.truncate()
        handle.write(str(os.getpid()))
        handle.flush()
        yield path
    finally:
        handle.close()  # releases the lock
