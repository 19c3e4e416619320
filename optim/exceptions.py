"""Exceptions of the optimization layer: one base class, specific subclasses with data."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class OptimError(Exception):
    """Base class of all errors raised by :mod:`optim`."""


class ConfigError(OptimError, ValueError):
    """A run configuration is invalid.

    Attributes:
        key: The offending key (dotted for nested tables).
        value: Its value.
        allowed: What is allowed instead.
    """

    def __init__(self, key: str, value: object, allowed: str, known: Iterable[str] = ()) -> None:
        self.key = key
        self.value = value
        self.allowed = allowed
        known = [str(k) for k in known]
        close = difflib.get_close_matches(str(value), known, n=1) if isinstance(value, str) else []
        close = close or difflib.get_close_matches(str(key).split(".")[-1], known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        super().__init__(f"invalid {key} = {value!r}: {allowed}{hint}")


class UnreachableSpeedError(OptimError, ValueError):
    """A target speed no gait of this robot can reach by walking.

    Attributes:
        speed: The target speed [m/s].
        limit: The walking limit sqrt(g l) of the robot [m/s].
        leg_length: The hip-to-foot length l used [m].
    """

    def __init__(self, speed: float, limit: float, leg_length: float) -> None:
        self.speed = speed
        self.limit = limit
        self.leg_length = leg_length
        super().__init__(
            f"invalid speed = {speed:g} m/s: not reachable by walking; this robot "
            f"(leg length {leg_length:.3g} m) walks below sqrt(g l) = {limit:.3g} m/s "
            "(Froude number 1, where the stance foot leaves the ground)"
        )


class CheckpointError(OptimError):
    """A checkpoint file is corrupt or belongs to a different run.

    Attributes:
        path: The checkpoint file.
        reason: What is wrong.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"checkpoint {path!r}: {reason}")


class StalledRunError(OptimError):
    """No inner solve finished for longer than the stall timeout (workers or scheduler stuck).

    Attributes:
        seconds: The timeout that passed without a result [s].
        pending: Solves still outstanding.
    """

    def __init__(self, seconds: float, pending: int) -> None:
        self.seconds = seconds
        self.pending = pending
        super().__init__(
            f"no inner solve finished within {seconds:g} s ({pending} pending): the workers or "
            "the scheduler are stuck; finished solves are checkpointed, rerun with --resume"
        )


class RunStoppedError(OptimError):
    """The run's local pool stopped (Ctrl-C, SIGTERM or an error in another thread) while
    solves were still outstanding.

    Attributes:
        pending: Solves that will not finish.
    """

    def __init__(self, pending: int) -> None:
        self.pending = pending
        super().__init__(
            f"the run stopped with {pending} solves outstanding; finished solves are "
            "checkpointed, rerun with --resume"
        )


class SchedulerLostError(OptimError):
    """The Dask scheduler of a run went away (killed, its machine down) during the run.

    Attributes:
        scheduler: Its address.
        reason: What distributed reported (its last line).
    """

    def __init__(self, scheduler: str, reason: str) -> None:
        self.scheduler = scheduler
        self.reason = reason
        super().__init__(
            f"the Dask scheduler {scheduler} was lost during the run ({reason}); finished "
            "solves are checkpointed, rerun with --resume once it is back"
        )


class WorkerLostError(OptimError):
    """A local worker process ended in the middle of a solve (killed, out of memory).

    Attributes:
        reason: What the pool reported.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(
            "a worker process ended in the middle of a solve (killed, or out of memory); "
            "finished solves are checkpointed, rerun with --resume"
        )


class RunLockedError(OptimError):
    """Another run is writing into the same output folder.

    Attributes:
        folder: The output folder.
        holder: The pid recorded by the run that holds it.
    """

    def __init__(self, folder: str, holder: str) -> None:
        self.folder = folder
        self.holder = holder
        super().__init__(
            f"output folder {folder!r} is in use by another run (pid {holder}); wait for it "
            "to finish or choose another --out"
        )
