"""Every file a user gives is read here: regular files only, bounded in size, never blocking.

A FIFO, a device (``/dev/zero``) or a link to one would block or read without end; a huge
file would take memory before any parser could refuse it. :func:`read_input` opens without
blocking, checks that it opened a regular file and reads at most :data:`MAX_INPUT_BYTES`;
its errors are ``OSError`` with a reason in ``strerror``, which every caller already turns
into its one-line error.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

#: The largest input file read [bytes]: far above any URDF, gait file or config (a
#: 401-sample gait file with its verification is about 100 kB).
MAX_INPUT_BYTES = 64 * 2**20


def read_input(path: str | Path, limit: int | None = None) -> bytes:
    """The bytes of the regular file at ``path``, at most ``limit`` (default
    :data:`MAX_INPUT_BYTES`, read at call time).

    Raises:
        OSError: Missing or unreadable (as ``open``), not a regular file (``EINVAL``), or
            larger than ``limit`` bytes (``EFBIG``); ``strerror`` says which.
    """
    limit = MAX_INPUT_BYTES if limit is None else limit
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    try:
        mode = os.fstat(descriptor).st_mode
        if not stat.S_ISREG(mode):
            kind = (
                "a directory"
                if stat.S_ISDIR(mode)
                else "a FIFO"
                if stat.S_ISFIFO(mode)
                else "a device"
                if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
                else "not a regular file"
            )
            raise OSError(errno.EINVAL, f"{kind}, not a regular file", str(path))
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(descriptor, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > limit:
            raise OSError(
                errno.EFBIG, f"larger than the {limit} bytes an input may have", str(path)
            )
        return b"".join(chunks)
    finally:
        os.close(descriptor)


def read_input_text(path: str | Path, limit: int | None = None) -> str:
    """:func:`read_input` decoded as UTF-8 (``UnicodeDecodeError`` if it is not)."""
    return read_input(path, limit).decode("utf-8")
