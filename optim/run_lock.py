"""One run per output folder: an exclusive lock held for the run's life.

The lock is ``fcntl.flock`` on ``<folder>/.run.lock``: the operating system releases it
when the holding process ends, however it ends (SIGKILL included), so a lock left by a
dead run never blocks the next one. The file records the holder's pid for the message.

A run's folder must not overlap another live run's: a folder inside a locked folder, or
one that contains a locked folder, is refused as well (``springs --out T/lin-ll`` beside
``table3 --out T``). The lock file is never a symbolic link (it would lock, and overwrite,
another file). Worker processes forked while a lock is held close their copy of it
(:func:`release_inherited_locks`), so that the lock ends with the run, not with the last
orphaned worker.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from hzdwalk.optim.exceptions import ConfigError, RunLockedError

LOCK_NAME = ".run.lock"
#: Lock files this process holds: resolved path -> (pid of the holder, descriptor).
_HELD: dict[Path, tuple[int, int]] = {}


def release_inherited_locks() -> None:
    """Close the run locks a forked child inherited from its parent (the parent keeps them)."""
    for folder, (pid, descriptor) in list(_HELD.items()):
        if pid != os.getpid():
            with suppress(OSError):
                os.close(descriptor)
            del _HELD[folder]


def _open_lock_file(path: Path) -> int:
    """The lock file's descriptor, created if missing, never through a symbolic link."""
    try:
        return os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as error:
        if path.is_symlink():
            raise ConfigError(
                "out", str(path), "a folder whose run lock is not a symbolic link"
            ) from None
        raise error


def _holder(descriptor: int) -> str:
    os.lseek(descriptor, 0, os.SEEK_SET)
    return os.read(descriptor, 64).decode(errors="replace").strip() or "unknown"


def _check_overlap(folder: Path, below: bool = True) -> None:
    """Refuse when a folder above (or, with ``below``, inside) ``folder`` is locked by
    another live run."""
    candidates = [parent / LOCK_NAME for parent in folder.parents]
    if below:
        candidates += [p for p in folder.rglob(LOCK_NAME) if p.parent != folder]
    for path in candidates:
        if path.resolve() in _HELD or path.is_symlink() or not path.is_file():
            continue  # our own run's, or not a lock
        try:
            descriptor = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
        except OSError:
            continue
        try:
            fcntl.flock(descriptor, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(descriptor)
            raise RunLockedError(str(path.parent), holder) from None
        finally:
            os.close(descriptor)


@contextmanager
def run_lock(folder: str | Path) -> Iterator[Path]:
    """Hold the folder's run lock while the block runs.

    Raises:
        RunLockedError: Another live process holds it, or a folder above or below it.
        ConfigError: The lock file is a symbolic link.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with _held(folder / LOCK_NAME, folder, str(folder)) as path:
        yield path


@contextmanager
def output_lock(output: str | Path) -> Iterator[Path]:
    """Hold the lock of one output file (``biped optimize --out G.json``) while the block
    runs: a second run writing the same file, or into a folder another run holds, is
    refused. The lock is ``.G.json.lock`` beside the file.

    Raises:
        RunLockedError: Another live run writes the same file, or holds a folder above it.
    """
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    lock = output.parent / f".{output.name}.lock"
    with _held(lock, output.parent, str(output), folder_lock=False) as path:
        yield path


@contextmanager
def _held(path: Path, folder: Path, what: str, folder_lock: bool = True) -> Iterator[Path]:
    """The lock file ``path`` locked for the block (``folder``: where the run writes)."""
    descriptor = _open_lock_file(path)
    key = path.resolve()
    try:
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunLockedError(what, _holder(descriptor)) from None
        if folder_lock:
            _check_overlap(folder.resolve())
        else:  # a file: only the folders above it (and its own) can be held by a run
            _check_overlap(folder.resolve() / "_", below=False)
        os.ftruncate(descriptor, 0)
        os.lseek(descriptor, 0, os.SEEK_SET)
        os.write(descriptor, str(os.getpid()).encode())
        _HELD[key] = (os.getpid(), descriptor)
        try:
            yield path
        finally:
            _HELD.pop(key, None)
    finally:
        os.close(descriptor)  # releases the lock
