"""Where inner solves run: inline, a local process pool (default), or a Dask cluster."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from hzdwalk.optim.exceptions import (
    ConfigError,
    RunStoppedError,
    SchedulerLostError,
    StalledRunError,
    WorkerLostError,
)

#: How often a wait for a local pool's solves looks whether the pool stopped [s].
POLL_SECONDS = 0.2


def stopping(executor: Any) -> threading.Event | None:
    """The event a local pool sets when it stops for an interrupt or an error (None for
    other executors): threads still waiting on its solves (the concurrent rows of Table 3)
    then stop within :data:`POLL_SECONDS` instead of waiting for futures whose workers are
    gone."""
    event = getattr(executor, "hzdwalk_stopping", None)
    return event if isinstance(event, threading.Event) else None


#: Local worker processes per core at most (a documented bound: more only add processes).
WORKERS_PER_CORE = 4


def max_workers() -> int:
    """The largest ``workers`` a local pool accepts on this machine."""
    return WORKERS_PER_CORE * (os.cpu_count() or 1)


class InlineExecutor(cf.Executor):
    """Runs tasks in the calling process, in order (workers = 1; tests, debugging)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        future: cf.Future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as error:
            if isinstance(error, KeyboardInterrupt):
                raise
            future.set_exception(error)
        return future


_LIMITED_IN: int | None = None  # the process whose thread pools are limited


def single_thread() -> None:
    """Limit BLAS/OpenMP to one thread in this process, once (no environment variables).

    The hot paths are many small matrix products: threaded BLAS only adds overhead and,
    with several worker processes, oversubscribes the cores (measured: 5x slower). Called
    by the command line, by pool workers at start and by every inner solve (so Dask workers
    are limited too); a forked child limits itself again.
    """
    global _LIMITED_IN
    if os.getpid() == _LIMITED_IN:
        return
    import scipy.linalg  # noqa: F401 - loads scipy's own OpenBLAS (SLSQP's) to limit it too
    from threadpoolctl import threadpool_limits

    # Only libraries loaded by now are limited: a BLAS left threaded splits long dot
    # products differently, and a solve's last digits (and so a search's path) would
    # differ from a Dask worker's, whose nanny starts it with OPENBLAS_NUM_THREADS=1.
    threadpool_limits(1)
    _LIMITED_IN = os.getpid()


def _die_with(parent: int) -> None:
    """End this process when ``parent`` ends, however it ends (SIGKILL, the OOM killer).

    On Linux the kernel's parent-death signal; elsewhere a thread that polls the parent.
    """
    import signal

    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(1, signal.SIGKILL, 0, 0, 0) != 0:  # PR_SET_PDEATHSIG
            raise OSError(ctypes.get_errno(), "prctl")
    except (OSError, AttributeError):

        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="parent-watch", daemon=True).start()
    if os.getppid() != parent:  # the parent died before the signal was set
        os._exit(1)


def _worker_init(parent: int) -> None:
    """Worker processes: die with the parent, hold none of its run locks, one BLAS thread;
    Ctrl-C and SIGTERM are the parent's to handle (the parent stops its workers with
    SIGTERM, which simply ends them)."""
    import signal

    from hzdwalk.optim.run_lock import release_inherited_locks

    _die_with(parent)
    release_inherited_locks()  # a forked copy of the lock's file would outlive the run
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # the parent's handler is not theirs
    single_thread()


def _connect(client_class: Any, scheduler: str, timeout: float) -> Any:
    """A Dask client, or a clear error within about ``timeout`` seconds.

    The client is created in a helper thread: an address that accepts the TCP connection
    but never answers (or a frozen scheduler) would otherwise block the handshake forever.
    """

    outcome: dict[str, Any] = {}

    def connect() -> None:
        try:
            outcome["client"] = client_class(scheduler, timeout=f"{timeout}s")
        except BaseException as error:  # reported below
            outcome["error"] = error

    thread = threading.Thread(target=connect, name="dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + 2.0)
    if "client" in outcome:
        return outcome["client"]
    error = outcome.get("error")
    if thread.is_alive():
        reason = "it accepted the connection but did not answer"
    elif isinstance(error, Exception):  # a malformed address, not a Dask scheduler (an HTTP
        # server answering gives a MemoryError of "3.07 EiB"), a refused connection
        lines = str(error).strip().splitlines() or ["no message"]
        reason = f"{type(error).__name__}: {lines[0]}"
    elif error is not None:
        raise error  # KeyboardInterrupt and the like
    else:  # pragma: no cover - the thread ended without a result
        reason = "no client"
    raise ConfigError(
        "scheduler", scheduler, f"no Dask scheduler reachable within {timeout:g} s ({reason})"
    )


@contextmanager
def _quiet_distributed() -> Iterator[None]:
    """distributed's own log lines (a lost scheduler: "Failed to reconnect ...", a page of
    them) are not shown while a run uses the client; the run reports one line itself."""
    import logging

    names = ["distributed", "tornado"] + [
        name
        for name in logging.Logger.manager.loggerDict
        if name.split(".")[0] in ("distributed", "tornado")
    ]
    loggers = [logging.getLogger(name) for name in dict.fromkeys(names)]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


def _check_address(scheduler: str) -> None:
    """``tcp://HOST:PORT`` (or ``tls://``, ``ucx://``, ``inproc://``), or ``HOST:PORT``."""
    import re

    pattern = r"((tcp|tls|ucx|ws|wss)://)?[A-Za-z0-9_.\-\[\]:]+:[0-9]{1,5}|inproc://\S+"
    if not isinstance(scheduler, str) or not re.fullmatch(pattern, scheduler):
        raise ConfigError(
            "scheduler", scheduler, "a Dask scheduler address tcp://HOST:PORT (or HOST:PORT)"
        )


#: Seconds to wait for a Dask scheduler to answer before a run fails with a clear error.
CONNECT_TIMEOUT = 10.0


@contextmanager
def make_executor(
    scheduler: str | None = None, workers: int | None = None, timeout: float | None = None
) -> Iterator[Any]:
    """An executor for inner solves.

    Args:
        scheduler: Address of a Dask scheduler (``tcp://HOST:PORT``); None for local.
        workers: Local worker processes (default: the machine's cores; 1 runs inline).
        timeout: Seconds [s] to wait for the Dask scheduler before failing; None reads
            :data:`CONNECT_TIMEOUT` at call time.

    Yields:
        A ``concurrent.futures``-like executor (``distributed.Client`` for Dask).
    """
    if scheduler:
        _check_address(scheduler)
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError(
                "scheduler", scheduler, "needs Dask: pip install 'hzdwalk[dist]'"
            ) from None
        client = _connect(Client, scheduler, CONNECT_TIMEOUT if timeout is None else timeout)
        with _quiet_distributed():
            try:
                yield client
            except Exception as error:
                if type(error).__module__.split(".")[0] != "distributed":
                    raise
                lines = str(error).strip().splitlines() or [type(error).__name__]
                said = [
                    line[len("Message:") :].strip()
                    for line in lines
                    if line.startswith("Message:")
                ]
                raise SchedulerLostError(scheduler, said[0] if said else lines[0]) from None
            finally:
                client.close()
        return
    count = workers if workers is not None else (os.cpu_count() or 1)
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= max_workers():
        raise ConfigError(
            "workers",
            count,
            f"an integer in 1..{max_workers()} ({WORKERS_PER_CORE} per core of this machine)",
        )
    if count == 1:
        yield InlineExecutor()
        return
    from hzdwalk.optim.compiled_code import prepare_compiled_code

    prepare_compiled_code()  # once here, not once per worker: forked workers inherit it
    # fork where available (no __main__ guard needed in user scripts), spawn elsewhere
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    before = set(multiprocessing.active_children())
    pool = cf.ProcessPoolExecutor(
        max_workers=count,
        mp_context=multiprocessing.get_context(method),
        initializer=_worker_init,
        initargs=(os.getpid(),),
    )
    pool.hzdwalk_stopping = threading.Event()  # type: ignore[attr-defined]
    try:
        yield pool
    except BaseException as error:
        # Ctrl-C or an error: stop at once; finished solves are already checkpointed
        pool.hzdwalk_stopping.set()  # type: ignore[attr-defined]  # its waiting threads stop
        for process in set(multiprocessing.active_children()) - before:  # the pool's workers
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        if isinstance(error, cf.process.BrokenProcessPool):
            raise WorkerLostError(str(error)) from None
        raise
    pool.shutdown(wait=True)


#: Seconds without any finished solve after which a run is declared stalled (one solve
#: takes about a second; a large robot's a few tens of seconds).
STALL_TIMEOUT = 600.0


def as_completed(
    futures: Sequence[Any], stall_timeout: float | None = None, executor: Any = None
) -> Iterator[Any]:
    """Futures in completion order, for concurrent.futures and Dask futures alike.

    Args:
        futures: The submitted solves.
        stall_timeout: Seconds [s]; None reads :data:`STALL_TIMEOUT` at call time (set it
            for robots whose single solve takes longer).
        executor: Where the futures run: a local pool that stops ends the wait.

    Raises:
        StalledRunError: None finished within ``stall_timeout`` seconds of the previous one
            (a frozen scheduler or worker; the connection itself may look alive).
        RunStoppedError: ``executor`` stopped (an interrupt in another thread).
    """
    stall_timeout = STALL_TIMEOUT if stall_timeout is None else stall_timeout
    stop = stopping(executor)
    pending = set(futures)
    dask = bool(futures) and type(futures[0]).__module__.startswith("distributed")
    while pending:
        if dask:
            from distributed import wait as dask_wait

            try:
                done, _ = dask_wait(list(pending), stall_timeout, "FIRST_COMPLETED")
            except TimeoutError:
                done = set()
        else:
            done, deadline = set(), time.monotonic() + stall_timeout
            while True:
                step = max(0.0, deadline - time.monotonic())
                step = min(POLL_SECONDS, step) if stop is not None else step
                done, _ = cf.wait(pending, step, cf.FIRST_COMPLETED)
                if done or time.monotonic() >= deadline:
                    break
                if stop is not None and stop.is_set():
                    raise RunStoppedError(len(pending))
        if not done:
            raise StalledRunError(stall_timeout, len(pending))
        for future in done:
            pending.discard(future)
            yield future
