"""Checkpoints: every finished inner solve is appended (and fsynced) to a JSON-lines file.

A run killed at any moment resumes from the file without redoing finished solves; a
truncated last line (killed mid-write) is cut off on resume. The first line records the run's
identity, so a checkpoint of a different run is refused.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from hzdwalk.optim.exceptions import CheckpointError
from hzdwalk.optim.inner_solve import InnerResult, invalid_solve_record
from hzdwalk.robot.input_file import read_input

#: The largest checkpoint read [bytes] (a Table 3 row's holds a few MB).
MAX_CHECKPOINT_BYTES = 2**30


def _open(path: Path, flags: int) -> int:
    """A descriptor of the checkpoint, never through a symbolic link (it would append to,
    or truncate, the file it points to)."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError:
        if path.is_symlink():
            raise CheckpointError(str(path), "is a symbolic link; remove it") from None
        raise


def _read(path: Path) -> bytes:
    """The checkpoint's bytes (empty when missing): a regular file, bounded in size."""
    if path.is_symlink():
        raise CheckpointError(str(path), "is a symbolic link; remove it")
    if not os.path.lexists(path):
        return b""
    try:
        return read_input(path, MAX_CHECKPOINT_BYTES)
    except OSError as error:
        raise CheckpointError(str(path), f"cannot read ({error.strerror or error})") from None


def _differences(recorded: dict[str, Any], current: dict[str, Any], keys: list[str]) -> list[str]:
    """``key: recorded -> current`` for each differing key, nested tables by dotted key
    (``settings.physics.damping: 0.0 -> 0.5``, not just ``settings``)."""
    named: list[str] = []
    for key in keys:
        old, new = recorded.get(key), current.get(key)
        if isinstance(old, dict) and isinstance(new, dict):
            inner = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
            named += [f"{key}.{item}" for item in _differences(old, new, inner)]
        else:
            named.append(f"{key}: {old!r} -> {new!r}")
    return named


class Checkpoint:
    """Append-only store of inner results keyed by :attr:`InnerTask.key`.

    Args:
        path: The JSON-lines file; None keeps results in memory only.
        identity: What identifies the run (settings, topology, speeds).
        resume: Load existing results; otherwise an existing file is an error.
        may_differ: Identity keys that do not change any solve (stopping criteria such as
            TolMesh), so a run can be resumed with other values.
    """

    def __init__(
        self,
        path: str | Path | None,
        identity: dict[str, Any],
        resume: bool = False,
        may_differ: tuple[str, ...] = (),
    ):
        self.path = Path(path) if path is not None else None
        self.identity = json.loads(json.dumps(identity))
        self.may_differ = may_differ
        self.results: dict[str, InnerResult] = {}
        self.loaded = 0
        #: Keys of the solves an earlier run had finished (loaded on resume).
        self.loaded_keys: frozenset[str] = frozenset()
        if self.path is None:
            return
        data = _read(self.path)
        if sum(1 for line in data.splitlines() if line.strip()) > 1:
            if not resume:
                raise CheckpointError(
                    str(self.path), "exists: pass --resume to continue it, or remove it"
                )
            self._load(data)
        else:  # new (a file holding only an identity line has nothing to lose)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            os.close(_open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC))
            self._append({"identity": self.identity})

    def _load(self, data: bytes) -> None:
        assert self.path is not None
        if not data.endswith(b"\n"):  # killed mid-write: drop the cut line before appending
            descriptor = _open(self.path, os.O_RDWR)
            try:
                os.ftruncate(descriptor, data.rfind(b"\n") + 1)
                os.fsync(descriptor)
            finally:
                os.close(descriptor)
            data = data[: data.rfind(b"\n") + 1]
        lines = data.decode("utf-8", "replace").splitlines()
        try:
            header = json.loads(lines[0])
        except (json.JSONDecodeError, IndexError):
            raise CheckpointError(str(self.path), "first line is not a run identity") from None
        recorded = header.get("identity")
        if not isinstance(recorded, dict):
            raise CheckpointError(str(self.path), "first line is not a run identity")
        differ = sorted(
            k
            for k in set(recorded) | set(self.identity)
            if recorded.get(k) != self.identity.get(k) and k not in self.may_differ
        )
        if differ:
            named = _differences(recorded, self.identity, differ)
            raise CheckpointError(
                str(self.path),
                f"belongs to a different run (settings differ: {'; '.join(named)}; "
                "give the same options to resume it)",
            )
        for number, line in enumerate(lines[1:], start=2):
            result = None
            try:
                record = json.loads(line)
                problem = invalid_solve_record(record)
                result = InnerResult.from_dict(record) if not problem else None
            except (ValueError, KeyError, TypeError, RecursionError):  # JSONDecodeError too
                problem = "not a solve record"
            if result is None:
                raise CheckpointError(str(self.path), f"line {number} is corrupt ({problem})")
            self.results[result.key] = result
        self.loaded = len(self.results)
        self.loaded_keys = frozenset(self.results)

    def _append(self, data: dict[str, Any]) -> None:
        assert self.path is not None
        descriptor = _open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        try:
            os.write(descriptor, (json.dumps(data, allow_nan=False) + "\n").encode())
            os.fsync(descriptor)
        finally:
            os.close(descriptor)

    def get(self, key: str) -> InnerResult | None:
        """A finished result, if any."""
        return self.results.get(key)

    def add(self, result: InnerResult) -> None:
        """Record a finished result (written through at once)."""
        self.results[result.key] = result
        if self.path is not None:
            self._append(result.to_dict())
