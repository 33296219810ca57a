"""Cached kernels loaded callees first, so that a process that loads the on-disk cache runs
the code of the process that compiled it.

**Why.**  Numba's cached object of an ``@njit`` kernel holds its own copy of every compiled
function it calls, as weak symbols, and a process binds each such symbol to the first
definition it has loaded.  The process that compiles a kernel compiles (and loads) each
callee before the kernel itself, so the kernel's calls go to the callees' own compiles.  A
process that loads the kernel from the cache has not loaded the callees, so the calls bind
to the copies inside the kernel's object, which LLVM optimised again inside the larger
module: under fast-math their last bits can differ.  Measured on the wet/dry dam break of
``tests/parallel/mpi_dambreak.toml`` (``docs/design/mpi-overlap-study.md``): a cold run and a
warm run of the same case differed in the last bit, and a window of the grid stepped from
the serial state matched the serial step only when the kernels had been compiled in the
process (every window end from 40 to 119 columns), not when they came from the cache (the
windows ending before column 88 differed after 3 to 5 steps).  That is what kept column
cuts under MPI from the serial run's bits.

**What this module does.**  When a cached kernel of flotsim is saved, the compiled functions
it linked (Numba's linking libraries: its callees) are recorded in ``links/`` of the cache
folder.  When it is loaded, its recorded callees are loaded first, depth first, each the
same way.  Every function's own compile is then loaded before any object that holds a copy
of it, in every process, and a warm run binds exactly what the compiling run bound: cold and
warm runs, and all the ranks of a run over MPI, execute the same code.

It hooks Numba's ``FunctionCache.load_overload`` / ``save_overload`` (:func:`install`) for
the functions of the ``flotsim`` package only; a callee that is not in the cache is skipped,
never compiled here.  This module defines no ``@njit`` function itself, but it mentions the
word, so its edits select a fresh cache folder (:func:`flotsim._jit.kernel_digest`), and a
cache written without the records is never mixed with one written with them.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from pathlib import Path
from typing import Any

from numba.core import caching, sigutils

__all__ = ["install"]

#: the subfolder of the cache folder with the callee records
LINKS = "links"

#: library id -> (module, qualname, args) of what compiled it or loaded it in this process
_LIBRARY_ENTRY: dict[int, tuple[str, str, Any]] = {}
#: entries whose callees are being loaded (no recursion into them)
_LOADING: set[str] = set()
_ORIGINAL: dict[str, Any] = {}


def _entry(py_func, sig) -> tuple[str, str, Any] | None:
    """``(module, qualname, argument types)`` of a flotsim function's overload, or None."""
    module = getattr(py_func, "__module__", "") or ""
    if not module.startswith("flotsim."):
        return None
    args, _ = sigutils.normalize_signature(sig)
    return module, py_func.__qualname__, tuple(args)


def _entry_id(entry: tuple[str, str, Any]) -> str:
    module, qualname, args = entry
    text = f"{module}:{qualname}:{args!r}"
    return hashlib.sha1(text.encode()).hexdigest()[:20]


def _record_path(cache, entry) -> Path:
    return Path(cache.cache_path) / LINKS / f"{_entry_id(entry)}.pkl"


def _save(self, sig, data):
    """``FunctionCache.save_overload``, then the record of the overload's callees."""
    _ORIGINAL["save"](self, sig, data)
    entry = _entry(self._py_func, sig)
    library = getattr(data, "library", None)
    if entry is None or library is None:
        return
    _LIBRARY_ENTRY[id(library)] = entry
    _write_record(_record_path(self, entry), _callees(library))


def _callees(library) -> list:
    """The flotsim overloads ``library`` linked, in linking order: its linking libraries that
    a dispatcher of flotsim compiled or loaded, and, through any other library it linked (the
    gufunc of a ``prange`` loop), theirs."""
    out: list = []
    seen: set[int] = set()

    def walk(lib) -> None:
        for sub in getattr(lib, "_linking_libraries", ()):
            if id(sub) in seen:
                continue
            seen.add(id(sub))
            if id(sub) in _LIBRARY_ENTRY:
                out.append(_LIBRARY_ENTRY[id(sub)])
            else:
                walk(sub)

    walk(library)
    return out


def _write_record(path: Path, callees: list) -> None:
    """The callee list into ``path``, atomically (ranks and compile children write side by
    side); an unwritable cache folder records nothing."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(callees, fh)
        os.replace(tmp, path)
    except OSError:
        pass


def _read_record(path: Path) -> list:
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
        return []


def _load(self, sig, target_context):
    """``FunctionCache.load_overload``, after loading the overload's recorded callees."""
    entry = _entry(self._py_func, sig)
    if entry is not None:
        key = _entry_id(entry)
        if key not in _LOADING:
            _LOADING.add(key)
            try:
                for callee in _read_record(_record_path(self, entry)):
                    _load_callee(callee)
            finally:
                _LOADING.discard(key)
    data = _ORIGINAL["load"](self, sig, target_context)
    if entry is not None and data is not None:
        _LIBRARY_ENTRY[id(data.library)] = entry
    return data


def _load_callee(entry: tuple[str, str, Any]) -> None:
    """Load the cached overload ``entry`` into its dispatcher (nothing if it is in memory
    already, or not in the cache)."""
    import importlib

    module, qualname, args = entry
    try:
        dispatcher = importlib.import_module(module)
        for part in qualname.split("."):
            dispatcher = getattr(dispatcher, part)
    except (ImportError, AttributeError):
        return
    overloads = getattr(dispatcher, "overloads", None)
    cache = getattr(dispatcher, "_cache", None)
    if overloads is None or tuple(args) in overloads or not isinstance(
            cache, caching.FunctionCache):
        return
    index = cache._cache_file._load_index()
    if cache._index_key(args, dispatcher.targetctx.codegen()) not in index:
        return
    dispatcher.compile(args)  # a cache hit: loads, does not compile


def install() -> None:
    """Hook Numba's function cache (once per process)."""
    if _ORIGINAL:
        return
    _ORIGINAL["load"] = caching.FunctionCache.load_overload
    _ORIGINAL["save"] = caching.FunctionCache.save_overload
    caching.FunctionCache.load_overload = _load
    caching.FunctionCache.save_overload = _save
