"""The one decorator of the package's compiled code, and the rules of its disk cache.

Every compiled function is ``@compiled``: ``numba.njit(cache=True, error_model="numpy")``
(strict IEEE arithmetic, division as numpy: inf or NaN, never an exception) with three
rules numba does not give by itself:

* *Keyed by content.* Numba stamps a cache entry with its own file's modification time and
  size, but a compiled function also holds the code and the constants of the functions and
  modules it imports: a change there left a stale entry. Here the stamp is the SHA-256 of the
  function's file and of every file of the same package it imports, followed transitively
  (:func:`source_digest`): a change of any of them retires the entries, and a checkout that
  only touches a file (same content) keeps them.
* *Robust to a damaged cache.* An index or data file that cannot be read (a truncated write,
  a disk error) counts as absent: the function compiles again and overwrites it.
* *A read-only tree.* Where neither the package's folder nor numba's per-user folder can be
  written, the cache lives in a folder of the system's temporary directory; where none can be
  written, the code compiles in every process instead of failing.

Compiling them takes seconds on a new machine (the generated orbit programs,
:mod:`hzd.generated_orbit`, take up to a minute per robot); a run prepares them once in the
parent before its workers start (:func:`hzdwalk.optim.compiled_code.prepare_compiled_code`).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import inspect
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
from numba.core import caching, event

#: Options of every compiled function (see the module docstring).
OPTIONS: dict[str, Any] = {"cache": True, "error_model": "numpy"}
#: Where the cache goes when neither the package's folder nor numba's user folder is writable.
FALLBACK_FOLDER = Path(tempfile.gettempdir()) / f"hzdwalk-numba-{os.getuid()}"


def _imported_files(path: Path, package: str) -> list[Path]:
    """Files of ``package`` that the module at ``path`` imports (loaded modules only)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    files = []
    for name in sorted(names):
        if name.split(".")[0] != package:
            continue
        module = sys.modules.get(name)
        file = getattr(module, "__file__", None)
        if file:
            files.append(Path(file).resolve())
    return files


@functools.cache
def source_digest(path: str, module: str) -> str:
    """SHA-256 of the module's name and file and of the files of its top-level package that
    it imports, transitively.

    Args:
        path: The module's source file.
        module: Its dotted name (``"hzdwalk.optim.objective_rows"``); the first part names the
            package whose files count.

    Returns:
        The hex digest, followed by numba's version.
    """
    package = module.split(".")[0]
    seen: set[Path] = set()
    pending = [Path(path).resolve()]
    while pending:
        file = pending.pop()
        if file in seen or not file.is_file():
            continue
        seen.add(file)
        pending.extend(_imported_files(file, package))
    digest = hashlib.sha256(module.encode())
    for file in sorted(seen):
        digest.update(str(file.name).encode())
        digest.update(file.read_bytes())
    return f"{digest.hexdigest()}-numba-{numba.__version__}"


class _RobustCacheFile(caching.IndexDataCacheFile):
    """Numba's index and data files, with an unreadable file taken as absent.

    A damaged pickle can raise almost any exception (UnpicklingError, EOFError, ValueError,
    ImportError, MemoryError, ...): every one of them means "no usable entry", after which
    numba compiles and writes the entry again.
    """

    def _load_index(self) -> dict:
        try:
            return super()._load_index()
        except Exception:  # a damaged index: no entries
            return {}

    def _load_data(self, name: str) -> Any:
        try:
            return super()._load_data(name)
        except OSError:
            raise
        except Exception as error:  # a damaged data file: load() treats OSError as absent
            raise OSError(f"unreadable numba cache data {name}") from error


def _writable(folder: Path) -> bool:
    """Whether a file can be created in ``folder`` (created if missing)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


@functools.cache
def _use_fallback_folder(source_folder: Path) -> None:
    """Point numba at :data:`FALLBACK_FOLDER` when its own places cannot be written."""
    config: Any = numba.config
    if config.CACHE_DIR:
        return
    from numba.misc.appdirs import AppDirs

    user_folder = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)
    if _writable(source_folder / "__pycache__") or _writable(user_folder):
        return
    if _writable(FALLBACK_FOLDER):
        config.CACHE_DIR = str(FALLBACK_FOLDER)


def compiled(function: Callable[..., Any]) -> Any:
    """``numba.njit`` with the package's options and cache rules (module docstring)."""
    _use_fallback_folder(Path(inspect.getfile(function)).resolve().parent)
    try:
        dispatcher = numba.njit(**OPTIONS)(function)
    except RuntimeError:  # no writable cache anywhere: compile in each process
        return numba.njit(**{**OPTIONS, "cache": False})(function)
    cache = dispatcher._cache
    if isinstance(cache, caching.Cache):
        stamp = source_digest(inspect.getfile(function), function.__module__)
        cache._cache_file = _RobustCacheFile(
            cache_path=cache._cache_path,
            filename_base=cache._impl.filename_base,
            source_stamp=stamp,
        )
    return dispatcher


class _FirstCompilation(event.Listener):
    """Tells once per process that the package's code is being compiled (numba's event of
    a cache miss; loading the cache sends none)."""

    def __init__(self, tell: Callable[[str], None]) -> None:
        self._tell = tell  # not "notify": the Listener's own dispatch method
        self.told = False

    def on_start(self, ev: event.Event) -> None:
        dispatcher = (ev.data or {}).get("dispatcher")
        module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
        if self.told or module.split(".")[0] != "hzdwalk":
            return
        self.told = True
        cache = getattr(dispatcher, "_cache", None)
        self._tell(str(getattr(cache, "cache_path", "") or "no cache (not writable)"))

    def on_end(self, ev: event.Event) -> None:
        """Nothing at the end (the first compilation calls others)."""


_ANNOUNCED: list[_FirstCompilation] = []


def announce_build(folder: str) -> None:
    """Tell the registered notice (:func:`announce_compilation`) that code is being built
    for this machine, if it has not been told: the generated programs' compiler runs."""
    if _ANNOUNCED and not _ANNOUNCED[0].told:
        _ANNOUNCED[0].told = True
        _ANNOUNCED[0]._tell(folder)


def announce_compilation(notify: Callable[[str], None]) -> None:
    """Call ``notify(cache folder)`` when this process first compiles the package's code
    (numba's functions or a generated program: a new machine, a changed source, a damaged
    cache), so that a command can say why its first seconds are silent. Registered once
    per process (later calls replace the notice)."""
    if _ANNOUNCED:
        _ANNOUNCED[0]._tell = notify
        return
    listener = _FirstCompilation(notify)
    event.register("numba:compile", listener)
    _ANNOUNCED.append(listener)
